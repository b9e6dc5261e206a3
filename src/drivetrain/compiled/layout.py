"""Names and array layouts shared by the kernels and their Python callers.

Plain constants, without numba, so that :mod:`drivetrain.compiled.system` can check
arguments and size arrays before anything is compiled.

- ``flags`` selects what an integration writes: ``FLAG_STATES`` the states on the
  grid, ``FLAG_OUTPUTS`` the outputs, ``FLAG_SUMMARY`` the summary figures of the
  monitored outputs (``SUMMARY_FIELDS``, the last axis of the summary array).
- ``stats`` (length ``NSTATS``) of a run: function evaluations, Jacobian
  evaluations, accepted steps, rejected steps, segments integrated with the
  Rosenbrock method, time of failure, segment of failure and the number of regime
  events (:mod:`drivetrain.compiled.events`).
"""

from __future__ import annotations

__all__ = [
    "FLAG_OUTPUTS",
    "FLAG_STATES",
    "FLAG_SUMMARY",
    "METHODS",
    "NSTATS",
    "NSUMMARY",
    "STIFFNESS_LIMIT",
    "STOPPED",
    "SUMMARY_FIELDS",
    "TOO_MANY_EVENTS",
]

FLAG_STATES = 1
FLAG_OUTPUTS = 2
FLAG_SUMMARY = 4

NSTATS = 8

#: Status of a run with more regime events than its record holds.
TOO_MANY_EVENTS = 6

#: Status of a run that an event stopped (the structure changes there: the caller
#: goes on in the other one); stats[5] and stats[6] hold its time and segment.
STOPPED = 7

#: Names of the summary figures, in the order of the last axis of the summary array.
SUMMARY_FIELDS = (
    "max",
    "t_max",
    "min",
    "t_min",
    "final",
    "abs_max",
    "first_peak",
    "t_first_peak",
    "first_trough",
    "t_first_trough",
    "p2p_first_cycle",
)
NSUMMARY = len(SUMMARY_FIELDS)

#: Integration methods of the compiled kernels. Each is the module of this package of
#: its name, whose ``method_segment`` integrates one segment with the arguments of
#: every method (:mod:`drivetrain.compiled.integrators`); a generated kernel module
#: has ``batch_<method>`` for each.
METHODS = ("dopri5", "rosenbrock", "auto")

#: Boundary of the stability region of Dormand-Prince 5(4) on the negative real
#: axis (|h lambda| ~ 3.3); ``method="auto"`` compares rho(J) * h with it.
STIFFNESS_LIMIT = 3.3
