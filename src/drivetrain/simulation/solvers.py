"""The integrators a time response runs with, as objects.

:func:`drivetrain.simulation.simulate` takes one with ``solver=``, and a sweep
(:func:`drivetrain.sweep.run_sweep`) one of the compiled ones:

* :class:`Scipy` -- ``scipy.integrate.solve_ivp`` on the model's generated
  plain-Python system, with one of its methods or ``"auto"`` (LSODA, or Radau with
  the model's Jacobian where the model is stiff over the run). It runs every model
  with regimes (lash, a slipping clutch, a controller): regime changes are terminal
  events of its restart loop.
* :class:`Dopri5`, :class:`Rosenbrock`, :class:`Auto` -- the compiled kernels
  (numba, :mod:`drivetrain.compiled`): Dormand-Prince 5(4), the Rosenbrock method
  RODAS4 (stiff), or the choice between the two at every segment by a stiffness test.
  They run every model with regimes too, its regime events located in their step
  loop (:mod:`drivetrain.compiled.events`): lash and spring stages restart a segment
  there, a clutch that locks or slips stops the kernel of its phase, and the run goes
  on in the other phase's kernel.
  Each is a :class:`Compiled` solver of a method of
  :data:`drivetrain.compiled.layout.METHODS`; a method added there is
  ``Compiled(name)`` and its name, without a class of its own.

A solver may also be named by a string (:func:`solver_of`): a scipy method,
``"dopri5"`` or ``"rosenbrock"``; ``"auto"`` is the default of each entry point
(scipy's for single runs, the compiled switch for sweeps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial

from drivetrain.compiled.layout import METHODS
from drivetrain.errors import ParameterError

__all__ = [
    "Solver",
    "Scipy",
    "Compiled",
    "Dopri5",
    "Rosenbrock",
    "Auto",
    "solver_of",
    "SCIPY_METHODS",
    "REGIME_METHODS",
    "COMPILED_SOLVERS",
    "SOLVER_NAMES",
]

#: Methods of :class:`Scipy` (``"auto"``: LSODA, or Radau where the model is stiff).
SCIPY_METHODS = ("auto", "LSODA", "Radau", "BDF", "RK45", "DOP853")

#: Methods of :class:`Scipy` that integrate a model with regimes (lash contact and a
#: light friction plate bring fast modes: the method must cope with stiffness;
#: ``"auto"`` is LSODA there).
REGIME_METHODS = ("auto", "LSODA", "Radau", "BDF")


class Solver:
    """An integrator of time responses.

    Attributes
    ----------
    name : str
        The method's name as results report it (``info["method"]``) and the compiled
        kernels know it.
    compiled : bool
        True for the numba kernels (:mod:`drivetrain.compiled`).
    """

    name: str = ""
    compiled: bool = False

    def check_regimes(self, model, controller=None) -> None:
        """ParameterError unless this solver integrates `model`, a model with regimes,
        with `controller` (an engine-torque controller or None)."""
        raise ParameterError(
            f"solver = {self!r}: a model with regimes (lash, a slipping clutch, an "
            "engine-torque controller) runs with Scipy() and one of the methods "
            f"{', '.join(REGIME_METHODS)}"
        )


@dataclass(frozen=True)
class Scipy(Solver):
    """``scipy.integrate.solve_ivp`` with one of its methods.

    Parameters
    ----------
    method : str
        One of :data:`SCIPY_METHODS`. ``"auto"`` (default) is LSODA, or Radau IIA with
        the model's Jacobian where :func:`drivetrain.simulation.simulate.stiffness_index`
        exceeds :data:`~drivetrain.simulation.simulate.STIFF_INDEX`; for a model with
        regimes it is LSODA.
    max_step : float
        Largest step [s] (default no limit).
    """

    method: str = "auto"
    max_step: float = math.inf

    def __post_init__(self) -> None:
        if self.method not in SCIPY_METHODS:
            raise ParameterError(
                f"Scipy method = {self.method!r}; allowed: {', '.join(SCIPY_METHODS)}"
            )
        m = self.max_step
        if isinstance(m, bool) or not isinstance(m, int | float) or math.isnan(m) or m <= 0:
            raise ParameterError(f"Scipy max_step = {m!r} s must be a number > 0")

    @property
    def name(self) -> str:
        return self.method

    def check_regimes(self, model, controller=None) -> None:
        if self.method not in REGIME_METHODS:
            super().check_regimes(model, controller)


@dataclass(frozen=True)
class Compiled(Solver):
    """A compiled kernel (:mod:`drivetrain.compiled`) with one of its methods.

    Parameters
    ----------
    method : str
        One of :data:`drivetrain.compiled.layout.METHODS`.
    """

    method: str = "auto"
    compiled = True

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ParameterError(
                f"Compiled method = {self.method!r}; allowed: {', '.join(METHODS)}"
            )

    def check_regimes(self, model, controller=None) -> None:
        # every model with regimes: lash, damper stages and the clutch are events of
        # the kernels (drivetrain.compiled.events), a controller's law is in them
        return None

    @property
    def name(self) -> str:
        return self.method


@dataclass(frozen=True)
class Dopri5(Compiled):
    """The compiled Dormand-Prince 5(4) method with dense output (explicit)."""

    method: str = field(default="dopri5", init=False, repr=False)


@dataclass(frozen=True)
class Rosenbrock(Compiled):
    """The compiled Rosenbrock method RODAS4 with the model's exact Jacobian (stiff)."""

    method: str = field(default="rosenbrock", init=False, repr=False)


