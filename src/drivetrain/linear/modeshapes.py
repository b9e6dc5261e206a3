"""Mode shapes: normalised eigenvectors of ``A`` and the states that dominate each mode."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.linear.modal import ModalResult, damp_order
from drivetrain.linear.statespace import StateSpace

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["ModeShapeResult", "mode_names", "mode_shapes", "normalise_mode_shapes"]

#: Share of a mode's energy in the compliances below which it is a rigid-body mode.
RIGID_BODY_SHARE = 0.05
#: Share of the vehicle body's kinetic energy from which an oscillatory mode is the shuffle.
SHUFFLE_VEHICLE_SHARE = 0.05


def normalise_mode_shapes(vectors: np.ndarray) -> np.ndarray:
    """Scale each column so its largest-magnitude entry is exactly ``1 + 0j``.

    Parameters
    ----------
    vectors : ndarray of complex, shape (n, k)
        Eigenvectors in columns.

    Returns
    -------
    ndarray of complex, shape (n, k)
        ``v / v[i_max]`` per column, so the reference component has magnitude 1 and
        phase 0 and the other phases are relative to it. The first of equal-magnitude
        entries is the reference.
    """
    vectors = np.asarray(vectors, dtype=complex)
    reference = np.argmax(np.abs(vectors), axis=0)
    pivots = vectors[reference, np.arange(vectors.shape[1])]
    shapes = vectors / pivots
    # Division leaves a rounding residue; the reference entry is 1 by definition.
    shapes[reference, np.arange(vectors.shape[1])] = 1.0
    return shapes


@dataclass(frozen=True, eq=False)
class ModeShapeResult:
    """Normalised mode shapes with their dominant states and components.

    Attributes
    ----------
    modal : ModalResult
        Eigenvalues in ``damp`` order; column ``k`` of ``shapes`` belongs to row ``k``.
    shapes : ndarray of complex, shape (n_states, n_modes)
        Eigenvectors normalised so the largest entry of each column is ``1 + 0j``.
    state_names : tuple of str
    dominant_states : tuple of tuple of str
        Per mode, states whose ``|component| >= threshold``, largest first.
    dominant_components : tuple of tuple of str
        Per mode, the driveline components (from ``StateSpace.state_components``) of
        the dominant states, without repeats; empty when no mapping was given.
    threshold : float
        Fraction of the largest component that makes a state dominant.
    state_components : dict or None

    Notes
    -----
    Components of states with different units (angles, speeds, a vehicle speed in
    m/s) are compared as they stand, so "dominant" depends on the choice of units.
    """

    modal: ModalResult
    shapes: np.ndarray
    state_names: tuple[str, ...]
    dominant_states: tuple[tuple[str, ...], ...]
    dominant_components: tuple[tuple[str, ...], ...]
    threshold: float
    state_components: dict[str, str] | None = None

    def to_dataframe(self) -> pd.DataFrame:
        """Long table: one row per (mode, state) with magnitude, phase and dominance."""
        import pandas as pd

        rows = []
        components = self.state_components or {}
        for k, lam in enumerate(self.modal.eigenvalues):
            for i, state in enumerate(self.state_names):
                value = self.shapes[i, k]
                rows.append(
                    {
                        "mode": k + 1,
                        "eigenvalue": lam,
                        "natural_frequency [Hz]": self.modal.natural_frequency_hz[k],
                        "damping_ratio [-]": self.modal.damping_ratio[k],
                        "state": state,
                        "component": components.get(state),
                        "magnitude [-]": abs(value),
                        "phase [deg]": float(np.degrees(np.angle(value))),
                        "dominant": state in self.dominant_states[k],
                    }
                )
        return pd.DataFrame(rows)

    def plot(self, modes: list[int] | None = None) -> Figure:
        """Bar chart of ``|component|`` per state, one panel per mode.

        Parameters
        ----------
        modes : list of int, optional
            Row numbers (0-based, ``damp`` order) to draw; default the oscillatory modes
            (one per conjugate pair) or all modes when there are none.
        """
        from matplotlib.figure import Figure

        if modes is None:
            chosen = [k for k, lam in enumerate(self.modal.eigenvalues) if lam.imag > 0.0]
            chosen = chosen or list(range(len(self.modal)))
        else:
            chosen = [int(k) for k in modes]
            for k in chosen:
                if not 0 <= k < len(self.modal):
                    raise ParameterError(f"mode {k} out of range 0..{len(self.modal) - 1}")
        fig = Figure(figsize=(7.0, 2.2 * len(chosen) + 0.6), layout="constrained")
        axes = fig.subplots(len(chosen), 1, squeeze=False, sharex=True)[:, 0]
        positions = np.arange(len(self.state_names))
        for ax, k in zip(axes, chosen, strict=True):
            magnitude = np.abs(self.shapes[:, k])
            colours = ["C1" if s in self.dominant_states[k] else "C0" for s in self.state_names]
            ax.bar(positions, magnitude, color=colours)
            ax.axhline(self.threshold, color="0.5", linestyle="--", linewidth=0.8)
            ax.set_ylim(0.0, 1.1)
            ax.set_ylabel("|component| [-]")
            ax.set_title(
                f"mode {k + 1}: {self.modal.natural_frequency_hz[k]:.3g} Hz, "
                f"ζ = {self.modal.damping_ratio[k]:.3g}"
            )
        axes[-1].set_xticks(positions, self.state_names, rotation=30, ha="right")
        return fig


def mode_shapes(ss: StateSpace, *, threshold: float = 0.3) -> ModeShapeResult:
    """Eigenvectors of ``A`` normalised per mode, with the states that dominate each.

    Parameters
    ----------
    ss : StateSpace
    threshold : float, default 0.3
        A state is dominant in a mode when ``|component| >= threshold`` after
        normalising the largest component to 1; must be in (0, 1].

    Returns
    -------
    ModeShapeResult
        Columns in the same order as :func:`drivetrain.linear.modes`.
    """
    if not isinstance(ss, StateSpace):
        raise ParameterError(f"ss must be a StateSpace, got {type(ss).__name__}")
    if not 0.0 < threshold <= 1.0:
        raise ParameterError(f"threshold must be in (0, 1], got {threshold!r}")
    eigenvalues, vectors = np.linalg.eig(ss.A)
    order = damp_order(eigenvalues)
    modal = ModalResult.from_eigenvalues(eigenvalues)
    shapes = normalise_mode_shapes(vectors[:, order])
    dominant_states = []
    dominant_components = []
    mapping = dict(ss.state_components) if ss.state_components is not None else None
    for k in range(shapes.shape[1]):
        magnitude = np.abs(shapes[:, k])
        ranked = np.argsort(-magnitude, kind="stable")
        states = tuple(ss.state_names[i] for i in ranked if magnitude[i] >= threshold)
        dominant_states.append(states)
        if mapping is None:
            dominant_components.append(())
        else:
            seen: dict[str, None] = {}
            for state in states:
                if state in mapping:
                    seen.setdefault(mapping[state], None)
            dominant_components.append(tuple(seen))
    return ModeShapeResult(
        modal=modal,
        shapes=shapes,
        state_names=ss.state_names,
        dominant_states=tuple(dominant_states),
        dominant_components=tuple(dominant_components),
        threshold=float(threshold),
        state_components=mapping,
    )


def _component_family(name: str) -> str:
    """``driveshaft_left`` -> ``driveshaft``: the two sides of an axle are one kind."""
    for side in ("_left", "_right"):
        if name.endswith(side):
            return name[: -len(side)]
    return name


def mode_names(result: ModeShapeResult, *, vehicle: str = "vehicle") -> tuple[str, ...]:
    """Name each mode from where its energy lies: rigid-body, shuffle or a component.

    Parameters
    ----------
    result : ModeShapeResult
        Mode shapes of a state space in energy coordinates
        (``model.state_space(energy_coordinates=True)``), where ``|v_i|^2`` is the
        share of state ``i`` in the mode's energy; potential-energy states are named
        ``q_...``, kinetic ones ``p_...``.
    vehicle : str
        Component of the vehicle body's momentum.

    Returns
    -------
    tuple of str
        Per mode (``damp`` order; conjugates share a name):

        * ``"rigid-body"`` for the slowest real mode when less than
          :data:`RIGID_BODY_SHARE` of its energy is in the compliances (the driveline
          moves as one body, against the road loads);
        * ``"shuffle"`` for the lowest oscillatory mode in which the vehicle body holds
          at least :data:`SHUFFLE_VEHICLE_SHARE` (the driveline twisting against the
          vehicle's mass, Section 6.5);
        * otherwise the component holding the largest share (``"clutch"``,
          ``"driveshaft"`` for both sides of an axle, ``"final_drive"``).
    """
    energy = np.abs(result.shapes) ** 2
    energy = energy / energy.sum(axis=0, keepdims=True)
    components = result.state_components or {}
    families = [_component_family(components.get(s, s)) for s in result.state_names]
    potential = np.array([s.startswith("q_") for s in result.state_names])
    moving = np.array([f == vehicle for f in families]) & ~potential
    eigenvalues = result.modal.eigenvalues
    real = [k for k, lam in enumerate(eigenvalues) if lam.imag == 0.0]
    slowest = min(real, key=lambda k: abs(eigenvalues[k])) if real else None
    shuffle = None
    for k in np.argsort(result.modal.natural_frequency, kind="stable"):
        if eigenvalues[k].imag != 0.0 and energy[moving, k].sum() >= SHUFFLE_VEHICLE_SHARE:
            shuffle = abs(eigenvalues[k].imag)
            break
    names = []
    for k, lam in enumerate(eigenvalues):
        if k == slowest and energy[potential, k].sum() < RIGID_BODY_SHARE:
            names.append("rigid-body")
        elif shuffle is not None and lam.imag != 0.0 and abs(lam.imag) == shuffle:
            names.append("shuffle")
        else:
            shares: dict[str, float] = {}
            for family, e in zip(families, energy[:, k], strict=True):
                shares[family] = shares.get(family, 0.0) + float(e)
            names.append(max(shares, key=shares.get))
    return tuple(names)
