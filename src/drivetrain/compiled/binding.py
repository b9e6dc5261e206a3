"""How the integrators call the functions of a generated system.

A generated kernel module (:mod:`drivetrain.compiled.codegen`) defines the
model-specific functions: ``derive`` (parameter-only subexpressions q of a segment),
``_rhs``, ``_jac``, ``_tgrad``, ``_outputs_block``, ``_monitors_block`` and
``_monitor_coeffs``, and the constants ``NX``, ``NQ``, ``NMON``, ``MON_AFFINE`` and
``HAS_TIME``.  It also holds ``SYSTEM = SystemHandle(__name__)``.  The integrators
take that handle as their first argument and call, for example,
``rhs(system, t, x, p, q, dx)``; when numba compiles an integrator for the handle,
each such call is resolved to a direct call of the module's own function and each
constant to a literal, so the machine code is that of an integrator written for
this one system.

Why a handle and not the functions themselves: numba passes a jitted function as
a value by the address of its Python object, and a compiled function that holds
such an address cannot be cached on disk; nor is the type of a jitted function
the same in two processes.  The numba type of a handle is its key (the module
name, a hash of the module's source), so the kernels that the generated module
binds (``run_dopri5 = ...`` calling :func:`drivetrain.compiled.integrators.run`)
are cached next to the module, and a later process loads them without compiling.

:class:`Static` is the general mechanism (a Python object whose numba type is its
key); :class:`drivetrain.compiled.integrators.Method` uses it too, so that a driver
compiles only the method it is given.  Without numba's JIT
(``NUMBA_DISABLE_JIT=1``) the same functions run as Python and call the module's
functions directly.
"""

from __future__ import annotations

import sys

from numba import types
from numba.core.imputils import lower_constant
from numba.extending import models, overload, register_model, typeof_impl

__all__ = [
    "Static",
    "StaticType",
    "SystemHandle",
    "derive",
    "has_time",
    "jac",
    "monitor_coeffs",
    "monitors_affine",
    "monitors_block",
    "n_derived",
    "n_monitors",
    "n_states",
    "outputs_block",
    "rhs",
    "tgrad",
]


class Static:
    """A value whose identity numba knows at compile time.

    Parameters
    ----------
    key : str
        What tells two values apart; functions taking the value are compiled once
        per key, and code holding the value as a constant stays cacheable.
    """

    def __init__(self, key: str):
        self.key = key

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.key!r})"

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and other.key == self.key

    def __hash__(self) -> int:
        return hash((type(self).__name__, self.key))


class StaticType(types.Type):
    """numba type of a :class:`Static` value: its class name and key."""

    def __init__(self, kind: str, key: str):
        self.kind = kind
        self.key_ = key
        super().__init__(name=f"{kind}({key})")


# The value carries no data at run time: everything is in its type.
register_model(StaticType)(models.OpaqueModel)


@lower_constant(StaticType)
def _lower_static(context, builder, ty, pyval):
    return context.get_dummy_value()


@typeof_impl.register(Static)
def _typeof_static(val, c):
    return StaticType(type(val).__name__, val.key)


class SystemHandle(Static):
    """The generated module named `key`, as the integrators' first argument."""

    @property
    def module(self):
        """The generated module (imported by ``cache.load_kernel_module``)."""
        return sys.modules[self.key]


def _module(system_type: StaticType):
    return sys.modules[system_type.key_]


# Each function below runs as Python without the JIT; compiled, its overload binds
# the call to the module's function at compile time (inline: no call of its own).


def derive(system, p, q):
    """Parameter-only subexpressions of the segment's parameters p, into q."""
    system.module.derive(p, q)


@overload(derive, inline="always")
def _derive(system, p, q):
    fn = _module(system).derive
    return lambda system, p, q: fn(p, q)


def rhs(system, t, x, p, q, dx):
    """Right-hand side dx = f(t, x, p)."""
    system.module._rhs(t, x, p, q, dx)


@overload(rhs, inline="always")
def _rhs(system, t, x, p, q, dx):
    fn = _module(system)._rhs
    return lambda system, t, x, p, q, dx: fn(t, x, p, q, dx)


def jac(system, t, x, p, q, J):
    """Exact Jacobian J[i, j] = d f_i / d x_j."""
    system.module._jac(t, x, p, q, J)


@overload(jac, inline="always")
def _jac(system, t, x, p, q, J):
    fn = _module(system)._jac
    return lambda system, t, x, p, q, J: fn(t, x, p, q, J)


def tgrad(system, t, x, p, q, ft):
    """Partial derivative ft = d f / d t."""
    system.module._tgrad(t, x, p, q, ft)


@overload(tgrad, inline="always")
def _tgrad(system, t, x, p, q, ft):
    fn = _module(system)._tgrad
    return lambda system, t, x, p, q, ft: fn(t, x, p, q, ft)


def outputs_block(system, tt, k0, XT, m, p, q, Y):
    """Outputs Y[k0 + r] at the times tt[k0 + r] and states XT[:, r], r < m."""
    system.module._outputs_block(tt, k0, XT, m, p, q, Y)


@overload(outputs_block, inline="always")
def _outputs_block(system, tt, k0, XT, m, p, q, Y):
    fn = _module(system)._outputs_block
    return lambda system, tt, k0, XT, m, p, q, Y: fn(tt, k0, XT, m, p, q, Y)


def monitors_block(system, tt, k0, XT, m, p, q, YM):
    """Monitored outputs YM[j, r] at the times tt[k0 + r] and states XT[:, r], r < m."""
    system.module._monitors_block(tt, k0, XT, m, p, q, YM)


@overload(monitors_block, inline="always")
def _monitors_block(system, tt, k0, XT, m, p, q, YM):
    fn = _module(system)._monitors_block
    return lambda system, tt, k0, XT, m, p, q, YM: fn(tt, k0, XT, m, p, q, YM)


def monitor_coeffs(system, x, c1, c2, c3, c4, mag, p, q, A):
    """Power-basis coefficients A[j, :5] of affine monitors over a step, and A[j, 5].

    The step's continuous extension is x + th*(c1 + th*(c2 + th*(c3 + th*c4)));
    A[j, 5] bounds the magnitude of the terms of monitor j (mag bounds the states').
    """
    system.module._monitor_coeffs(x, c1, c2, c3, c4, mag, p, q, A)


@overload(monitor_coeffs, inline="always")
def _monitor_coeffs(system, x, c1, c2, c3, c4, mag, p, q, A):
    fn = _module(system)._monitor_coeffs
    return lambda system, x, c1, c2, c3, c4, mag, p, q, A: fn(x, c1, c2, c3, c4, mag, p, q, A)


# Constants of the system: literals in the compiled integrators.


def _constant(name: str):
    def value(system):
        return getattr(system.module, name)

    @overload(value, inline="always")
    def _value(system):
        literal = getattr(_module(system), name)
        return lambda system: literal

    value.__name__ = value.__qualname__ = name.lower()
    return value


n_states = _constant("NX")
n_states.__doc__ = "Number of states."
n_derived = _constant("NQ")
n_derived.__doc__ = "Length of the vector q of derived parameters and memoised values."
n_monitors = _constant("NMON")
n_monitors.__doc__ = "Number of monitored outputs."
monitors_affine = _constant("MON_AFFINE")
monitors_affine.__doc__ = "True if every monitored output is affine in the states."
has_time = _constant("HAS_TIME")
has_time.__doc__ = "True if the right-hand side depends on time explicitly."