@dataclass(frozen=True)
class Auto(Compiled):
    """The compiled kernels, Dormand-Prince or RODAS4 chosen at the start of every
    segment by the stiffness test of :mod:`drivetrain.compiled.auto`."""

    method: str = field(default="auto", init=False, repr=False)


_NAMED = {cls().method: cls for cls in (Dopri5, Rosenbrock, Auto)}

#: The compiled solvers by name: the class of each method, or :class:`Compiled`.
COMPILED_SOLVERS = {m: _NAMED.get(m, partial(Compiled, m)) for m in METHODS}

#: The names :func:`solver_of` takes for a single run (``"auto"`` is scipy's).
SOLVER_NAMES = (*SCIPY_METHODS, *(m for m in METHODS if m not in SCIPY_METHODS))


def solver_of(spec, *, what: str = "solver", compiled_only: bool = False) -> Solver:
    """The solver `spec` names.

    Parameters
    ----------
    spec : Solver or str
        A solver, or a name: one of :data:`SCIPY_METHODS` (``"auto"`` is
        ``Scipy("auto")``) or of the compiled methods, ``"dopri5"`` or
        ``"rosenbrock"`` (:data:`COMPILED_SOLVERS`).
    what : str
        The parameter's name in error messages.
    compiled_only : bool
        Allow the compiled solvers only; ``"auto"`` is then :class:`Auto`.

    Raises
    ------
    ParameterError
        For anything else, with the names allowed.
    """
    if isinstance(spec, Solver):
        if compiled_only and not spec.compiled:
            raise ParameterError(
                f"{what} = {spec!r}: a compiled solver is needed here "
                f"({', '.join(COMPILED_SOLVERS)})"
            )
        return spec
    if isinstance(spec, str):
        if spec in COMPILED_SOLVERS and (compiled_only or spec != "auto"):
            return COMPILED_SOLVERS[spec]()
        if not compiled_only and spec in SCIPY_METHODS:
            return Scipy(spec)
    names = COMPILED_SOLVERS if compiled_only else SOLVER_NAMES
    raise ParameterError(
        f"{what} = {spec!r}; allowed: a Solver (Scipy, Dopri5, Rosenbrock, Auto, Compiled) "
        "or one of "
        f"{', '.join(names)}"
    )
