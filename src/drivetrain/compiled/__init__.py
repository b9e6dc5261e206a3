"""Compiled simulation kernels generated from symbolic equations.

:func:`compile_system` turns plain sympy equations (states, parameters, right-hand
sides, outputs) into a generated numba module with the right-hand side, outputs,
exact Jacobian and derived parameters of that system (:mod:`.codegen`), cached in
the cache directory (:mod:`drivetrain.cache`).  The integrators are ordinary
modules of this package, written once for every system: Dormand-Prince 5(4)
(:mod:`.dopri5`), RODAS4 (:mod:`.rosenbrock`), the drivers with the stiffness
switch of method ``"auto"`` (:mod:`.integrators`), the output of a step
(:mod:`.output`, :mod:`.dense`) and its summary figures (:mod:`.summary`).  The
generated module binds them to its system (:mod:`.binding`), so numba compiles
them specialised to it and caches the machine code: later processes start without
compiling.

Examples
--------
>>> import sympy as sp
>>> x, v, k, c = sp.symbols("x v k c")
>>> system = compile_system([x, v], [k, c], [v, -k * x - c * v], {"position": x})
>>> t, X, Y = system.simulate([1.0, 0.0], [[4.0, 0.1]], [0.0, 5.0], [0.0, 1.0, 5.0])
"""

from drivetrain._lazy import lazy_names

# Submodule of each public name.  They are imported on first use, so that a module
# that needs only the cache directory (the derived-equations cache of
# drivetrain.models) does not import numba.
_PUBLIC = {
    "STATUS_MESSAGES": "results",
    "STIFFNESS_LIMIT": "layout",
    "SUMMARY_FIELDS": "layout",
    "SUPPORTED_FUNCTIONS": "printer",
    "BatchResult": "results",
    "EventRun": "results",
    "CompiledSystem": "system",
    "StiffnessEstimate": "system",
    "compile_system": "system",
    "kernel_cache_dir": "cache",
}

__all__ = [
    "STATUS_MESSAGES",
    "STIFFNESS_LIMIT",
    "SUMMARY_FIELDS",
    "SUPPORTED_FUNCTIONS",
    "BatchResult",
    "CompiledSystem",
    "EventRun",
    "StiffnessEstimate",
    "compile_system",
    "kernel_cache_dir",
]


__getattr__, __dir__ = lazy_names(__name__, _PUBLIC)
