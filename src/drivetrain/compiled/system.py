"""Compile symbolic equations into numba kernels and simulate them.

A manoeuvre is split into segments at the breakpoints of its inputs; each segment
has its own full parameter vector, so a throttle step is a different parameter
vector in the next segment.  The state is continuous across breakpoints and each
segment starts with a fresh step-size estimate.  An output time equal to a
breakpoint belongs to the segment that starts there (the last time of the grid
to the last segment).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from drivetrain.cache import (
    discard_entry,
    entry_key,
    load_entry,
    load_kernel_module,
    record_kernel_files,
    store_entry,
)
from drivetrain.compiled.layout import (
    FLAG_OUTPUTS,
    FLAG_STATES,
    FLAG_SUMMARY,
    METHODS,
    NSTATS,
    NSUMMARY,
    STOPPED,
    SUMMARY_FIELDS,
)
from drivetrain.compiled.results import STATUS_MESSAGES, BatchResult, EventRun
from drivetrain.errors import ModelError, ParameterError, SimulationError

if TYPE_CHECKING:
    import sympy

    from drivetrain.compiled.codegen import SymbolicSystem

__all__ = ["CompiledSystem", "StiffnessEstimate", "compile_system", "symbolic_system"]

#: Chunks of variants per thread of a batch: many more than one, so that threads
#: that drew cheap variants take further chunks (variants differ in cost).
CHUNKS_PER_THREAD = 16
#: Variants per chunk at least: each chunk is one kernel call from Python, whose
#: overhead a batch of a hundred variants would otherwise feel.
MIN_CHUNK = 8

_POOL: list = []  # the batch threads, started once per process: [executor, size]


def _executor(threads: int):
    """A pool of at least `threads` threads, kept for the later batches of the process."""
    from concurrent.futures import ThreadPoolExecutor

    if not _POOL or _POOL[1] < threads:
        if _POOL:
            _POOL[0].shutdown(wait=False)
        _POOL[:] = [ThreadPoolExecutor(max_workers=threads,
                                       thread_name_prefix="drivetrain-batch"), threads]
    return _POOL[0]


def _in_threads(run_chunk, n: int, threads: int) -> None:
    """``run_chunk(a, b)`` over chunks ``[a, b)`` of ``range(n)``, in `threads` threads.

    A kernel that is compiled (or loaded from the cache) on first use is so once:
    numba compiles under a lock and the other threads then find the result.
    """
    per = max(1, min(CHUNKS_PER_THREAD, n // (threads * MIN_CHUNK)))
    size = max(1, -(-n // (threads * per)))
    chunks = [(a, min(a + size, n)) for a in range(0, n, size)]
    if threads == 1 or len(chunks) == 1:
        for a, b in chunks:
            run_chunk(a, b)
        return
    futures = [_executor(threads).submit(run_chunk, a, b) for a, b in chunks]
    try:
        for future in futures:
            future.result()
    except BaseException:  # an error or an interrupt: start no further chunk
        for future in futures:
            future.cancel()
        raise


def _label(sym: sympy.Symbol) -> str:
    return str(sym).encode("unicode_escape").decode("ascii")


# sympy and the code generator are imported where a system is compiled: a
# CompiledSystem of an already generated module (a sweep started from its stored
# plan) needs neither, and importing sympy costs about a third of a second.


def generate_source(symbolic: SymbolicSystem, *, compiled: bool = True,
                    jacobian: bool = True, arrays: bool = False) -> str:
    """:func:`drivetrain.compiled.codegen.generate_source`, imported on first use."""
    from drivetrain.compiled.codegen import generate_source as generate

    return generate(symbolic, compiled=compiled, jacobian=jacobian, arrays=arrays)


def _check_symbols(seq, what: str) -> tuple[sympy.Symbol, ...]:
    import sympy

    if isinstance(seq, sympy.Symbol):
        raise ModelError(f"{what} must be a list of sympy symbols, not the single symbol {seq}")
    out = tuple(seq)
    for s in out:
        if not isinstance(s, sympy.Symbol):
            raise ModelError(f"{what} must contain sympy symbols; got {s!r} ({type(s).__name__})")
    if len(set(out)) != len(out):
        dup = sorted({str(s) for s in out if out.count(s) > 1})
        raise ModelError(f"{what} contains the symbol(s) {', '.join(dup)} more than once")
    return out


class StiffnessEstimate(NamedTuple):
    """Result of :meth:`CompiledSystem.stiffness` (the rule of method ``"auto"``)."""

    stiff: bool
    """True where method ``"auto"`` integrates the segment with the Rosenbrock method."""
    spectral_radius: float
    """Upper bound of the spectral radius of df/dx [1/s]."""
    expected_step: float
    """Step the explicit method would take for accuracy alone [s]."""


def _check_inputs(states, params, rhs, outputs, time, monitors):
    """Validated inputs of :func:`compile_system`; ModelError names what is wrong."""
    import sympy

    from drivetrain.compiled.printer import check_supported

    states = _check_symbols(states, "states")
    params = _check_symbols(params, "params")
    if not states:
        raise ModelError("states must contain at least one symbol")
    if time is not None and not isinstance(time, sympy.Symbol):
        raise ModelError(f"time must be a sympy symbol or None; got {time!r}")
    clash = set(states) & set(params)
    if clash:
        raise ModelError(f"symbol(s) {sorted(map(str, clash))} are both states and params")
    if time is not None and (time in states or time in params):
        raise ModelError(f"the time symbol {time} is also a state or parameter")
    rhs = [sympy.sympify(e) for e in rhs]
    if len(rhs) != len(states):
        raise ModelError(
            f"rhs has {len(rhs)} expressions for {len(states)} states; give one per state"
        )
    if not isinstance(outputs, Mapping):
        raise ModelError("outputs must be a dict mapping output names to expressions")
    out_names = tuple(outputs)
    for name in out_names:
        if not isinstance(name, str) or not name:
            raise ModelError(f"output names must be non-empty strings; got {name!r}")
    out_exprs = [sympy.sympify(outputs[n]) for n in out_names]
    if monitors is None:
        mon = tuple(range(len(out_names)))
    else:
        if isinstance(monitors, str):
            monitors = [monitors]
        unknown = [m for m in monitors if m not in out_names]
        if unknown:
            raise ModelError(f"monitors {unknown} are not outputs; outputs are {list(out_names)}")
        if len(set(monitors)) != len(monitors):
            raise ModelError(f"monitors contains duplicates: {list(monitors)}")
        mon = tuple(out_names.index(m) for m in monitors)

    allowed = set(states) | set(params) | ({time} if time is not None else set())
    checked = [
        (f"rhs[{i}] (d{_label(s)}/dt)", e)
        for i, s, e in zip(range(len(states)), states, rhs, strict=True)
    ]
    checked += [(f"output {n!r}", e) for n, e in zip(out_names, out_exprs, strict=True)]
    for what, e in checked:
        if not isinstance(e, sympy.Expr):
            raise ModelError(f"{what} must be a sympy expression; got {e!r}")
        stray = e.free_symbols - allowed
        if stray:
            raise ModelError(
                f"{what} uses {', '.join(sorted(map(str, stray)))}, which is neither a "
                "state, a parameter nor the time symbol; add it to params (or pass time=)"
            )
        check_supported(e, what)

    return states, params, rhs, out_names, out_exprs, mon


def compile_system(
    states: Sequence[sympy.Symbol],
    params: Sequence[sympy.Symbol],
    rhs: Sequence[sympy.Expr],
    outputs: Mapping[str, sympy.Expr],
    time: sympy.Symbol | None = None,
    monitors: Sequence[str] | None = None,
    events: Sequence[sympy.Expr] = (),
) -> CompiledSystem:
    """Generate, cache and load the numba kernels of an ODE system.

    Parameters
    ----------
    states : list of sympy.Symbol
        State variables x, in the order of the state vector.
    params : list of sympy.Symbol
        Parameters p, in the order of the parameter vector.  They stay runtime
        inputs, so one compiled kernel serves every parameter variant.
    rhs : list of sympy.Expr
        dx_i/dt, one expression per state, in the states, params and `time`.
        Supported functions: see :data:`drivetrain.compiled.printer.SUPPORTED_FUNCTIONS`
        (relational conditions of ``Piecewise`` may use states, params and time).
    outputs : dict of str to sympy.Expr
        Named output expressions.
    time : sympy.Symbol, optional
        The time symbol, if the expressions use time explicitly.
    monitors : list of str, optional
        Names of the outputs with summary figures in
        :meth:`CompiledSystem.simulate_batch`; default all outputs.
    events : list of sympy.Expr, optional
        Quantities that regime events may watch besides the states (kind 1 rows of
        the event table of :meth:`CompiledSystem.simulate_events`), as outputs.

    Returns
    -------
    CompiledSystem

    Raises
    ------
    ModelError
        If the symbols or expressions are inconsistent or use unsupported functions.
    SimulationError
        If numba is not installed.

    Notes
    -----
    The Jacobian df/dx is derived symbolically (exact); derivatives of
    discontinuous functions (``Heaviside``, ``sign``) are taken as zero.  The
    generated module and numba's machine code are kept in the cache directory
    (:mod:`drivetrain.cache`), so a later process loads them instead of generating
    and compiling again.
    """
    symbolic, names = symbolic_system(states, params, rhs, outputs, time, monitors,
                                      groups={"events": list(events)} if events else None)
    if importlib.util.find_spec("numba") is None:
        raise SimulationError(
            "compiled kernels need numba; install it with pip install 'drivetrain[fast]'"
        )
    source = _cached_source(symbolic, compiled=True)
    module = load_kernel_module(source)
    states, params, out_names, monitor_names = names
    return CompiledSystem(
        module=module,
        state_names=states,
        param_names=params,
        output_names=out_names,
        monitor_names=monitor_names,
        source=source,
    )


def symbolic_system(states, params, rhs, outputs, time=None, monitors=None, constants=(), *,
                    inputs=(), groups=None):
    """The checked equations in internal symbols, ready for the code generator.

    The arguments are those of :func:`compile_system`; `constants`, expressions of
    the parameters only (:attr:`SymbolicSystem.constants`); and for a plain module
    `inputs` (symbols the caller sets at every call, ``u[k]``) and `groups` (name ->
    list of expressions: further functions at one point; see
    :func:`drivetrain.compiled.codegen.generate_source`).

    Returns
    -------
    symbolic : drivetrain.compiled.codegen.SymbolicSystem
    names : tuple of tuple of str
        State, parameter, output and monitor names.
    """
    import sympy

    from drivetrain.compiled.codegen import SymbolicSystem

    inputs = tuple(inputs)
    groups = {str(k): list(v) for k, v in (groups or {}).items()}
    n_in = len(inputs)
    # inputs are checked as parameters and group entries as outputs
    checked = dict(outputs)
    checked.update({f"{g}[{i}]": e for g, exprs in groups.items() for i, e in enumerate(exprs)})
    states, params, rhs, out_names, out_exprs, mon = _check_inputs(
        states, list(params) + list(inputs), rhs, checked, time,
        monitors if monitors is not None else list(outputs),
    )
    params, inputs = params[: len(params) - n_in], params[len(params) - n_in:]
    n_out = len(outputs)
    group_exprs, out_names, out_exprs = out_exprs[n_out:], out_names[:n_out], out_exprs[:n_out]
    constants = [sympy.sympify(e) for e in constants]
    for k, e in enumerate(constants):
        stray = e.free_symbols - set(params)
        if stray:
            raise ModelError(f"constant {k} uses {', '.join(sorted(map(str, stray)))}, which "
                             "is not a parameter; constants are functions of the params only")
    xs = tuple(sympy.Symbol(f"_dtx{i}", real=True) for i in range(len(states)))
    ps = tuple(sympy.Symbol(f"_dtp{j}", real=True) for j in range(len(params)))
    us = tuple(sympy.Symbol(f"_dtu{k}", real=True) for k in range(n_in))
    ts = sympy.Symbol("_dtt", real=True)
    given = set(states + params + inputs + ((time,) if time is not None else ()))
    if set(xs + ps + us + (ts,)) & given:
        raise ModelError("real symbols named _dtx<i>, _dtp<j>, _dtu<k> and _dtt are reserved")
    sub = dict(zip(states, xs, strict=True))
    sub.update(zip(params, ps, strict=True))
    sub.update(zip(inputs, us, strict=True))
    if time is not None:
        sub[time] = ts
    labels = {x: _label(s) for s, x in zip(states, xs, strict=True)}
    labels.update({p: _label(s) for s, p in zip(params, ps, strict=True)})
    labels.update({u: _label(s) for s, u in zip(inputs, us, strict=True)})
    labels[ts] = _label(time) if time is not None else "t"
    it = iter(e.xreplace(sub) for e in group_exprs)
    symbolic = SymbolicSystem(
        states=xs,
        params=ps,
        time=ts,
        rhs=tuple(e.xreplace(sub) for e in rhs),
        outputs=tuple(e.xreplace(sub) for e in out_exprs),
        monitors=mon,
        labels=labels,
        output_names=tuple(n.encode("unicode_escape").decode("ascii") for n in out_names),
        constants=tuple(e.xreplace(sub) for e in constants),
        inputs=us,
        groups=tuple((g, tuple(next(it) for _ in exprs)) for g, exprs in groups.items()),
    )
    names = (
        tuple(str(s) for s in states),
        tuple(str(s) for s in params),
        out_names,
        tuple(out_names[i] for i in mon),
    )
    return symbolic, names


def _cached_source(symbolic: SymbolicSystem, *, compiled: bool, jacobian: bool = True,
                   arrays: bool = False) -> str:
    """The generated module of `symbolic`, from the cache when generated before.

    `compiled`, `jacobian` and `arrays` are those of :func:`generate_source`.
    """
    import sympy

    key = entry_key(
        "sources",
        sympy.srepr(symbolic.rhs),
        sympy.srepr(symbolic.outputs),
        sympy.srepr(symbolic.constants),
        repr(symbolic.monitors),
        repr(sorted((str(k), v) for k, v in symbolic.labels.items())),
        repr(symbolic.output_names),
        repr((len(symbolic.states), len(symbolic.params))),
        sympy.srepr(symbolic.groups),
        repr(len(symbolic.inputs)),
        "kernels" if compiled else ("arrays" if arrays else "plain"),
        "jacobian" if jacobian else "no jacobian",
    )
    entry = load_entry("sources", key)
    source = entry.get("source") if isinstance(entry, dict) else None
    if not isinstance(source, str):
        if entry is not None:
            discard_entry("sources", key, "not a generated module")
        source = generate_source(symbolic, compiled=compiled, jacobian=jacobian,
                                 arrays=arrays)
        store_entry("sources", key, {"source": source})
    return source


class CompiledSystem:
    """Numba kernels of one ODE system with its integrators.

    Create with :func:`compile_system`.

    Attributes
    ----------
    state_names, param_names, output_names, monitor_names : tuple of str
        Names in vector order.
    rhs, outputs, jac : numba dispatcher
        ``rhs(t, x, p, dx)``, ``outputs(t, x, p, y)``, ``jac(t, x, p, J)``; they
        write into the last argument (float64 arrays).
    source : str
        Generated module source.
    module_path : pathlib.Path
        File of the generated module in the kernel cache.
    """

    def __init__(self, module, state_names, param_names, output_names, monitor_names, source):
        self._module = module
        self.state_names = tuple(state_names)
        self.param_names = tuple(param_names)
        self.output_names = tuple(output_names)
        self.monitor_names = tuple(monitor_names)
        self.source = source
        self.module_path = Path(module.__file__)
        self.rhs = module.rhs
        self.outputs = module.outputs
        self.jac = module.jac
        self._overloads: dict[str, int] = {}

    def _kernel(self, name: str):
        """The kernel `name` of the module."""
        return getattr(self._module, name)

    def needs_compiling(self, name: str) -> bool:
        """True if calling kernel `name` (``batch_dopri5``, ...) will compile it first.

        It will unless this process has compiled or loaded it, or numba's cache
        holds an index of it beside the module (numba then loads the machine code,
        or compiles again if that does not fit this machine).
        """
        kernel = self._kernel(name)
        if getattr(kernel, "overloads", None) is None or kernel.overloads:
            return False  # run as Python, or already compiled in this process
        pycache = self.module_path.parent / "__pycache__"
        stem = self.module_path.stem
        return not any(pycache.glob(f"{stem}.{name}-*.nbi"))

    def _call(self, name: str, *args):
        """Call kernel `name` with `args`, then record what numba wrote (:meth:`_called`)."""
        try:
            return self._kernel(name)(*args)
        finally:
            self._called(name)

    def _called(self, name: str) -> None:
        """After a kernel call: record the files numba wrote if it compiled something."""
        overloads = getattr(getattr(self._module, name), "overloads", None)
        if overloads is None:  # run as Python (NUMBA_DISABLE_JIT): nothing compiled
            return
        count = len(overloads)
        if self._overloads.get(name) != count:
            self._overloads[name] = count
            record_kernel_files(self._module)

    def __repr__(self) -> str:
        return (
            f"CompiledSystem(states={list(self.state_names)}, n_params={self.n_params}, "
            f"outputs={list(self.output_names)})"
        )

    @property
    def n_states(self) -> int:
        """Number of states."""
        return len(self.state_names)

    @property
    def n_params(self) -> int:
        """Number of parameters."""
        return len(self.param_names)

    @property
    def n_outputs(self) -> int:
        """Number of outputs."""
        return len(self.output_names)

    @property
    def n_events(self) -> int:
        """Number of quantities that regime events may watch besides the states (the
        `events` of :func:`compile_system`)."""
        return int(self._module.NEV)

    @property
    def summary_fields(self) -> tuple[str, ...]:
        """Keys of the summary of :meth:`simulate_batch`, ``"<output>.<figure>"``."""
        return tuple(f"{m}.{f}" for m in self.monitor_names for f in SUMMARY_FIELDS)

    # -- input checks ---------------------------------------------------------
    def _grid(self, t_breaks, t_out):
        tb = np.ascontiguousarray(t_breaks, dtype=np.float64)
        if tb.ndim != 1 or tb.size < 2:
            raise ParameterError(
                f"t_breaks must be a 1-D array of nseg+1 >= 2 times; got shape {tb.shape}"
            )
        if not np.all(np.isfinite(tb)) or np.any(np.diff(tb) <= 0.0):
            raise ParameterError(f"t_breaks must be finite and strictly increasing; got {tb}")
        to = np.ascontiguousarray(t_out, dtype=np.float64)
        if to.ndim != 1 or to.size < 1:
            raise ParameterError(f"t_out must be a non-empty 1-D array; got shape {to.shape}")
        # in blocks: on a fine grid, whole-array temporaries would double its memory
        block = 1 << 20
        for a in range(0, to.size, block):
            part = to[a : a + block + 1]
            if not np.all(np.isfinite(part)) or np.any(np.diff(part) < 0.0):
                raise ParameterError("t_out must be finite and non-decreasing")
        if to[0] < tb[0] or to[-1] > tb[-1]:
            raise ParameterError(
                f"t_out spans [{to[0]}, {to[-1]}] s, outside the segments "
                f"[{tb[0]}, {tb[-1]}] s given by t_breaks"
            )
        return tb, to

    def _params(self, P, nseg: int, batch: bool):
        P = np.asarray(P, dtype=np.float64)
        lead = 1 if batch else 0
        if P.ndim == lead + 1 and nseg == 1:
            P = P.reshape(P.shape[:lead] + (1, P.shape[-1]))
        name = "P" if batch else "p_segments"
        want = "(nv, nseg, np)" if batch else "(nseg, np)"
        if P.ndim != lead + 2 or P.shape[lead] != nseg or P.shape[-1] != self.n_params:
            raise ParameterError(
                f"{name} must have shape {want} with nseg={nseg} (len(t_breaks)-1) and "
                f"np={self.n_params}; got {P.shape}"
            )
        if not np.all(np.isfinite(P)):
            raise ParameterError(f"{name} contains values that are not finite")
        return np.ascontiguousarray(P)

    @staticmethod
    def _tolerances(rtol, atol, max_steps, method):
        if method not in METHODS:
            raise ParameterError(f"method must be one of {list(METHODS)}; got {method!r}")
        rtol = float(rtol)
        atol = float(atol)
        if not rtol > 0.0 or not np.isfinite(rtol):
            raise ParameterError(f"rtol must be positive and finite; got {rtol}")
        if not atol >= 0.0 or not np.isfinite(atol):
            raise ParameterError(f"atol must be >= 0 and finite; got {atol}")
        if int(max_steps) < 1:
            raise ParameterError(f"max_steps must be >= 1; got {max_steps}")
        return rtol, atol, int(max_steps)

    def failure(self, result: BatchResult, i: int, t_breaks) -> SimulationError:
        """The error of variant `i` of a batch `result` that failed (status not 0): what
        went wrong, where, and what to try."""
        return self._error(int(result.status[i]), result.stats[i], np.asarray(t_breaks))

    def _error(self, status: int, stats: np.ndarray, tb: np.ndarray) -> SimulationError:
        seg = int(stats[6])
        msg = STATUS_MESSAGES.get(status, f"status {status}")
        hint = {
            1: "; raise max_steps, loosen rtol/atol or try method='rosenbrock' if stiff",
            2: "; the solution may be singular or the tolerances too tight",
            3: "; check the parameters and initial state",
            4: "; check the Jacobian (a state without dynamics?)",
            6: "; raise max_events or add contact damping",
        }.get(status, "")
        return SimulationError(
            f"simulation failed: {msg} at t={stats[5]:.9g} s in segment {seg} "
            f"[{tb[seg]:.9g}, {tb[seg + 1]:.9g}] s{hint}"
        )

    def _one_variant(self, x0, p_segments, t_breaks, t_out, rtol, atol, max_steps, method):
        """The checked arguments of a run of one variant."""
        rtol, atol, max_steps = self._tolerances(rtol, atol, max_steps, method)
        tb, to = self._grid(t_breaks, t_out)
        P = self._params(p_segments, tb.size - 1, batch=False)
        x0 = np.ascontiguousarray(x0, dtype=np.float64)
        if x0.shape != (self.n_states,) or not np.all(np.isfinite(x0)):
            raise ParameterError(f"x0 must be {self.n_states} finite values; got shape {x0.shape}")
        return rtol, atol, max_steps, tb, to, P, x0

    # -- simulation -------------------------------------------------------------
    def simulate(
        self,
        x0,
        p_segments,
        t_breaks,
        t_out,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        method: str = "dopri5",
        max_steps: int = 200_000,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Integrate one variant over all segments (one variant of the batch kernel,
        :meth:`simulate_batch`).

        Parameters
        ----------
        x0 : array_like, shape (nx,)
            Initial state at ``t_breaks[0]`` (SI units of the states).
        p_segments : array_like, shape (nseg, np)
            Full parameter vector of each segment (a 1-D vector if nseg == 1).
        t_breaks : array_like, shape (nseg + 1,)
            Segment boundaries [s], strictly increasing.
        t_out : array_like, shape (nt,)
            Output times [s], non-decreasing, within ``[t_breaks[0], t_breaks[-1]]``.
        rtol, atol : float
            Relative and absolute tolerance of the local error estimate.
        method : {"dopri5", "rosenbrock", "auto"}
            ``"dopri5"``: explicit Dormand-Prince 5(4); ``"rosenbrock"``: RODAS4 with
            the exact Jacobian, for stiff systems; ``"auto"``: per segment, see
            :meth:`stiffness`.
        max_steps : int
            Largest number of steps (accepted and rejected) of the whole run.

        Returns
        -------
        t_out : numpy.ndarray, shape (nt,)
        X : numpy.ndarray, shape (nt, nx)
            States on the grid.
        Y : numpy.ndarray, shape (nt, nout)
            Outputs on the grid.

        Raises
        ------
        SimulationError
            If the integration fails (too many steps, step size underflow, state not
            finite, singular iteration matrix).
        """
        rtol, atol, max_steps, tb, to, P, x0 = self._one_variant(
            x0, p_segments, t_breaks, t_out, rtol, atol, max_steps, method)
        # one variant of the batch kernel: the machine code a batch of this system runs
        X = np.empty((1, to.size, self.n_states))
        Y = np.empty((1, to.size, self.n_outputs))
        S = np.empty((1, max(len(self.monitor_names), 1), NSUMMARY))
        status = np.zeros(1, dtype=np.int64)
        stats = np.zeros((1, NSTATS))
        self._call(f"batch_{method}", x0[None, :], P[None], tb, to, rtol, atol, max_steps, X,
                   Y, S, FLAG_STATES | FLAG_OUTPUTS, float(tb[0]), status, stats)
        if status[0] != 0:
            raise self._error(int(status[0]), stats[0], tb)
        return to, X[0], Y[0]

    def simulate_events(
        self,
        x0,
        p_segments,
        t_breaks,
        t_out,
        events,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        method: str = "dopri5",
        max_steps: int = 200_000,
        max_events: int = 5000,
    ) -> EventRun:
        """Integrate one variant with regime events (:mod:`drivetrain.compiled.events`).

        Parameters
        ----------
        x0, p_segments, t_breaks, t_out, rtol, atol, method, max_steps
            As in :meth:`simulate`.
        events : array_like, shape (nev, 5)
            Per event: its kind (0: a state, 1: a quantity of :attr:`n_events`), the
            index of the state or quantity, the boundary it crosses, the direction
            watched first (+1: rising through the boundary, -1: falling) and 1 for
            an event that stops the run (0: the segment goes on from it, watching
            the event the other way).
        max_events : int
            Most events the run may record.

        Returns
        -------
        EventRun

        Raises
        ------
        SimulationError
            As :meth:`simulate`, and for more than `max_events` events.
        """
        rtol, atol, max_steps, tb, to, P, x0 = self._one_variant(
            x0, p_segments, t_breaks, t_out, rtol, atol, max_steps, method)
        EV = self._event_table(events)
        R = np.zeros((int(max_events), 3))
        X = np.empty((to.size, self.n_states))
        Y = np.empty((to.size, self.n_outputs))
        stats = np.zeros(NSTATS)
        x = x0.copy()  # the state at a stop, on return
        status = self._call(f"events_{method}", x, P, tb, to, rtol, atol, max_steps, X, Y,
                            FLAG_STATES | FLAG_OUTPUTS, stats, EV, R)
        if status not in (0, STOPPED):
            raise self._error(int(status), stats, tb)
        stopped = status == STOPPED
        t_end = float(stats[5]) if stopped else float(tb[-1])
        # the grid points up to the stop are written (a point at it too)
        n = int(np.searchsorted(to, t_end, side="right")) if stopped else to.size
        return EventRun(to[:n], X[:n], Y[:n], R[: int(stats[7])].copy(), int(stats[2]),
                        stopped, t_end, int(stats[6]) if stopped else tb.size - 2,
                        x if stopped else None)

    def _event_table(self, events) -> np.ndarray:
        """The event table (nev, 5) of `events` (:meth:`simulate_events`), checked."""
        EV = np.array(events, dtype=np.float64)
        if EV.size == 0:
            EV = EV.reshape(0, 5)
        rows = "events must be rows of (kind 0 or 1, index, finite boundary, +1 or -1, " \
               "stop 0 or 1)"
        if EV.ndim != 2 or EV.shape[1] != 5 or not np.all(np.isfinite(EV)):
            raise ParameterError(rows)
        kind, index = EV[:, 0], EV[:, 1]
        size = np.where(kind == 0, self.n_states, self.n_events)
        if (not np.all(np.isin(kind, (0.0, 1.0))) or np.any((index < 0) | (index >= size))
                or np.any(index % 1 != 0) or not np.all(np.isin(EV[:, 3], (-1.0, 1.0)))
                or not np.all(np.isin(EV[:, 4], (0.0, 1.0)))):
            raise ParameterError(rows)
        return np.ascontiguousarray(EV)

    def simulate_batch(
        self,
        X0,
        P,
        t_breaks,
        t_out,
        rtol: float = 1e-6,
        atol: float = 1e-9,
        method: str = "dopri5",
        full: bool = False,
        return_states: bool = False,
        t_from: float | None = None,
        max_steps: int = 200_000,
        num_threads: int | None = None,
        out: np.ndarray | None = None,
        out_states: np.ndarray | None = None,
    ) -> BatchResult:
        """Integrate many variants in parallel (chunks of variants in threads).

        Parameters
        ----------
        X0 : array_like, shape (nv, nx) or (nx,)
            Initial states; a single vector is used for every variant.
        P : array_like, shape (nv, nseg, np)
            Parameter vectors of every variant and segment ((nv, np) if nseg == 1).
        t_breaks, t_out, rtol, atol, method, max_steps
            As in :meth:`simulate`.
        full : bool
            True: return the outputs on the grid, ``Y`` (nv, nt, nout).  False: return
            only the summary figures, computed inside the kernel while the grid is
            streamed, so memory does not grow with the grid.
        return_states : bool
            With ``full=True``, also return the states ``X`` (nv, nt, nx).
        t_from : float, optional
            Start [s] of the search for the first oscillation cycle (e.g. the tip-in
            time); default ``t_breaks[0]``.
        num_threads : int, optional
            Number of threads for this call, at most ``NUMBA_NUM_THREADS``; default
            numba's current setting (``numba.set_num_threads``).  The kernel
            releases the GIL, so that the threads run chunks of variants at once.
        out, out_states : numpy.ndarray, optional
            With ``full=True``, float64 C-contiguous arrays of shape (nv, nt, nout)
            and (nv, nt, nx) to write ``Y`` and ``X`` into instead of new arrays,
            so that a sweep in chunks reuses its memory.

        Returns
        -------
        BatchResult
            Status per variant (0 ok; failures do not raise, their outputs and
            figures are NaN) and the outputs or summary.  Summary keys are
            ``"<output>.<figure>"`` for every monitored output and figure of
            ``SUMMARY_FIELDS``: ``max``, ``t_max``, ``min``, ``t_min``, ``final``
            (value at the last grid time), ``abs_max`` (max |y|), ``first_peak`` and
            ``t_first_peak`` (first local maximum on the grid at t >= t_from:
            y[i-1] < y[i] >= y[i+1]), ``first_trough`` and ``t_first_trough``
            (first local minimum after it: y[i-1] > y[i] <= y[i+1]) and
            ``p2p_first_cycle`` = first_peak - first_trough.  Times of max/min are
            those of the first grid point attaining them.
        """
        import numba

        rtol, atol, max_steps = self._tolerances(rtol, atol, max_steps, method)
        tb, to = self._grid(t_breaks, t_out)
        P = self._params(P, tb.size - 1, batch=True)
        nv = P.shape[0]
        X0 = np.asarray(X0, dtype=np.float64)
        if X0.ndim == 1:
            X0 = np.broadcast_to(X0, (nv, X0.size))
        if X0.shape != (nv, self.n_states) or not np.all(np.isfinite(X0)):
            raise ParameterError(
                f"X0 must have shape ({nv}, {self.n_states}) (or ({self.n_states},)) "
                f"with finite values; got {X0.shape}"
            )
        X0 = np.ascontiguousarray(X0)
        t_from = float(tb[0] if t_from is None else t_from)
        nt = to.size
        flags = 0
        if full:
            flags |= FLAG_OUTPUTS
            if return_states:
                flags |= FLAG_STATES
        else:
            flags |= FLAG_SUMMARY
        X = self._buffer(out_states, "out_states", (nv, nt, self.n_states), flags & FLAG_STATES)
        Y = self._buffer(out, "out", (nv, nt, self.n_outputs), flags & FLAG_OUTPUTS)
        nmon = max(len(self.monitor_names), 1)
        S = np.empty((nv, nmon, NSUMMARY) if flags & FLAG_SUMMARY else (1, nmon, NSUMMARY))
        status = np.zeros(nv, dtype=np.int64)
        stats = np.zeros((nv, NSTATS))

        if num_threads is None:
            threads = numba.get_num_threads()
        elif not 1 <= int(num_threads) <= numba.config.NUMBA_NUM_THREADS:
            raise ParameterError(
                f"num_threads must be in [1, {numba.config.NUMBA_NUM_THREADS}] "
                f"(NUMBA_NUM_THREADS); got {num_threads}"
            )
        else:
            threads = int(num_threads)
        name = f"batch_{method}"
        kernel = self._kernel(name)

        def run_chunk(a: int, b: int) -> None:
            # Rows a:b of every per-variant array (placeholders stay whole).
            kernel(X0[a:b], P[a:b], tb, to, rtol, atol, max_steps,
                   X[a:b] if flags & FLAG_STATES else X, Y[a:b] if flags & FLAG_OUTPUTS else Y,
                   S[a:b] if flags & FLAG_SUMMARY else S, flags, t_from, status[a:b],
                   stats[a:b])

        try:
            _in_threads(run_chunk, nv, threads)
        finally:
            self._called(name)

        failed = status != 0
        if np.any(failed):
            # Rows of a failed variant past its failure were never written.
            if flags & FLAG_OUTPUTS:
                Y[failed] = np.nan
            if flags & FLAG_STATES:
                X[failed] = np.nan
        summary = None
        if flags & FLAG_SUMMARY:
            S[failed] = np.nan
            summary = {
                f"{m}.{f}": S[:, j, i]
                for j, m in enumerate(self.monitor_names)
                for i, f in enumerate(SUMMARY_FIELDS)
            }
        return BatchResult(
            t_out=to,
            status=status,
            summary=summary,
            Y=Y if flags & FLAG_OUTPUTS else None,
            X=X if flags & FLAG_STATES else None,
            output_names=self.output_names,
            state_names=self.state_names,
            n_steps=stats[:, 2].astype(np.int64),
            n_rhs=stats[:, 0].astype(np.int64),
            stats=stats,
        )

    @staticmethod
    def _buffer(given, name: str, shape: tuple[int, ...], used: int) -> np.ndarray:
        if not used:
            if given is not None:
                raise ParameterError(
                    f"{name} is only used with full=True"
                    + (" and return_states=True" if name == "out_states" else "")
                )
            return np.empty((1, 1, shape[2]))
        if given is None:
            return np.empty(shape)
        if (
            not isinstance(given, np.ndarray)
            or given.shape != shape
            or given.dtype != np.float64
            or not given.flags.c_contiguous
            or not given.flags.writeable
        ):
            raise ParameterError(
                f"{name} must be a writeable C-contiguous float64 array of shape {shape}"
            )
        return given

    def stiffness(self, t, x, p, h_max, rtol: float = 1e-6, atol: float = 1e-9):
        """Stiffness test that method ``"auto"`` applies at the start of a segment.

        Parameters
        ----------
        t : float
            Segment start [s].
        x : array_like, shape (nx,)
            State at `t`.
        p : array_like, shape (np,)
            Parameters of the segment.
        h_max : float
            Segment length [s].
        rtol, atol : float
            Tolerances of the run.

        Returns
        -------
        StiffnessEstimate
            ``(stiff, spectral_radius, expected_step)``.

        Notes
        -----
        rho is an upper bound of the spectral radius of the exact Jacobian,
        ``||J^64||_F^(1/64)``.  The expected step h is the step that accuracy alone
        would allow the explicit method, estimated as in Hairer's starting-step
        procedure, h = (0.01 / max(||f||, ||df||/h0))^(1/5) in the weighted norm of
        the tolerances, bounded by the segment length (a segment where the solution
        does not move gets the segment length).  The segment is stiff when
        ``rho * h > 3.3``, the extent of the stability region of Dormand-Prince
        5(4) on the negative real axis: the explicit method would then be held
        back by stability, not accuracy.
        """
        x = np.ascontiguousarray(x, dtype=np.float64)
        p = np.ascontiguousarray(p, dtype=np.float64)
        if x.shape != (self.n_states,) or p.shape != (self.n_params,):
            raise ParameterError(
                f"x must have {self.n_states} and p {self.n_params} values; got "
                f"{x.shape} and {p.shape}"
            )
        try:
            stiff, rho, h = self._kernel("segment_is_stiff")(
                float(t), x, p, float(h_max), float(rtol), float(atol)
            )
        finally:
            self._called("segment_is_stiff")
        return StiffnessEstimate(bool(stiff), float(rho), float(h))

    def cache_stats(self) -> dict[str, tuple[int, int]]:
        """Numba on-disk cache hits and misses of the kernels used so far.

        Returns
        -------
        dict
            ``{kernel name: (hits, misses)}`` for every kernel compiled or loaded in
            this process.
        """
        out = {}
        for name, obj in vars(self._module).items():
            stats = getattr(obj, "stats", None)
            if stats is None or not hasattr(obj, "signatures") or not obj.signatures:
                continue
            out[name] = (sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
        return out
