"""How the integrators call the functions of a generated system.

A generated kernel module (:mod:`drivetrain.compiled.codegen`) defines the
model-specific functions: ``derive`` (parameter-only subexpressions q of a segment),
``_rhs``, ``_jac``, ``_tgrad``, ``_outputs_block``, ``_monitors_block``,
``_monitor_coeffs`` and ``_group_events``, and the constants ``NX``, ``NQ``, ``NMON``,
``MON_AFFINE``, ``HAS_TIME`` and ``NEV``.  It also holds
``SYSTEM = SystemHandle(__name__)``.  The integrators take that handle as their
first argument and call, for example,
``rhs(system, t, x, p, q, dx)``; when numba compiles an integrator for the handle,
each such call is resolved to a direct call of the module's own function and each
constant to a literal (the handle's attributes are typed from the module), so the
machine code is that of an integrator written for this one system.  The functions
here are inlined into the integrators: no layer of calls of their own, which numba
would compile, link and optimise once more.

Why a handle and not the functions themselves: numba passes a jitted function as
a value by the address of its Python object, and a compiled function that holds
such an address cannot be cached on disk; nor is the type of a jitted function
the same in two processes.  The numba type of a handle is its key (the module
name, a hash of the module's source), so the kernels that the generated module
binds (``batch_dopri5 = ...`` calling :func:`drivetrain.compiled.integrators.batch`)
are cached next to the module, and a later process loads them without compiling.
(A jitted function passed to an inlined function, as the drivers take a method's
segment function, is no value at run time: inlined, it is a direct call.)

:class:`Static` is the general mechanism (a Python object whose numba type is its
key).  Without numba's JIT
(``NUMBA_DISABLE_JIT=1``) the same functions run as Python and call the module's
functions directly.
"""

from __future__ import annotations

import sys

from numba import njit, types
from numba.core.dispatcher import Dispatcher
from numba.core.imputils import lower_constant, lower_getattr_generic
from numba.core.typing.templates import AttributeTemplate, infer_getattr
from numba.extending import models, register_model, typeof_impl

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
    "n_events",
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

    def __getattr__(self, name: str):
        # The module's functions and constants (how the integrators reach them
        # when they run as Python, without numba's JIT).
        if name.startswith("__") or name == "key":
            raise AttributeError(name)
        return getattr(self.module, name)


# Compiled, an attribute of a handle is resolved at compile time: a function of the
# module to that function (a direct call), an int or bool constant to a literal.
# The functions below are inlined into their callers (no function of their own to
# compile); without the JIT they run as Python and reach the module through
# SystemHandle.__getattr__.


def _attribute_type(typ: StaticType, attr: str):
    value = getattr(sys.modules[typ.key_], attr, None)
    if isinstance(value, bool | int):
        return types.literal(value)
    if isinstance(value, Dispatcher):
        return types.Dispatcher(value)
    return None


@infer_getattr
class _SystemAttributes(AttributeTemplate):
    key = StaticType

    def generic_resolve(self, typ, attr):
        if typ.kind == SystemHandle.__name__:
            return _attribute_type(typ, attr)
        return None


@lower_getattr_generic(StaticType)
def _lower_attribute(context, builder, typ, value, attr):
    ty = _attribute_type(typ, attr)
    if isinstance(ty, types.Literal):
        return context.get_constant(ty.literal_type, ty.literal_value)
    return context.get_dummy_value()  # a function: called directly, no value


@njit(inline="always")
def derive(system, p, q):
    """Parameter-only subexpressions of the segment's parameters p, into q."""
    system.derive(p, q)


@njit(inline="always")
def rhs(system, t, x, p, q, dx):
    """Right-hand side dx = f(t, x, p)."""
    system._rhs(t, x, p, q, dx)


@njit(inline="always")
def jac(system, t, x, p, q, J):
    """Exact Jacobian J[i, j] = d f_i / d x_j."""
    system._jac(t, x, p, q, J)


@njit(inline="always")
def tgrad(system, t, x, p, q, ft):
    """Partial derivative ft = d f / d t."""
    system._tgrad(t, x, p, q, ft)


@njit(inline="always")
def outputs_block(system, tt, k0, XT, m, p, q, Y):
    """Outputs Y[k0 + r] at the times tt[k0 + r] and states XT[:, r], r < m."""
    system._outputs_block(tt, k0, XT, m, p, q, Y)


@njit(inline="always")
def monitors_block(system, tt, k0, XT, m, p, q, YM):
    """Monitored outputs YM[j, r] at the times tt[k0 + r] and states XT[:, r], r < m."""
    system._monitors_block(tt, k0, XT, m, p, q, YM)


@njit(inline="always")
def monitor_coeffs(system, x, c1, c2, c3, c4, mag, p, q, A):
    """Power-basis coefficients A[j, :5] of affine monitors over a step, and A[j, 5].

    The step's continuous extension is x + th*(c1 + th*(c2 + th*(c3 + th*c4)));
    A[j, 5] bounds the magnitude of the terms of monitor j (mag bounds the states').
    """
    system._monitor_coeffs(x, c1, c2, c3, c4, mag, p, q, A)


# Constants of the system: literals in the compiled integrators.


@njit(inline="always")
def n_states(system):
    """Number of states."""
    return system.NX


@njit(inline="always")
def n_derived(system):
    """Length of the vector q of derived parameters and memoised values."""
    return system.NQ


@njit(inline="always")
def n_events(system):
    """Number of quantities the regime events may watch (group ``events``)."""
    return system.NEV


@njit(inline="always")
def n_monitors(system):
    """Number of monitored outputs."""
    return system.NMON


@njit(inline="always")
def monitors_affine(system):
    """True if every monitored output is affine in the states."""
    return system.MON_AFFINE


@njit(inline="always")
def has_time(system):
    """True if the right-hand side depends on time explicitly."""
    return system.HAS_TIME
