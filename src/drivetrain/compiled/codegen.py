"""Generate the source of one kernel module from symbolic equations.

The generated module holds only what is specific to the system:

- ``derive(p, q)``: parameter-only subexpressions q of a segment's parameters p;
- ``_rhs``, ``_jac``, ``_tgrad`` (all ``(t, x, p, q, out)``): the right-hand side,
  its exact Jacobian and its partial derivative in time (a plain module: no
  ``_tgrad``, which only the compiled Rosenbrock method uses, and ``_jac`` only
  where its caller asks for it);
- ``_outputs_block`` and ``_monitors_block``: the outputs (all, or the monitored
  ones) at a block of grid points, and ``_monitor_coeffs``: the power-basis
  coefficients of affine monitored outputs over a step;
- in a plain module, ``_constants(p, c)``: the system's parameter-only
  expressions (a model's energy weights), ``NCONST`` of them;
- the constants ``NX``, ``NP``, ``NQ``, ``NOUT``, ``NMON``, ``MON_AFFINE``, and in a
  kernel module ``HAS_TIME`` and ``SYSTEM``, the module's handle
  (:class:`drivetrain.compiled.binding.SystemHandle`);
- the kernels callers use, each one line that binds an integrator of
  :mod:`drivetrain.compiled.integrators` to ``SYSTEM``: ``batch_<method>``
  (a single run is a batch of one), ``segment_is_stiff``, and ``rhs``, ``outputs``, ``jac``
  (``(t, x, p, out)``).  numba compiles each with the
  integrator specialised to this system and caches it next to the module.

The integrators themselves are ordinary modules of this package; a hash of their
source is written into every generated module, so that a change of them gives a
new module name and therefore new cache entries.

Transformations that make the inner functions cheap:

- Subexpressions that depend on the parameters only (equivalent inertias, 1/I,
  the throttle factor of an engine law, constant Jacobian entries) are evaluated
  once per segment by ``derive(p, q)`` into the vector q; the inner functions
  take q as well.  A power ``b**e`` with a positive parameter-only base b and a
  state-dependent exponent becomes ``exp(e * log(b))`` with log(b) in q (relative
  difference of the order of ``|e log b|`` machine epsilons).
- An exponential of time and parameters only (the throttle factor of an engine
  law during a ramp) is memoised in two more slots of q: the right-hand side, the
  Jacobian, the time derivative and the outputs (at each grid point) compute it
  only when its argument differs from that of the previous call, so a constant
  throttle costs one exponential per segment.  The values are those of
  computing it every time.  Likewise a power ``b**e`` with a positive base b of
  time and parameters and a state-dependent exponent (the engine map's throttle
  term raised to a power of the engine speed) becomes ``exp(e * log(b))`` with
  log(b) memoised: one exponential per call instead of a general power.
- Every function body is the output of ``sympy.cse``.

The inner functions never allocate and are compiled without numba's reference
counting (``_nrt=False``): they are called at every stage and output point, where
the reference-count updates of their array arguments would cost more than the
arithmetic.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import sympy

from drivetrain.compiled.layout import METHODS
from drivetrain.compiled.printer import NumbaPrinter

__all__ = [
    "GENERATOR_VERSION",
    "SymbolicSystem",
    "generate_source",
    "hoist_parameters",
    "integrator_fingerprint",
]

#: Part of every generated module, so that a change of the generator changes the
#: hash of the source and therefore the cache entry.
GENERATOR_VERSION = "13"

_LEAF = '@njit(cache=True, error_model="numpy", _nrt=False)'
_KERNEL_IMPORTS = (
    "import numpy as np",
    "from numba import njit",
    "",
    "from drivetrain.compiled import integrators as _integrators",
    *(f"from drivetrain.compiled import {m} as _method_{m}" for m in METHODS),
    "from drivetrain.compiled.binding import SystemHandle",
    "from drivetrain.compiled.special import heaviside as _heaviside",
    "from drivetrain.compiled.special import sign as _sign",
)
_PLAIN_IMPORTS = (
    "from drivetrain.compiled.functions import heaviside as _heaviside",
    "from drivetrain.compiled.functions import sign as _sign",
)
_ARRAY_IMPORTS = ("import numpy as np",)
_PUBLIC = '@njit(cache=True, error_model="numpy")'
_NOGIL = '@njit(cache=True, error_model="numpy", nogil=True)'


@dataclass(frozen=True)
class SymbolicSystem:
    """Equations in the internal symbols, ready for code generation.

    Attributes
    ----------
    states, params : tuple of sympy.Symbol
        Internal real symbols standing for ``x[i]`` and ``p[j]``.
    time : sympy.Symbol
        Internal real symbol standing for ``t``.
    rhs : tuple of sympy.Expr
        Right-hand sides, one per state.
    outputs : tuple of sympy.Expr
        Output expressions in output order.
    monitors : tuple of int
        Indices into `outputs` of the monitored outputs.
    labels : dict
        Caller's names of the internal symbols, written as comments.
    output_names : tuple of str
        Caller's names of the outputs, written as comments.
    constants : tuple of sympy.Expr
        Expressions of the parameters only (a model's energy weights), written as
        ``_constants(p, c)`` in the plain module.
    inputs : tuple of sympy.Symbol
        Internal real symbols standing for ``u[k]``: inputs that the caller sets at
        every call (a plain module only; none by default).
    groups : tuple of (str, tuple of sympy.Expr)
        Further quantities at one point, each group a function
        ``_group_<name>(t, x, u, p, q, out)``. A kernel module takes one group only,
        ``events``: the quantities its regime events watch
        (:mod:`drivetrain.compiled.events`), ``_group_events(t, x, p, q, out)``.
    """

    states: tuple[sympy.Symbol, ...]
    params: tuple[sympy.Symbol, ...]
    time: sympy.Symbol
    rhs: tuple[sympy.Expr, ...]
    outputs: tuple[sympy.Expr, ...]
    monitors: tuple[int, ...]
    labels: dict[sympy.Symbol, str]
    output_names: tuple[str, ...]
    constants: tuple[sympy.Expr, ...] = ()
    inputs: tuple[sympy.Symbol, ...] = ()
    groups: tuple[tuple[str, tuple[sympy.Expr, ...]], ...] = ()


class _Hoister:
    """Replace parameter-only subexpressions by symbols q_k (shared registry)."""

    def __init__(self, params: Sequence[sympy.Symbol], time: sympy.Symbol | None = None):
        self.params = frozenset(params)
        self.derived: dict[sympy.Expr, sympy.Symbol] = {}
        self.time = time
        # (function name, argument) -> symbol; "exp" or "log" of time and parameters.
        self.memo: dict[tuple[str, sympy.Expr], sympy.Symbol] = {}

    def _param_only(self, e: sympy.Basic) -> bool:
        return e.free_symbols <= self.params

    def _register(self, e: sympy.Expr) -> sympy.Expr:
        if e.is_Atom:
            return e
        sym = self.derived.get(e)
        if sym is None:
            sym = sympy.Symbol(f"_dtq{len(self.derived)}", real=True)
            self.derived[e] = sym
        return sym

    def __call__(self, e: sympy.Basic) -> sympy.Basic:
        if e.is_Atom:
            return e
        if isinstance(e, (sympy.logic.boolalg.Boolean, sympy.Rel)):
            # Conditions stay comparisons; their operands may be hoisted.
            return e.func(*[self(a) for a in e.args])
        if self._param_only(e):
            return self._register(e)
        if isinstance(e, sympy.Piecewise):
            return sympy.Piecewise(*[(self(v), self(c)) for v, c in e.args], evaluate=False)
        if isinstance(e, (sympy.Add, sympy.Mul)):
            fixed = [a for a in e.args if self._param_only(a)]
            moving = [self(a) for a in e.args if not self._param_only(a)]
            if len(fixed) == 1 and fixed[0].is_Atom:
                head = fixed
            elif fixed:
                head = [self._register(e.func(*fixed))]
            else:
                head = []
            return e.func(*(head + moving), evaluate=False)
        if (
            self.time is not None
            and isinstance(e, sympy.exp)
            and e.free_symbols <= self.params | {self.time}
        ):
            # exp of time and parameters only (a throttle law): the same argument
            # as at the previous call (a constant throttle) gives the same value.
            return self._memoised("exp", self(e.args[0]))
        if (
            isinstance(e, sympy.Pow)
            and self._param_only(e.base)
            and not e.base.is_number
            and e.base.is_positive
        ):
            # Parameter factors of the exponent merge with log(b) into one q.
            return sympy.exp(self(sympy.Mul(e.exp, sympy.log(e.base))), evaluate=False)
        if (
            self.time is not None
            and isinstance(e, sympy.Pow)
            and not e.exp.is_number
            and e.base.free_symbols <= self.params | {self.time}
            and e.base.is_positive
        ):
            # b(t, p)**e(x): exp(e * log b) with log b memoised like exp above.
            log_b = self._memoised("log", self(e.base))
            return sympy.exp(sympy.Mul(self(e.exp), log_b), evaluate=False)
        return e.func(*[self(a) for a in e.args], evaluate=False)

    def _memoised(self, func: str, arg: sympy.Expr) -> sympy.Symbol:
        # Arguments may contain earlier memo symbols: creation order is evaluation order.
        sym = self.memo.get((func, arg))
        if sym is None:
            sym = sympy.Symbol(f"_dtm{len(self.memo)}", real=True)
            self.memo[(func, arg)] = sym
        return sym


def hoist_parameters(
    groups: Sequence[Sequence[sympy.Expr]], params: Sequence[sympy.Symbol]
) -> tuple[list[list[sympy.Expr]], list[tuple[sympy.Symbol, sympy.Expr]]]:
    """Move parameter-only subexpressions of all `groups` into derived symbols.

    Parameters
    ----------
    groups : list of list of sympy.Expr
        Expression lists (right-hand side, Jacobian, outputs, ...).
    params : list of sympy.Symbol
        Parameter symbols.

    Returns
    -------
    groups : list of list of sympy.Expr
        The expressions with derived symbols.
    derived : list of (sympy.Symbol, sympy.Expr)
        Derived symbols and their parameter-only expressions, in index order.
    """
    new, derived, _ = _hoist(groups, params)
    return new, derived


def _hoist(groups, params, time=None, memo_groups=()):
    """:func:`hoist_parameters`, and memo symbols of exp/log(time, parameters) in `memo_groups`.

    Returns the groups, the derived symbols and ``[(symbol, function, argument), ...]``
    of the memoised exponentials and logarithms, in evaluation order.
    """
    plain = _Hoister(params)
    memo = _Hoister(params, time)
    memo.derived = plain.derived  # one registry of derived symbols for both
    new = [
        [(memo if i in memo_groups else plain)(sympy.sympify(e)) for e in g]
        for i, g in enumerate(groups)
    ]
    derived = [(sym, expr) for expr, sym in plain.derived.items()]
    return new, derived, [(sym, func, arg) for (func, arg), sym in memo.memo.items()]


def _body(
    exprs: Sequence[sympy.Expr],
    targets: Sequence[str],
    names: dict[sympy.Symbol, str],
    loads: dict[sympy.Symbol, str],
    inner_loads: dict[sympy.Symbol, str] | None = None,
    loop: str | None = None,
    zero_dirac: bool = False,
    memo: Sequence[tuple[sympy.Symbol, str, sympy.Expr, int]] = (),
    arrays: bool = False,
) -> list[str]:
    """Lines of a function body assigning `exprs` to `targets` after CSE.

    `loads` are written first (only those of used symbols); with `loop`, the
    `inner_loads` and the assignments form the body of that loop.
    """
    exprs = [sympy.sympify(e) for e in exprs]
    if not exprs:
        return ["    pass"]
    replacements, reduced = sympy.cse(exprs, symbols=sympy.numbered_symbols("c_"))
    names = dict(names)
    for sym, _ in replacements:
        names[sym] = str(sym)
    printer = NumbaPrinter(names, zero_dirac=zero_dirac, arrays=arrays)
    used: set[sympy.Symbol] = set()
    for _, e in replacements:
        used |= e.free_symbols
    for e in reduced:
        used |= e.free_symbols
    # A memo argument may use an earlier memo symbol: close `used` over them.
    for sym, _, arg, _ in reversed(memo):
        if sym in used:
            used |= arg.free_symbols
    memo = [m for m in memo if m[0] in used]
    lines = [line for sym, line in loads.items() if sym in used]
    memo_lines = []
    for sym, func, arg, slot in memo:
        # q[slot] holds the last argument (NaN after derive), q[slot + 1] its value.
        a = f"{names[sym]}_arg"
        memo_lines += [
            f"    {a} = {printer(arg)}",
            f"    if {a} != q[{slot}]:",
            f"        q[{slot}] = {a}",
            f"        q[{slot + 1}] = math.{func}({a})",
            f"    {names[sym]} = q[{slot + 1}]",
        ]
    inner = [line for sym, line in (inner_loads or {}).items() if sym in used]
    if loop is None:
        lines += memo_lines
    else:
        # In a loop over grid points the argument moves with each point's time.
        inner += memo_lines
    inner += [f"    {sym} = {printer(e)}" for sym, e in replacements]
    inner += [f"    {tg} = {printer(e)}" for tg, e in zip(targets, reduced, strict=True)]
    if loop is not None:
        lines.append(f"    {loop}")
        inner = ["    " + line for line in inner]
    return lines + inner


def _is_affine(expr: sympy.Expr, states, time: sympy.Symbol) -> bool:
    """True if `expr` is affine in the states with coefficients free of states and time."""
    expr = sympy.sympify(expr)
    if time in expr.free_symbols:
        return False
    moving = set(states)
    return all(not (sympy.diff(expr, s).free_symbols & moving) for s in states)


_MAG = sympy.Symbol("_dtmag", positive=True)


def _monitor_coefficients(system: SymbolicSystem):
    """Expressions of ``_monitor_coeffs`` and its coefficient symbols, or None.

    For affine monitors y_j = g_j(x), a step's continuous extension
    x + th*(c1 + th*(c2 + th*(c3 + th*c4))) gives the polynomial
    y_j = A0 + th*(A1 + th*(A2 + th*(A3 + th*A4))) with A0 = g_j(x) and
    Ak = dg_j/dx . ck; A5 = |g_j(0)| + mag * sum_i |dg_j/dx_i|, with mag >=
    max_i (|x_i| + sum_k |ck_i|) from the caller, bounds the magnitude of the terms,
    from which the rounding of either evaluation follows (the sums of |dg_j/dx_i| are
    parameters only: evaluated once per segment).
    """
    monitors = [system.outputs[i] for i in system.monitors]
    if not monitors or not all(_is_affine(g, system.states, system.time) for g in monitors):
        return None
    nx = len(system.states)
    coeff = [[sympy.Symbol(f"_dtc{k}_{i}", real=True) for i in range(nx)] for k in range(4)]
    zero = {s: 0 for s in system.states}
    exprs = []
    for g in monitors:
        g = sympy.sympify(g)
        grad = [sympy.diff(g, s) for s in system.states]
        exprs.append(g)
        for ck in coeff:
            exprs.append(sympy.Add(*[d * c for d, c in zip(grad, ck, strict=True) if d != 0]))
        exprs.append(sympy.Abs(g.subs(zero))
                     + _MAG * sympy.Add(*[sympy.Abs(d) for d in grad if d != 0]))
    return exprs, coeff


def _function(decorator: str, signature: str, doc: str, lines: list[str]) -> str:
    head = [decorator] if decorator else []
    return "\n".join(head + [f"def {signature}:", f'    """{doc}"""'] + lines) + "\n"


def generate_source(system: SymbolicSystem, *, compiled: bool = True,
                    jacobian: bool = True, arrays: bool = False) -> str:
    """Python source of the kernel module of `system`.

    Parameters
    ----------
    system : SymbolicSystem
        Equations in internal symbols.
    compiled : bool
        True: the numba kernel module.  False: the functions of the system that
        scipy's integrators call (``derive``, ``_rhs``, ``_jac``,
        ``_outputs_block``) and ``_constants`` as plain Python, without numba,
        monitors, integrators or the time derivative
        (:class:`drivetrain.compiled.plain.PlainSystem`).  A system with inputs
        has them after the states in every signature (``_rhs(t, x, u, p, q, dx)``,
        ``_outputs_block(tt, k0, XT, UT, m, p, q, Y)`` with ``UT[k][r]`` the
        input k at point r) and one function per group; only a plain module has
        inputs or groups.
    jacobian : bool
        Whether a plain module has ``_jac``.  Deriving the Jacobian and its
        common subexpressions is most of the generation time; a module whose
        callers never evaluate it (the phases of a non-linear model: scipy's
        methods run as fast on their own difference quotients) goes without.  A
        kernel module always has it (the Rosenbrock method).
    arrays : bool
        A plain module whose functions take numpy arrays: each parameter ``p[j]``
        may be a column of many variants' values, and every result is then a
        column too (or a number, where it is the same for all), so that one call
        evaluates a sweep's variants at once (the parameter-only ``_constants`` of
        :class:`drivetrain.models.batch.BatchModel`).  Numpy's functions stand for
        ``math``'s, ``np.where`` for a conditional (every branch is evaluated), and
        nothing is memoised.

    Returns
    -------
    str
        Module source; its hash names the cache entry.
    """
    if compiled and (system.inputs or any(name != "events" for name, _ in system.groups)):
        raise ValueError("inputs and groups other than 'events' are written in plain "
                         "modules only")
    if compiled and not jacobian:
        raise ValueError("a kernel module has the Jacobian: its Rosenbrock method needs it")
    if compiled and arrays:
        raise ValueError("a kernel module takes floats; arrays are for plain modules")
    nx = len(system.states)
    nout = len(system.outputs)
    f = sympy.Matrix(system.rhs)
    jac_entries = [(i, j) for i in range(nx) for j in range(nx)] if jacobian else []
    jac = f.jacobian(sympy.Matrix(system.states)) if jacobian else None
    tgrad = list(f.diff(system.time)) if compiled else []
    affine = _monitor_coefficients(system) if compiled else None
    nmon = len(system.monitors)
    # The functions called at every stage or grid point memoise exponentials and
    # logarithms of time and parameters (two slots of q each, after the derived
    # parameters).
    groups, derived, memo_args = _hoist(
        [
            list(system.rhs),
            [jac[i, j] for i, j in jac_entries],
            tgrad,
            list(system.outputs),
            affine[0] if affine else [],
            *[list(exprs) for _, exprs in system.groups],
        ],
        system.params,
        system.time,
        # a memo compares its argument with the last one: a number, not an array
        memo_groups=() if arrays else (0, 1, 2, 3, *range(5, 5 + len(system.groups))),
    )
    g_rhs, g_jac, g_tgrad, g_out, g_coeff = groups[:5]
    g_groups = groups[5:]
    memo = [(sym, func, arg, len(derived) + 2 * k)
            for k, (sym, func, arg) in enumerate(memo_args)]

    names = {s: f"x_{i}" for i, s in enumerate(system.states)}
    names.update({s: f"p_{j}" for j, s in enumerate(system.params)})
    names.update({s: f"q_{k}" for k, (s, _) in enumerate(derived)})
    names[system.time] = "t"
    names.update({sym: f"m_{k}" for k, (sym, _, _, _) in enumerate(memo)})
    x_loads = {s: f"    x_{i} = x[{i}]  # {system.labels[s]}"
               for i, s in enumerate(system.states)}
    names.update({s: f"u_{k}" for k, s in enumerate(system.inputs)})
    x_loads.update({s: f"    u_{k} = u[{k}]  # {system.labels[s]}"
                    for k, s in enumerate(system.inputs)})
    pq_loads = {s: f"    p_{j} = p[{j}]  # {system.labels[s]}"
                for j, s in enumerate(system.params)}
    pq_loads.update({s: f"    q_{k} = q[{k}]" for k, (s, _) in enumerate(derived)})
    # Output functions evaluate a block of m grid points (tt[k0 + r], XT[:, r]):
    # parameters are loaded once and the loop over points can be vectorised.
    # A plain module takes lists (rows of XT, rows of Y): Python floats compute
    # several times faster than numpy's scalars.
    xt, yk = ("XT[{i}, r]", "Yk[r, {i}]") if compiled else ("XT[{i}][r]", "Yk[r][{i}]")
    block_loads = {system.time: "    t = tk[r]"}
    block_loads.update({s: f"    x_{i} = {xt.format(i=i)}  # {system.labels[s]}"
                        for i, s in enumerate(system.states)})
    block_loads.update({s: f"    u_{k} = UT[{k}][r]  # {system.labels[s]}"
                        for k, s in enumerate(system.inputs)})
    xu = "x, u" if system.inputs else "x"
    xtu = "XT, UT" if system.inputs else "XT"

    def body(exprs, targets, zero_dirac=False):
        return _body(exprs, targets, names, {**x_loads, **pq_loads}, zero_dirac=zero_dirac,
                     memo=memo, arrays=arrays)

    if affine:
        c_loads = {}
        names[_MAG] = "mag"
        for k, ck in enumerate(affine[1]):
            for i, sym in enumerate(ck):
                names[sym] = f"c{k + 1}_{i}"
                c_loads[sym] = f"    c{k + 1}_{i} = c{k + 1}[{i}]"
        coeff_body = _body(g_coeff, [f"A[{j}, {m}]" for j in range(nmon) for m in range(6)],
                           names, {**x_loads, **c_loads, **pq_loads})
    else:
        coeff_body = ["    pass"]

    def block_body(exprs, targets, out):
        # Views of the block (tk, and Yk for Y) avoid index wrap-around arithmetic.
        lines = _body(exprs, targets, names, pq_loads, block_loads, "for r in range(m):",
                      memo=memo, arrays=arrays)
        head = ["    tk = tt[k0:k0 + m]"] if any("tk[r]" in line for line in lines) else []
        if out == "Y":
            head.append("    Yk = Y[k0:k0 + m]")
        return head + lines

    leaf = _LEAF if compiled else ""
    flavour = "numba kernels" if compiled else ("numpy arrays" if arrays else "plain Python")
    imports = _KERNEL_IMPORTS if compiled else (_ARRAY_IMPORTS if arrays else _PLAIN_IMPORTS)
    parts = [
        f"# Generated by drivetrain.compiled (generator version {GENERATOR_VERSION}, "
        f"{flavour}).",
        f"# Integrators: {integrator_fingerprint()}",
        "# States: " + ", ".join(f"x[{i}]={system.labels[s]}"
                                 for i, s in enumerate(system.states)),
        "# Parameters: " + ", ".join(f"p[{j}]={system.labels[s]}"
                                     for j, s in enumerate(system.params)),
        "# Outputs: " + ", ".join(f"y[{i}]={n}" for i, n in enumerate(system.output_names)),
        "import math",
        "",
        *imports,
        "",
        f"NX = {nx}",
        f"NP = {len(system.params)}",
        f"NQ = {len(derived) + 2 * len(memo)}",
        f"NOUT = {nout}",
        f"NMON = {nmon}",
        f"MON_AFFINE = {bool(affine)}",
        *([f"HAS_TIME = {any(e != 0 for e in tgrad)}",
           f"NEV = {sum(len(exprs) for _, exprs in system.groups)}",
           "SYSTEM = SystemHandle(__name__)"]
          if compiled else [f"NCONST = {len(system.constants)}"]),
        "",
        _function(leaf, "derive(p, q)",
                  "Parameter-only subexpressions, once per segment.",
                  body([e for _, e in derived], [f"q[{k}]" for k in range(len(derived))])
                  + [f"    q[{slot}] = math.nan" for _, _, _, slot in memo]),
        _function(leaf, f"_rhs(t, {xu}, p, q, dx)", "Right-hand side dx/dt = f(t, x, p).",
                  body(g_rhs, [f"dx[{i}]" for i in range(nx)])),
    ]
    if jacobian:
        parts.append(_function(
            leaf, f"_jac(t, {xu}, p, q, J)", "Exact Jacobian J[i, j] = d f_i / d x_j.",
            body(g_jac, [f"J[{i}, {j}]" for i, j in jac_entries], zero_dirac=True)))
    if compiled:
        parts.append(_function(
            leaf, f"_tgrad(t, {xu}, p, q, ft)", "Partial derivative d f / d t.",
            body(g_tgrad, [f"ft[{i}]" for i in range(nx)], zero_dirac=True)))
    parts.append(_function(leaf, f"_outputs_block(tt, k0, {xtu}, m, p, q, Y)",
                           "Outputs Y[k0 + r] = g(tt[k0 + r], XT[:, r], p) for r < m.",
                           block_body(g_out, [yk.format(i=i) for i in range(nout)], "Y")))
    for (name, _), exprs in zip(system.groups, g_groups, strict=True):
        parts.append(_function(leaf, f"_group_{name}(t, {xu}, p, q, out)",
                               f"The quantities of group {name!r} at one point.",
                               body(exprs, [f"out[{i}]" for i in range(len(exprs))])))
    if not compiled:
        # a plain module has no monitors: they serve the batch kernels' figures
        p_loads = {s: f"    p_{j} = p[{j}]  # {system.labels[s]}"
                   for j, s in enumerate(system.params)}
        parts.append(_function(
            "", "_constants(p, c)", "Parameter-only expressions c[k] = h_k(p).",
            _body(system.constants, [f"c[{k}]" for k in range(len(system.constants))],
                  names, p_loads, arrays=arrays)))
        return "\n".join(parts)
    if not system.groups:
        # every kernel module has the function: the event code calls it by name
        parts.append(_function(leaf, "_group_events(t, x, p, q, out)",
                               "The quantities of group 'events' at one point (none).",
                               ["    pass"]))
    parts += [
        _function(leaf, "_monitors_block(tt, k0, XT, m, p, q, YM)",
                  "Monitored outputs YM[j, r] at the grid points k0 + r, r < m.",
                  block_body([g_out[i] for i in system.monitors],
                             [f"YM[{j}, r]" for j in range(len(system.monitors))], "YM")),
        _function(leaf, "_monitor_coeffs(x, c1, c2, c3, c4, mag, p, q, A)",
                  "Power-basis coefficients A[j, :5] of the affine monitors over a step, "
                  "and A[j, 5].", coeff_body),
    ]
    return "\n".join(parts + _bindings())


# The kernels of a generated module: (name, arguments, integrator call).
_BATCH_ARGS = "X0, P, tb, tout, rtol, atol, max_steps, X, Y, S, flags, t_from, status, stats"
_EVENTS_ARGS = "x0, P, tb, tout, rtol, atol, max_steps, X, Y, flags, stats, EV, R"


def _bindings() -> list[str]:
    """Source of the kernels that bind the integrators to the module's SYSTEM."""
    kernels = []
    for method in METHODS:
        marker = f"_method_{method}.method_segment"
        kernels.append((f"batch_{method}", _BATCH_ARGS,
                        f"batch(SYSTEM, {marker}, {_BATCH_ARGS})"))
        # one run with regime events (a model with lash): compiled where it is called
        kernels.append((f"events_{method}", _EVENTS_ARGS,
                        f"events(SYSTEM, {marker}, {_EVENTS_ARGS})"))
    kernels += [
        ("segment_is_stiff", "t, x, p, hmax, rtol, atol",
         "segment_is_stiff(SYSTEM, t, x, p, hmax, rtol, atol)"),
        ("rhs", "t, x, p, dx", "evaluate_rhs(SYSTEM, t, x, p, dx)"),
        ("outputs", "t, x, p, y", "evaluate_outputs(SYSTEM, t, x, p, y)"),
        ("jac", "t, x, p, J", "evaluate_jac(SYSTEM, t, x, p, J)"),
    ]
    # batch_<method> releases the GIL: chunks of variants run in threads
    return [f"{_NOGIL if name.startswith('batch_') else _PUBLIC}\n"
            f"def {name}({args}):\n    return _integrators.{call}\n"
            for name, args, call in kernels]


def integrator_fingerprint() -> str:
    """SHA-256 of the source of this package's modules (written into every module).

    A generated module runs the integrators, which import more of the package; all
    of it is hashed, so that no module a kernel runs can be left out.
    """
    h = hashlib.sha256()
    for path in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    return h.hexdigest()
