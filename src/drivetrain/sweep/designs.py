"""Designs of parameter sweeps: grid, explicit list, Latin hypercube and Monte Carlo.

A design is a table of parameter variants: one row per variant, one column per
varied parameter, addressed by the dotted names of ``drivetrain params``
(``clutch.stiffness``).  The command line describes a varied parameter as

* ``NAME=START:STOP:COUNT``: COUNT evenly spaced values from START to STOP, both
  ends included (grid designs);
* ``NAME=V1,V2,...``: explicit values (grid and list designs);
* ``NAME=START:STOP``: a range, for Latin hypercube and Monte Carlo designs, whose
  number of variants is given separately (``--samples``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from drivetrain.errors import ParameterError
from drivetrain.parameters import Bound, Kind, parameter_info

__all__ = [
    "DESIGN_KINDS",
    "ELEMENT_SECTIONS",
    "element_hint",
    "Design",
    "Vary",
    "grid_design",
    "latin_hypercube",
    "list_design",
    "make_design",
    "monte_carlo",
    "parse_vary",
    "variable_info",
]

DESIGN_KINDS = ("grid", "list", "lhs", "mc")
"""Design names: cartesian grid, explicit list of variants, Latin hypercube, Monte Carlo."""


#: Sections of the non-linear elements' own parameters a sweep of a model with them
#: may vary besides the lash, each with the ``build_model`` keyword (and regimes'
#: attribute) of its element: ``clutch_friction.<field>`` (the clutch faces,
#: :class:`~drivetrain.components.clutch_friction.ClutchFrictionParameters`) and
#: ``dual_mass_flywheel.<field>``
#: (:class:`~drivetrain.components.dual_mass.DualMassFlywheelParameters`).
ELEMENT_SECTIONS = {"clutch_friction": "clutch_friction", "dual_mass_flywheel": "dual_mass"}


def element_hint(section: str) -> str:
    """How to build a model with the element of `section` (for messages)."""
    keyword = ELEMENT_SECTIONS[section]
    cli = ", drivetrain sweep --clutch-slip" if keyword == "clutch_friction" else ""
    return f"build_model(..., {keyword}=...){cli}"


def _element_parameters(section: str):
    """The parameters dataclass of an element section of :data:`ELEMENT_SECTIONS`."""
    if section == "clutch_friction":
        from drivetrain.components.clutch_friction import ClutchFrictionParameters

        return ClutchFrictionParameters
    from drivetrain.components.dual_mass import DualMassFlywheelParameters

    return DualMassFlywheelParameters


def variable_info(name: str):
    """Unit, meaning and allowed values of a name a sweep may vary: a number of the
    vehicle set (:func:`drivetrain.parameters.parameter_info`), a lash parameter,
    ``lash.<location>.<field>`` (a field of
    :class:`~drivetrain.components.backlash.BacklashParameters`; a model with lash
    at that location varies it), or a parameter of a non-linear element,
    ``clutch_friction.<field>`` or ``dual_mass_flywheel.<field>``
    (:data:`ELEMENT_SECTIONS`; a model with that element varies it).

    Raises
    ------
    ParameterError
        For an unknown name, with what is allowed.
    """
    section, _, field = name.partition(".")
    if section in ELEMENT_SECTIONS:
        fields = _element_parameters(section).field_info()
        if field not in fields:
            raise ParameterError(
                f"unknown parameter {name!r} of {section}: expected {section}.<field> with "
                f"a field of {', '.join(fields)}"
            )
        return fields[field]
    if section != "lash":
        return parameter_info(name)
    from drivetrain.components.backlash import LASH_LOCATIONS, BacklashParameters

    fields = BacklashParameters.field_info()
    parts = name.split(".")
    if len(parts) != 3 or parts[1] not in LASH_LOCATIONS or parts[2] not in fields:
        raise ParameterError(
            f"unknown lash parameter {name!r}: expected lash.<location>.<field> with a "
            f"location of {', '.join(LASH_LOCATIONS)} and a field of {', '.join(fields)}"
        )
    return fields[parts[2]]


def _check_values(name: str, values: np.ndarray, what: str = "value") -> None:
    """Finite values inside the physical bound of the parameter."""
    info = variable_info(name)
    bad = values[~np.isfinite(values)]
    if bad.size:
        raise ParameterError(f"{name}: every {what} must be a finite number; got {bad[0]!r}")
    if info.bound is Bound.POSITIVE and np.any(values <= 0):
        raise ParameterError(
            f"{name} = {float(values[values <= 0][0])!r} is not allowed: expected "
            f"{info.requirement()} [{info.unit}]"
        )
    if info.bound is Bound.NON_NEGATIVE and np.any(values < 0):
        raise ParameterError(
            f"{name} = {float(values[values < 0][0])!r} is not allowed: expected "
            f"{info.requirement()} [{info.unit}]"
        )


def _check_name(name: str) -> None:
    info = variable_info(name)  # unknown names: ParameterError with close matches
    if info.kind is not Kind.NUMBER:
        raise ParameterError(
            f"{name} cannot be varied: it is {info.kind.value}, and a sweep varies numbers"
        )


@dataclass(frozen=True)
class Vary:
    """One varied parameter: explicit values, or a range with an optional count.

    Parameters
    ----------
    name : str
        Dotted parameter name (see ``drivetrain params``).
    values : tuple of float, optional
        Explicit values, in the parameter's SI unit.
    start, stop : float, optional
        Range ends [SI unit], ``start < stop``.
    count : int, optional
        Number of evenly spaced values from `start` to `stop`, both included (>= 2);
        only for grids.

    Raises
    ------
    ParameterError
        Unknown name (the message lists close matches), a parameter that is not a
        number, neither or both of values and range given, values outside the
        parameter's physical bound.
    """

    name: str
    values: tuple[float, ...] | None = None
    start: float | None = None
    stop: float | None = None
    count: int | None = None

    def __post_init__(self) -> None:
        _check_name(self.name)
        has_range = self.start is not None or self.stop is not None
        if (self.values is None) == (not has_range):
            raise ParameterError(
                f"{self.name}: give either explicit values or a range START:STOP, not "
                f"{'both' if has_range else 'neither'}"
            )
        if self.values is not None:
            if self.count is not None:
                raise ParameterError(f"{self.name}: COUNT belongs to a range START:STOP:COUNT")
            vals = np.asarray(self.values, dtype=float).reshape(-1)
            if vals.size == 0:
                raise ParameterError(f"{self.name}: the list of values is empty")
            _check_values(self.name, vals)
            object.__setattr__(self, "values", tuple(float(v) for v in vals))
            return
        if self.start is None or self.stop is None:
            raise ParameterError(f"{self.name}: a range needs both START and STOP")
        ends = np.array([self.start, self.stop], dtype=float)
        _check_values(self.name, ends, "range end")
        if not ends[0] < ends[1]:
            raise ParameterError(
                f"{self.name}: range {ends[0]:g}:{ends[1]:g} is empty; START must be below STOP"
            )
        object.__setattr__(self, "start", float(ends[0]))
        object.__setattr__(self, "stop", float(ends[1]))
        if self.count is not None:
            if isinstance(self.count, bool) or not isinstance(self.count, int | np.integer):
                raise ParameterError(f"{self.name}: COUNT = {self.count!r} must be an integer")
            if self.count < 2:
                raise ParameterError(
                    f"{self.name}: COUNT = {self.count} must be >= 2 (both ends are included); "
                    f"for a single value write {self.name}=VALUE"
                )
            object.__setattr__(self, "count", int(self.count))

    @property
    def is_range(self) -> bool:
        """True for ``START:STOP`` or ``START:STOP:COUNT``."""
        return self.values is None

    def grid_values(self) -> np.ndarray:
        """The values of a grid axis: explicit values, or ``linspace(start, stop, count)``."""
        if self.values is not None:
            return np.array(self.values)
        if self.count is None:
            raise ParameterError(
                f"{self.name}: a grid needs START:STOP:COUNT or explicit values V1,V2,...; "
                f"got the range {self.start:g}:{self.stop:g} without COUNT"
            )
        return np.linspace(self.start, self.stop, self.count)

    def bounds(self) -> tuple[float, float]:
        """``(start, stop)`` of a range (Latin hypercube and Monte Carlo designs)."""
        if self.values is not None or self.count is not None:
            got = "explicit values" if self.values is not None else "START:STOP:COUNT"
            raise ParameterError(
                f"{self.name}: Latin hypercube and Monte Carlo designs need a range "
                f"START:STOP (the number of variants is --samples); got {got}"
            )
        assert self.start is not None and self.stop is not None
        return self.start, self.stop


def _number(name: str, text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"--vary {name}: {what} {text.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise ParameterError(f"--vary {name}: {what} {text.strip()!r} is not a finite number")
    return value


def parse_vary(text: str) -> Vary:
    """Parse ``NAME=START:STOP:COUNT``, ``NAME=START:STOP`` or ``NAME=V1,V2,...``.

    Raises
    ------
    ParameterError
        For a malformed text, an unknown name (with close matches) or values outside
        the parameter's bound; the message quotes the text and shows the forms.
    """
    forms = "NAME=START:STOP:COUNT, NAME=START:STOP or NAME=V1,V2,..."
    name, sep, rhs = str(text).partition("=")
    name, rhs = name.strip(), rhs.strip()
    if not sep or not name or not rhs:
        raise ParameterError(
            f"--vary {text!r}: expected {forms}, e.g. clutch.stiffness=300:700:5"
        )
    if ":" in rhs:
        if "," in rhs:
            raise ParameterError(f"--vary {text!r}: use either ':' (a range) or ',' (values)")
        parts = rhs.split(":")
        if len(parts) not in (2, 3):
            raise ParameterError(f"--vary {text!r}: expected {forms}")
        start = _number(name, parts[0], "START")
        stop = _number(name, parts[1], "STOP")
        count = None
        if len(parts) == 3:
            try:
                count = int(parts[2])
            except ValueError:
                raise ParameterError(
                    f"--vary {name}: COUNT {parts[2].strip()!r} is not an integer"
                ) from None
        return Vary(name, start=start, stop=stop, count=count)
    items = [s for s in rhs.split(",")]
    if any(not s.strip() for s in items):
        raise ParameterError(f"--vary {text!r}: an empty value in the list")
    return Vary(name, values=tuple(_number(name, s, "value") for s in items))


@dataclass(frozen=True, eq=False)
class Design:
    """Parameter variants of a sweep.

    Attributes
    ----------
    kind : str
        One of :data:`DESIGN_KINDS`.
    names : tuple of str
        Dotted names of the varied parameters (the columns of `values`).
    values : numpy.ndarray, shape (n_variants, n_names)
        Parameter values [SI units], read-only.
    seed : int or None
        Seed of a random design.
    """

    kind: str
    names: tuple[str, ...]
    values: np.ndarray = field(repr=False)
    seed: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in DESIGN_KINDS:
            raise ParameterError(
                f"design = {self.kind!r} is not allowed; allowed: {', '.join(DESIGN_KINDS)}"
            )
        names = tuple(self.names)
        if not names:
            raise ParameterError("a sweep needs at least one varied parameter")
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"parameter(s) varied more than once: {', '.join(dup)}")
        for n in names:
            _check_name(n)
        values = np.array(self.values, dtype=float)
        if values.ndim != 2 or values.shape[1] != len(names) or values.shape[0] == 0:
            raise ParameterError(
                f"design values must have shape (n_variants >= 1, {len(names)}); "
                f"got {values.shape}"
            )
        for j, n in enumerate(names):
            _check_values(n, values[:, j])
        values.setflags(write=False)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "values", values)

    def __len__(self) -> int:
        return self.values.shape[0]

    @property
    def n_variants(self) -> int:
        """Number of variants (rows)."""
        return self.values.shape[0]

    def column(self, name: str) -> np.ndarray:
        """Values of one varied parameter, one per variant."""
        try:
            return self.values[:, self.names.index(name)]
        except ValueError:
            raise ParameterError(
                f"{name} is not varied in this design; varied: {', '.join(self.names)}"
            ) from None

    def to_dict(self) -> dict[str, np.ndarray]:
        """``{dotted name: values}``."""
        return {n: self.values[:, j] for j, n in enumerate(self.names)}

    def to_dataframe(self):
        """The variants as a table, columns ``"<dotted name> [<unit>]"``."""
        import pandas as pd

        return pd.DataFrame(
            {f"{n} [{variable_info(n).unit}]": self.values[:, j] for j, n in enumerate(self.names)}
        )


def _varies(spec, *, ranges: bool) -> list[Vary]:
    """Vary objects from Vary items or a mapping (name -> values, or name -> (low, high))."""
    if isinstance(spec, Vary):
        return [spec]
    if isinstance(spec, Mapping):
        out = []
        for name, val in spec.items():
            if isinstance(val, Vary):
                out.append(val)
            elif ranges:
                ends = tuple(np.asarray(val, dtype=float).reshape(-1))
                if len(ends) != 2:
                    raise ParameterError(
                        f"{name}: a range is (low, high); got {len(ends)} numbers"
                    )
                out.append(Vary(name, start=ends[0], stop=ends[1]))
            else:
                out.append(Vary(name, values=tuple(np.atleast_1d(np.asarray(val, float)))))
        return out
    if isinstance(spec, str):
        return [parse_vary(spec)]
    items = list(spec)
    return [parse_vary(v) if isinstance(v, str) else v for v in items]


def grid_design(spec) -> Design:
    """Cartesian product of the values of every varied parameter.

    Parameters
    ----------
    spec : sequence of Vary or str, or mapping
        Varied parameters (``Vary``, ``"NAME=START:STOP:COUNT"``, ``"NAME=V1,V2"``),
        or ``{dotted name: values}``.

    Returns
    -------
    Design
        ``prod(len(values))`` variants; the last parameter varies fastest (the order
        of nested loops, as ``itertools.product``).
    """
    varies = _varies(spec, ranges=False)
    axes = [v.grid_values() for v in varies]
    if not axes:
        raise ParameterError("a sweep needs at least one varied parameter")
    mesh = np.meshgrid(*axes, indexing="ij")
    values = np.column_stack([m.reshape(-1) for m in mesh])
    return Design("grid", tuple(v.name for v in varies), values)


def list_design(spec) -> Design:
    """Explicit variants: the i-th value of every parameter makes variant i.

    Parameters
    ----------
    spec : sequence of Vary or str, or mapping
        Explicit values of equal length per parameter, e.g.
        ``{"clutch.stiffness": [400, 600], "clutch.damping": [8, 12]}`` (two variants).
    """
    varies = _varies(spec, ranges=False)
    for v in varies:
        if v.values is None:
            raise ParameterError(
                f"{v.name}: a list design needs explicit values V1,V2,...; got a range"
            )
    lengths = {v.name: len(v.values) for v in varies}  # type: ignore[arg-type]
    if len(set(lengths.values())) > 1:
        detail = ", ".join(f"{k}: {n}" for k, n in lengths.items())
        raise ParameterError(f"a list design needs equally many values per parameter ({detail})")
    values = np.column_stack([np.array(v.values) for v in varies]) if varies else np.empty((0, 0))
    return Design("list", tuple(v.name for v in varies), values)


def _samples(samples) -> int:
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 1:
        raise ParameterError(f"samples = {samples!r} must be an integer >= 1")
    return int(samples)


def _seed(seed):
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed = {seed!r} must be an integer >= 0")
    return int(seed)


def latin_hypercube(spec, samples: int, seed: int | None = None) -> Design:
    """Latin hypercube sample of the parameter ranges.

    Parameters
    ----------
    spec : sequence of Vary or str, or mapping
        Ranges: ``Vary(name, start=, stop=)``, ``"NAME=START:STOP"`` or
        ``{dotted name: (low, high)}``.
    samples : int
        Number of variants.
    seed : int, optional
        Seed of the generator; the same seed gives the same design.

    Notes
    -----
    ``scipy.stats.qmc.LatinHypercube``: each range is cut into `samples` equal
    strata, and every stratum of every parameter holds exactly one variant.
    """
    from scipy.stats import qmc

    varies = _varies(spec, ranges=True)
    n, seed = _samples(samples), _seed(seed)
    bounds = np.array([v.bounds() for v in varies])
    try:
        sampler = qmc.LatinHypercube(d=len(varies), rng=seed)
    except TypeError:  # scipy < 1.15 names the argument seed
        sampler = qmc.LatinHypercube(d=len(varies), seed=seed)
    unit = sampler.random(n)
    values = bounds[:, 0] + unit * (bounds[:, 1] - bounds[:, 0])
    return Design("lhs", tuple(v.name for v in varies), values, seed)


def monte_carlo(spec, samples: int, seed: int | None = None) -> Design:
    """Independent uniform samples in the parameter ranges.

    Parameters
    ----------
    spec : sequence of Vary or str, or mapping
        Ranges, as for :func:`latin_hypercube`.
    samples : int
        Number of variants.
    seed : int, optional
        Seed of ``numpy.random.default_rng``; the same seed gives the same design.
    """
    varies = _varies(spec, ranges=True)
    n, seed = _samples(samples), _seed(seed)
    bounds = np.array([v.bounds() for v in varies])
    rng = np.random.default_rng(seed)
    values = bounds[:, 0] + rng.random((n, len(varies))) * (bounds[:, 1] - bounds[:, 0])
    return Design("mc", tuple(v.name for v in varies), values, seed)


def make_design(
    spec: Sequence[Vary | str] | Mapping,
    kind: str = "grid",
    samples: int | None = None,
    seed: int | None = None,
) -> Design:
    """A design by name, as the command line builds it.

    Parameters
    ----------
    spec : sequence of Vary or str, or mapping
        Varied parameters.
    kind : {"grid", "list", "lhs", "mc"}
        Design.
    samples : int, optional
        Number of variants of ``lhs`` and ``mc`` (required there, refused elsewhere).
    seed : int, optional
        Seed of ``lhs`` and ``mc``.
    """
    if kind not in DESIGN_KINDS:
        raise ParameterError(
            f"design = {kind!r} is not allowed; allowed: {', '.join(DESIGN_KINDS)}"
        )
    if kind in ("lhs", "mc"):
        if samples is None:
            raise ParameterError(f"the {kind} design needs the number of variants (--samples N)")
        make = latin_hypercube if kind == "lhs" else monte_carlo
        return make(spec, samples, seed)
    if samples is not None or seed is not None:
        raise ParameterError(
            f"--samples and --seed belong to the lhs and mc designs, not to {kind}"
        )
    return grid_design(spec) if kind == "grid" else list_design(spec)
