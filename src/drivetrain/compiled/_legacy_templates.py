"""Legacy generator (integrators in strings), kept only for the equivalence test.

Source templates of the integrators written into every generated kernel module.

The templates refer to names the generated part of the module defines: ``derive``
(parameter-only subexpressions q of a segment), ``_rhs``, ``_jac``, ``_tgrad``
(all ``(t, x, p, q, out)``), ``_outputs_block`` and ``_monitors_block`` (outputs at
a block of grid points, states in the columns of ``XT``) and the constants ``NX``
(states), ``NQ`` (derived parameters), ``NMON`` (monitored outputs) and
``HAS_TIME``.  Because each module calls its own
``_rhs`` directly, numba compiles one specialised integrator per system and can
cache it on disk (no function objects are passed as arguments).  Functions called
at every stage or output point never allocate and are compiled without reference
counting (``_nrt=False``), which would otherwise cost more than their arithmetic.

Conventions shared with :mod:`drivetrain.compiled.system`:

- ``flags``: bit 0 stores the states on the grid, bit 1 the outputs, bit 2 updates
  the summary figures of the monitored outputs.
- ``stats`` (length ``NSTATS``): function evaluations, Jacobian evaluations,
  accepted steps, rejected steps, segments integrated with the Rosenbrock method,
  time of failure, segment of failure.
- return value: a status code (``STATUS_MESSAGES`` in
  :mod:`drivetrain.compiled.results`).
"""

from __future__ import annotations

from drivetrain.compiled.tableaus import DOPRI5, RODAS4

__all__ = [
    "METHODS",
    "NSTATS",
    "NSUMMARY",
    "STIFFNESS_LIMIT",
    "SUMMARY_FIELDS",
    "coefficient_block",
    "integrator_source",
]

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
NSTATS = 8

#: Boundary of the stability region of Dormand-Prince 5(4) on the negative real
#: axis (|h lambda| ~ 3.3); ``method="auto"`` compares rho(J) * h with it.
STIFFNESS_LIMIT = 3.3

# Largest block of output points interpolated and evaluated together.
_CHUNK = 64


def coefficient_block() -> str:
    """Module-level constants of both methods (numba freezes them into the code)."""
    lines = [f"_DP_{name} = {value!r}" for name, value in DOPRI5.items()]
    lines += [f"_RO_{name} = {value!r}" for name, value in RODAS4.items()]
    lines += [
        f"NSTATS = {NSTATS}",
        f"NSUMMARY = {NSUMMARY}",
        f"STIFFNESS_LIMIT = {STIFFNESS_LIMIT!r}",
        f"CHUNK = {_CHUNK}",
    ]
    return "\n".join(lines) + "\n"


_HELPERS = '''
_UROUND = 2.220446049250313e-16
# Step-size control of DOPRI5 (Hairer, Norsett, Wanner, Vol. I, Sec. II.4): PI
# controller with beta = 0.04; new/old step ratio limited to [0.2, 10].
_DP_BETA = 0.04
_DP_EXPO1 = 0.2 - 0.04 * 0.75
_DP_SAFE = 0.9
_DP_FACC1 = 5.0
_DP_FACC2 = 0.1
_LOG_1EM4 = math.log(1e-4)
# Step-size control of RODAS (Hairer, Wanner, Vol. II, Sec. IV.7): ratio limited to
# [0.2, 6], with Gustafsson's predictive controller after the first accepted step.
_RO_SAFE = 0.9
_RO_FAC1 = 5.0
_RO_FAC2 = 1.0 / 6.0


@njit(cache=True, error_model="numpy", _nrt=False)
def _sign(a):
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return 0.0 * a


@njit(cache=True, error_model="numpy", _nrt=False)
def _heaviside(a, h0):
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return 0.0
    if a != a:
        return a
    return h0
'''

# Output of the block of grid points k, ..., k + m - 1 that fall before tlim; the
# states there are first interpolated into the columns of XT by @INTERP@.  Loops
# over the points of a block (not over states) let the compiler vectorise them.
_EMIT = """\
m = 0
while m < CHUNK and k + m < nt and tout[k + m] <= tlim:
    m += 1
@INTERP@
if flags & 1:
    for r in range(m):
        for i in range(NX):
            X[k + r, i] = XT[i, r]
if flags & 2:
    _outputs_block(tout, k, XT, m, p, q, Y)
if flags & 4:
    _monitors_block(tout, k, XT, m, p, q, YM)
    _summarize(tout, k, YM, m, S, SW, t_from)
k += m"""

# States at the block's grid points from a step's continuous extension.
_INTERP_DOPRI5 = "_interp_points(tout, k, m, 0, t, hinv, x, e1, e2, e3, e4, XT, TH)"
_INTERP_HERMITE = "_interp_points(tout, k, m, 0, t, hinv, x, hf, e2, e3, zero, XT, TH)"

# Grid points at the start of a segment: the state itself.
_INTERP_START = """\
for i in range(NX):
    for r in range(m):
        XT[i, r] = x[i]"""


def _emit(interp: str, spaces: int) -> str:
    return _indent(_EMIT.replace("@INTERP@", interp), spaces)


def _indent(text: str, spaces: int) -> str:
    pad = " " * spaces
    return "\n".join(pad + line if line else line for line in text.splitlines())


_INTEGRATORS = '''
@njit(cache=True, error_model="numpy", _nrt=False)
def _summarize_one(tt, YM, j, i0, n, S, SW, t_from):
    # Running figures of monitored output j over the points i0, ..., n - 1 of a block
    # (values YM[j, i] at times tt[i]).  A local maximum at grid point i (t_i >=
    # t_from) is y[i-1] < y[i] >= y[i+1], decided when point i+1 arrives; SW keeps
    # the last two values, the time of the last one and the search phase (0: first
    # peak, 1: first trough after it, 2: done).
    vmax = S[j, 0]
    tmax = S[j, 1]
    vmin = S[j, 2]
    tmin = S[j, 3]
    amax = S[j, 5]
    y1 = SW[j, 0]
    y2 = SW[j, 1]
    t1 = SW[j, 2]
    phase = SW[j, 3]
    for i in range(i0, n):
        v = YM[j, i]
        t = tt[i]
        if v > vmax:
            vmax = v
            tmax = t
        if v < vmin:
            vmin = v
            tmin = t
        if abs(v) > amax:
            amax = abs(v)
        if phase < 2.0 and t1 >= t_from:
            if phase == 0.0:
                if y1 > y2 and y1 >= v:
                    S[j, 6] = y1
                    S[j, 7] = t1
                    phase = 1.0
            elif y1 < y2 and y1 <= v:
                S[j, 8] = y1
                S[j, 9] = t1
                S[j, 10] = S[j, 6] - y1
                phase = 2.0
        y2 = y1
        y1 = v
        t1 = t
    S[j, 0] = vmax
    S[j, 1] = tmax
    S[j, 2] = vmin
    S[j, 3] = tmin
    S[j, 4] = y1
    S[j, 5] = amax
    SW[j, 0] = y1
    SW[j, 1] = y2
    SW[j, 2] = t1
    SW[j, 3] = phase


@njit(cache=True, error_model="numpy", _nrt=False)
def _summarize(tout, k0, YM, n, S, SW, t_from):
    # Running figures of every monitored output over the n grid points k0, ...,
    # k0 + n - 1; the first grid point initialises them.
    tt = tout[k0:k0 + n]  # a view: no index wrap-around arithmetic in the loop
    for j in range(NMON):
        i0 = 0
        if k0 == 0:
            v = YM[j, 0]
            S[j, 0] = v
            S[j, 1] = tout[0]
            S[j, 2] = v
            S[j, 3] = tout[0]
            S[j, 5] = abs(v)
            for m in range(6, NSUMMARY):
                S[j, m] = math.nan
            SW[j, 0] = v
            SW[j, 1] = math.nan
            SW[j, 2] = tout[0]
            SW[j, 3] = 0.0
            i0 = 1
        _summarize_one(tt, YM, j, i0, n, S, SW, t_from)


@njit(cache=True, error_model="numpy", _nrt=False)
def _min_spacing(tout):
    # Smallest spacing of the output grid (the step-polynomial figures need it).
    dtmin = math.inf
    for i in range(1, tout.shape[0]):
        dtmin = min(dtmin, tout[i] - tout[i - 1])
    return dtmin


@njit(cache=True, error_model="numpy", _nrt=False)
def _interp_points(tout, k, m, r0, t, hinv, x, c1, c2, c3, c4, XT, TH):
    # States at the grid points k, ..., k + m - 1 of a step, into the columns r0, ...,
    # r0 + m - 1 of XT, from the continuous extension in the power basis
    # x + th*(c1 + th*(c2 + th*(c3 + th*c4))) (DOPRI5's of order 4, or cubic Hermite
    # with c4 = 0).  Every output path interpolates here, so the values agree.
    # Loops over the points (not over states) let the compiler vectorise them.
    for r in range(m):
        TH[r] = (tout[k + r] - t) * hinv
    for i in range(NX):
        d0 = x[i]
        d1 = c1[i]
        d2 = c2[i]
        d3 = c3[i]
        d4 = c4[i]
        for r in range(m):
            th = TH[r]
            XT[i, r0 + r] = d0 + th * (d1 + th * (d2 + th * (d3 + th * d4)))


@njit(cache=True, error_model="numpy", _nrt=False)
def _summarize_step(tout, k, tlim, t, hinv, x, c1, c2, c3, c4, p, q, A, XT, TH, YM, S,
                    SW, t_from, dtmin):
    # Summary figures of affine monitors over the grid points k, ..., (k > 0) of one
    # step that fall before tlim, most often without evaluating them all.  On the
    # step each monitor is a quartic in th = (t' - t) / h (coefficients A[j, :5]);
    # bounds of it and of its derivative on [0, 1] decide whether the step can hold
    # a new extreme or the next turning point of the cycle search.  If it cannot,
    # or if the monitor is strictly monotone over the step's grid points, the exact
    # values at the first and last two points (evaluated as the per-point path does)
    # update the figures; otherwise that monitor goes through every point.  The
    # bounds carry a margin of 1e-12 times A[j, 5] (the magnitude of the terms) for
    # rounding, so the figures equal those of the per-point path exactly; dtmin is
    # the smallest spacing of the grid.
    nt = tout.shape[0]
    kend = k
    while kend < nt and tout[kend] <= tlim:
        kend += 1
    n = kend - k
    if n == 0:
        return k
    mag = 0.0
    for i in range(NX):
        mag = max(mag, abs(x[i]) + abs(c1[i]) + abs(c2[i]) + abs(c3[i]) + abs(c4[i]))
    _monitor_coeffs(x, c1, c2, c3, c4, mag, p, q, A)
    # Columns 0, 1, 2: the first, the second last and the last point of the step.
    _interp_points(tout, k, 1, 0, t, hinv, x, c1, c2, c3, c4, XT, TH)
    if n >= 2:
        _interp_points(tout, kend - 2, 2, 1, t, hinv, x, c1, c2, c3, c4, XT, TH)
    else:
        _interp_points(tout, k, 1, 1, t, hinv, x, c1, c2, c3, c4, XT, TH)
        _interp_points(tout, k, 1, 2, t, hinv, x, c1, c2, c3, c4, XT, TH)
    _monitors_block(tout, k, XT, 3, p, q, YM)
    t_first = tout[k]
    t_last = tout[kend - 1]
    spacing = dtmin * hinv
    busy = False
    for j in range(NMON):
        a0 = A[j, 0]
        a1 = A[j, 1]
        a2 = A[j, 2]
        a3 = A[j, 3]
        a4 = A[j, 4]
        marg = 1e-12 * A[j, 5]
        vf = YM[j, 0]
        v2 = YM[j, 1]
        vl = YM[j, 2]
        vmax = S[j, 0]
        vmin = S[j, 2]
        amax = S[j, 5]
        y1 = SW[j, 0]
        phase = SW[j, 3]
        dlo = a1 + min(2.0 * a2, 0.0) + min(3.0 * a3, 0.0) + min(4.0 * a4, 0.0)
        dhi = a1 + max(2.0 * a2, 0.0) + max(3.0 * a3, 0.0) + max(4.0 * a4, 0.0)
        # Strictly monotone on the grid: each spacing moves y by more than the rounding.
        rising = n == 1 or dlo * spacing > 2.0 * marg
        falling = n > 1 and dhi * spacing < -2.0 * marg
        if rising or falling:
            extremes = True
        else:
            ub = a0 + max(a1, 0.0) + max(a2, 0.0) + max(a3, 0.0) + max(a4, 0.0)
            lb = a0 + min(a1, 0.0) + min(a2, 0.0) + min(a3, 0.0) + min(a4, 0.0)
            extremes = (ub + marg <= vmax and lb - marg >= vmin
                        and max(abs(ub), abs(lb)) + marg <= amax)
        search = (
            phase == 2.0
            or t_last < t_from
            or (phase == 0.0 and rising and vf > y1)
            or (phase == 1.0 and falling and vf < y1)
        )
        if not (extremes and search and vf == vf and vl == vl):
            SW[j, 4] = 1.0
            busy = True
            continue
        SW[j, 4] = 0.0
        if rising or falling:
            if rising:
                bmax, tbmax, bmin, tbmin = vl, t_last, vf, t_first
            else:
                bmax, tbmax, bmin, tbmin = vf, t_first, vl, t_last
            if bmax > vmax:
                S[j, 0] = bmax
                S[j, 1] = tbmax
            if bmin < vmin:
                S[j, 2] = bmin
                S[j, 3] = tbmin
            av = max(abs(vf), abs(vl))
            if av > amax:
                S[j, 5] = av
        SW[j, 1] = v2 if n >= 2 else y1
        SW[j, 0] = vl
        SW[j, 2] = t_last
        S[j, 4] = vl
    if busy:
        kk = k
        while kk < kend:
            m = min(CHUNK, kend - kk)
            _interp_points(tout, kk, m, 0, t, hinv, x, c1, c2, c3, c4, XT, TH)
            _monitors_block(tout, kk, XT, m, p, q, YM)
            tt = tout[kk:kk + m]
            for j in range(NMON):
                if SW[j, 4] != 0.0:
                    _summarize_one(tt, YM, j, 0, m, S, SW, t_from)
            kk += m
    return kend


@njit(cache=True, error_model="numpy", _nrt=False)
def _hinit(t, x, p, q, f0, hmax, rtol, atol, order, x1, f1, stats):
    # Starting step of Hairer's codes (Vol. I, Sec. II.4).  Also returns the step
    # accuracy alone would allow (inf where the solution does not move), which the
    # stiffness test of method "auto" uses.
    dnf = 0.0
    dny = 0.0
    for i in range(NX):
        sk = atol + rtol * abs(x[i])
        dnf += (f0[i] / sk) ** 2
        dny += (x[i] / sk) ** 2
    if dnf <= 1e-10 or dny <= 1e-10:
        h = 1e-6
    else:
        h = math.sqrt(dny / dnf) * 0.01
    h = min(h, hmax)
    for i in range(NX):
        x1[i] = x[i] + h * f0[i]
    _rhs(t + h, x1, p, q, f1)
    stats[0] += 1.0
    der2 = 0.0
    for i in range(NX):
        sk = atol + rtol * abs(x[i])
        der2 += ((f1[i] - f0[i]) / sk) ** 2
    der2 = math.sqrt(der2) / h
    der12 = max(abs(der2), math.sqrt(dnf))
    if der12 <= 1e-15:
        h1 = max(1e-6, h * 1e-3)
        hacc = math.inf
    else:
        h1 = (0.01 / der12) ** (1.0 / order)
        hacc = h1
    if not (hacc == hacc):
        hacc = 0.0
        h1 = 1e-6
    return min(100.0 * h, h1, hmax), hacc


@njit(cache=True, error_model="numpy")
def _seg_dopri5(a, b, x, p, q, tout, k, last, rtol, atol, hmax, max_steps,
                W, XT, TH, YM, X, Y, S, SW, AC, flags, t_from, dtmin, stats):
    # Dormand-Prince 5(4) with FSAL over one segment [a, b]; output points in the
    # segment come from the continuous extension of order 4, evaluated in the
    # power basis x + th*(e1 + th*(e2 + th*(e3 + th*e4))).
    nt = tout.shape[0]
    # Output times of this segment are < b (b itself belongs to the next one).
    b_below = math.nextafter(b, -math.inf)
    k1 = W[0]
    k2 = W[1]
    k3 = W[2]
    k4 = W[3]
    k5 = W[4]
    k6 = W[5]
    k7 = W[6]
    xs = W[7]
    xn = W[8]
    e1 = W[9]
    e2 = W[10]
    e3 = W[11]
    e4 = W[12]
    t = a
    _rhs(t, x, p, q, k1)
    stats[0] += 1.0
    h, hacc = _hinit(t, x, p, q, k1, hmax, rtol, atol, 5.0, xs, k2, stats)
    log_facold_beta = _DP_BETA * _LOG_1EM4
    reject = False
    nonfinite = 0
    for i in range(NX):
        if not (abs(k1[i]) < math.inf):
            stats[5] = t
            return 3, k
    while True:
        if stats[2] + stats[3] >= max_steps:
            stats[5] = t
            return 1, k
        if 0.1 * h <= abs(t) * _UROUND or not (h > 0.0):
            stats[5] = t
            return 2, k
        final = t + 1.01 * h >= b
        if final:
            h = b - t
        for i in range(NX):
            xs[i] = x[i] + h * _DP_A21 * k1[i]
        _rhs(t + _DP_C2 * h, xs, p, q, k2)
        for i in range(NX):
            xs[i] = x[i] + h * (_DP_A31 * k1[i] + _DP_A32 * k2[i])
        _rhs(t + _DP_C3 * h, xs, p, q, k3)
        for i in range(NX):
            xs[i] = x[i] + h * (_DP_A41 * k1[i] + _DP_A42 * k2[i] + _DP_A43 * k3[i])
        _rhs(t + _DP_C4 * h, xs, p, q, k4)
        for i in range(NX):
            xs[i] = x[i] + h * (_DP_A51 * k1[i] + _DP_A52 * k2[i] + _DP_A53 * k3[i]
                                + _DP_A54 * k4[i])
        _rhs(t + _DP_C5 * h, xs, p, q, k5)
        for i in range(NX):
            xs[i] = x[i] + h * (_DP_A61 * k1[i] + _DP_A62 * k2[i] + _DP_A63 * k3[i]
                                + _DP_A64 * k4[i] + _DP_A65 * k5[i])
        tn = b if final else t + h
        _rhs(tn, xs, p, q, k6)
        for i in range(NX):
            xn[i] = x[i] + h * (_DP_A71 * k1[i] + _DP_A73 * k3[i] + _DP_A74 * k4[i]
                                + _DP_A75 * k5[i] + _DP_A76 * k6[i])
        _rhs(tn, xn, p, q, k7)
        stats[0] += 6.0
        err = 0.0
        for i in range(NX):
            sk = atol + rtol * max(abs(x[i]), abs(xn[i]))
            e = h * (_DP_E1 * k1[i] + _DP_E3 * k3[i] + _DP_E4 * k4[i] + _DP_E5 * k5[i]
                     + _DP_E6 * k6[i] + _DP_E7 * k7[i]) / sk
            err += e * e
        err = math.sqrt(err / NX)
        if not (err < math.inf):
            # A trial state where f is not finite: shrink the step, but give up
            # when that keeps happening (the solution itself is not finite).
            err = math.inf
            nonfinite += 1
            if nonfinite > 40:
                stats[5] = t
                return 3, k
        else:
            nonfinite = 0
        # err**EXPO1 / facold**BETA through one logarithm and one exponential
        # (cheaper than two powers); err**EXPO1 alone only after a rejection.
        lerr = math.log(err)
        fac = math.exp(_DP_EXPO1 * lerr - log_facold_beta)
        fac = max(_DP_FACC2, min(_DP_FACC1, fac / _DP_SAFE))
        hnew = h / fac
        if err <= 1.0:
            log_facold_beta = _DP_BETA * max(lerr, _LOG_1EM4)
            stats[2] += 1.0
            tlim = tn if last else min(tn, b_below)
            if k < nt and tout[k] <= tlim:
                for i in range(NX):
                    ydiff = xn[i] - x[i]
                    bspl = h * k1[i] - ydiff
                    c4 = ydiff - h * k7[i] - bspl
                    c5 = h * (_DP_D1 * k1[i] + _DP_D3 * k3[i] + _DP_D4 * k4[i]
                              + _DP_D5 * k5[i] + _DP_D6 * k6[i] + _DP_D7 * k7[i])
                    e1[i] = h * k1[i]
                    e2[i] = c4 + c5 - bspl
                    e3[i] = -(c4 + 2.0 * c5)
                    e4[i] = c5
                hinv = 1.0 / h
                if MON_AFFINE and flags == 4 and k > 0:
                    k = _summarize_step(tout, k, tlim, t, hinv, x, e1, e2, e3, e4, p, q,
                                        AC, XT, TH, YM, S, SW, t_from, dtmin)
                else:
                    while k < nt and tout[k] <= tlim:
@EMIT_DOPRI5@
            for i in range(NX):
                k1[i] = k7[i]
                x[i] = xn[i]
            t = tn
            if final:
                return 0, k
            if hnew > hmax:
                hnew = hmax
            if reject:
                hnew = min(hnew, h)
            reject = False
        else:
            hnew = h / min(_DP_FACC1, math.exp(_DP_EXPO1 * lerr) / _DP_SAFE)
            reject = True
            stats[3] += 1.0
        h = hnew


@njit(cache=True, error_model="numpy", _nrt=False)
def _lu_factor(M, piv):
    # Gaussian elimination with partial pivoting in place (P M = L U); False when
    # a pivot is zero or not finite.
    for c in range(NX):
        imax = c
        vmax = abs(M[c, c])
        for i in range(c + 1, NX):
            if abs(M[i, c]) > vmax:
                vmax = abs(M[i, c])
                imax = i
        piv[c] = imax
        if not (vmax > 0.0) or vmax == math.inf:
            return False
        if imax != c:
            for j in range(NX):
                tmp = M[c, j]
                M[c, j] = M[imax, j]
                M[imax, j] = tmp
        inv = 1.0 / M[c, c]
        for i in range(c + 1, NX):
            f = M[i, c] * inv
            M[i, c] = f
            if f != 0.0:
                for j in range(c + 1, NX):
                    M[i, j] -= f * M[c, j]
    return True


@njit(cache=True, error_model="numpy", _nrt=False)
def _lu_solve(M, piv, v):
    for c in range(NX):
        ip = piv[c]
        if ip != c:
            tmp = v[c]
            v[c] = v[ip]
            v[ip] = tmp
    for i in range(NX):
        s = v[i]
        for j in range(i):
            s -= M[i, j] * v[j]
        v[i] = s
    for i in range(NX - 1, -1, -1):
        s = v[i]
        for j in range(i + 1, NX):
            s -= M[i, j] * v[j]
        v[i] = s / M[i, i]


@njit(cache=True, error_model="numpy")
def _seg_rosenbrock(a, b, x, p, q, tout, k, last, rtol, atol, hmax, max_steps,
                    W, J, M, piv, XT, TH, YM, X, Y, S, SW, AC, flags, t_from,
                    dtmin, stats):
    # RODAS4 (Hairer, Wanner, Vol. II, Sec. IV.7) with the exact Jacobian over one
    # segment; output points from cubic Hermite interpolation of the states and
    # their derivatives at both ends of each step, in the power basis.
    nt = tout.shape[0]
    # Output times of this segment are < b (b itself belongs to the next one).
    b_below = math.nextafter(b, -math.inf)
    f0 = W[0]
    k1 = W[1]
    k2 = W[2]
    k3 = W[3]
    k4 = W[4]
    k5 = W[5]
    k6 = W[6]
    u = W[7]
    dy = W[8]
    xn = W[9]
    ft = W[10]
    f1 = W[11]
    xs = W[12]
    e2 = W[13]
    e3 = W[14]
    hf = W[15]
    zero = W[16]
    for i in range(NX):
        zero[i] = 0.0
    t = a
    _rhs(t, x, p, q, f0)
    stats[0] += 1.0
    h, hacc = _hinit(t, x, p, q, f0, hmax, rtol, atol, 4.0, xs, f1, stats)
    if not HAS_TIME:
        for i in range(NX):
            ft[i] = 0.0
    need_jac = True
    reject = False
    naccept = 0
    nsingular = 0
    h_prev = h
    err_prev = 1.0
    nonfinite = 0
    for i in range(NX):
        if not (abs(f0[i]) < math.inf):
            stats[5] = t
            return 3, k
    while True:
        if stats[2] + stats[3] >= max_steps:
            stats[5] = t
            return 1, k
        if 0.1 * h <= abs(t) * _UROUND or not (h > 0.0):
            stats[5] = t
            return 2, k
        final = t + 1.01 * h >= b
        if final:
            h = b - t
        if need_jac:
            _jac(t, x, p, q, J)
            if HAS_TIME:
                _tgrad(t, x, p, q, ft)
            stats[1] += 1.0
            need_jac = False
        fac = 1.0 / (h * _RO_GAMMA)
        for i in range(NX):
            for j in range(NX):
                M[i, j] = -J[i, j]
            M[i, i] += fac
        if not _lu_factor(M, piv):
            nsingular += 1
            if nsingular > 5:
                stats[5] = t
                return 4, k
            h *= 0.5
            reject = True
            continue
        hc21 = _RO_C21 / h
        hc31 = _RO_C31 / h
        hc32 = _RO_C32 / h
        hc41 = _RO_C41 / h
        hc42 = _RO_C42 / h
        hc43 = _RO_C43 / h
        hc51 = _RO_C51 / h
        hc52 = _RO_C52 / h
        hc53 = _RO_C53 / h
        hc54 = _RO_C54 / h
        hc61 = _RO_C61 / h
        hc62 = _RO_C62 / h
        hc63 = _RO_C63 / h
        hc64 = _RO_C64 / h
        hc65 = _RO_C65 / h
        for i in range(NX):
            k1[i] = f0[i] + h * _RO_GI1 * ft[i]
        _lu_solve(M, piv, k1)
        for i in range(NX):
            u[i] = x[i] + _RO_A21 * k1[i]
        _rhs(t + _RO_C2 * h, u, p, q, dy)
        for i in range(NX):
            k2[i] = dy[i] + h * _RO_GI2 * ft[i] + hc21 * k1[i]
        _lu_solve(M, piv, k2)
        for i in range(NX):
            u[i] = x[i] + _RO_A31 * k1[i] + _RO_A32 * k2[i]
        _rhs(t + _RO_C3 * h, u, p, q, dy)
        for i in range(NX):
            k3[i] = dy[i] + h * _RO_GI3 * ft[i] + hc31 * k1[i] + hc32 * k2[i]
        _lu_solve(M, piv, k3)
        for i in range(NX):
            u[i] = x[i] + _RO_A41 * k1[i] + _RO_A42 * k2[i] + _RO_A43 * k3[i]
        _rhs(t + _RO_C4 * h, u, p, q, dy)
        for i in range(NX):
            k4[i] = (dy[i] + h * _RO_GI4 * ft[i] + hc41 * k1[i] + hc42 * k2[i]
                     + hc43 * k3[i])
        _lu_solve(M, piv, k4)
        tn = b if final else t + h
        for i in range(NX):
            u[i] = (x[i] + _RO_A51 * k1[i] + _RO_A52 * k2[i] + _RO_A53 * k3[i]
                    + _RO_A54 * k4[i])
        _rhs(tn, u, p, q, dy)
        for i in range(NX):
            k5[i] = dy[i] + hc51 * k1[i] + hc52 * k2[i] + hc53 * k3[i] + hc54 * k4[i]
        _lu_solve(M, piv, k5)
        for i in range(NX):
            u[i] += k5[i]
        _rhs(tn, u, p, q, dy)
        for i in range(NX):
            k6[i] = (dy[i] + hc61 * k1[i] + hc62 * k2[i] + hc63 * k3[i] + hc64 * k4[i]
                     + hc65 * k5[i])
        _lu_solve(M, piv, k6)
        stats[0] += 5.0
        err = 0.0
        for i in range(NX):
            xn[i] = u[i] + k6[i]
            sk = atol + rtol * max(abs(x[i]), abs(xn[i]))
            e = k6[i] / sk
            err += e * e
        err = math.sqrt(err / NX)
        if not (err < math.inf):
            err = math.inf
            nonfinite += 1
            if nonfinite > 40:
                stats[5] = t
                return 3, k
        else:
            nonfinite = 0
        fac = max(_RO_FAC2, min(_RO_FAC1, err ** 0.25 / _RO_SAFE))
        hnew = h / fac
        if err <= 1.0:
            stats[2] += 1.0
            naccept += 1
            if naccept > 1:
                facgus = (h_prev / h) * (err * err / err_prev) ** 0.25 / _RO_SAFE
                facgus = max(_RO_FAC2, min(_RO_FAC1, facgus))
                fac = max(fac, facgus)
                hnew = h / fac
            h_prev = h
            err_prev = max(1e-2, err)
            _rhs(tn, xn, p, q, f1)
            stats[0] += 1.0
            tlim = tn if last else min(tn, b_below)
            if k < nt and tout[k] <= tlim:
                for i in range(NX):
                    d = xn[i] - x[i]
                    g0 = h * f0[i]
                    g1 = h * f1[i]
                    e2[i] = 3.0 * d - 2.0 * g0 - g1
                    e3[i] = g0 + g1 - 2.0 * d
                hinv = 1.0 / h
                for i in range(NX):
                    hf[i] = h * f0[i]
                if MON_AFFINE and flags == 4 and k > 0:
                    k = _summarize_step(tout, k, tlim, t, hinv, x, hf, e2, e3, zero, p, q,
                                        AC, XT, TH, YM, S, SW, t_from, dtmin)
                else:
                    while k < nt and tout[k] <= tlim:
@EMIT_HERMITE@
            for i in range(NX):
                x[i] = xn[i]
                f0[i] = f1[i]
            t = tn
            if final:
                return 0, k
            if hnew > hmax:
                hnew = hmax
            if reject:
                hnew = min(hnew, h)
            reject = False
            need_jac = True
        else:
            if naccept == 0:
                hnew = 0.1 * h
            reject = True
            stats[3] += 1.0
        h = hnew


@njit(cache=True, error_model="numpy", _nrt=False)
def _spectral_radius(J, B, C):
    # Upper bound of rho(J) from Gelfand's formula, ||J^64||^(1/64) with the
    # Frobenius norm, by six squarings with rescaling (no eigenvalue routine).
    n0 = 0.0
    for i in range(NX):
        for j in range(NX):
            n0 += J[i, j] * J[i, j]
    n0 = math.sqrt(n0)
    if not (n0 > 0.0) or n0 == math.inf:
        return n0
    for i in range(NX):
        for j in range(NX):
            B[i, j] = J[i, j] / n0
    logc = 0.0
    for _ in range(6):
        s = 0.0
        for i in range(NX):
            for j in range(NX):
                acc = 0.0
                for m in range(NX):
                    acc += B[i, m] * B[m, j]
                C[i, j] = acc
                s += acc * acc
        s = math.sqrt(s)
        if not (s > 0.0):
            return 0.0
        logc = 2.0 * logc + math.log(s)
        for i in range(NX):
            for j in range(NX):
                B[i, j] = C[i, j] / s
    return n0 * math.exp(logc / 64.0)


@njit(cache=True, error_model="numpy")
def segment_is_stiff(t, x, p, hmax, rtol, atol):
    """Stiffness test of method "auto" for a segment starting at (t, x)."""
    W = np.empty((3, NX))
    J = np.empty((NX, NX))
    B = np.empty((NX, NX))
    C = np.empty((NX, NX))
    stats = np.zeros(NSTATS)
    q = np.empty(max(NQ, 1))
    derive(p, q)
    _rhs(t, x, p, q, W[0])
    h, hacc = _hinit(t, x, p, q, W[0], hmax, rtol, atol, 5.0, W[1], W[2], stats)
    _jac(t, x, p, q, J)
    rho = _spectral_radius(J, B, C)
    return rho * min(hmax, hacc) > STIFFNESS_LIMIT, rho, min(hmax, hacc)
'''

_PAIR_HEAD = '''
@njit(cache=True, error_model="numpy")
def _pair_dopri5(X0A, X0B, PA, PB, tb, tout, rtol, atol, max_steps, SA, SB, t_from,
                 statsA, statsB, dtmin):
    # Two variants integrated by DOPRI5 in one loop, summary figures only.  Every
    # pass makes one step attempt of each lane; the stages of the two lanes are
    # independent, so the processor overlaps their latency-bound chains.  Each lane
    # does exactly the arithmetic of run_dopri5 (same steps, same figures).
    nseg = PA.shape[0]
    nt = tout.shape[0]
    W = np.empty((2, 13, NX))
    SW = np.zeros((2, max(NMON, 1), 5))
    XT = np.empty((NX, CHUNK))
    TH = np.empty(CHUNK)
    YM = np.empty((max(NMON, 1), CHUNK))
    AC = np.empty((max(NMON, 1), 6))
    Q = np.empty((2, max(NQ, 1)))
    XX = np.empty((2, NX))
'''

# Per-lane set-up (L is A or B, n is 0 or 1).
_PAIR_LANE_INIT = '''
    SW@L@ = SW[@n@]
    q@L@ = Q[@n@]
    x@L@ = XX[@n@]
    k1@L@ = W[@n@, 0]
    k2@L@ = W[@n@, 1]
    k3@L@ = W[@n@, 2]
    k4@L@ = W[@n@, 3]
    k5@L@ = W[@n@, 4]
    k6@L@ = W[@n@, 5]
    k7@L@ = W[@n@, 6]
    xs@L@ = W[@n@, 7]
    xn@L@ = W[@n@, 8]
    e1@L@ = W[@n@, 9]
    e2@L@ = W[@n@, 10]
    e3@L@ = W[@n@, 11]
    e4@L@ = W[@n@, 12]
    for i in range(NX):
        x@L@[i] = X0@L@[i]
    for i in range(NSTATS):
        stats@L@[i] = 0.0
    p@L@ = P@L@[0]
    s@L@ = 0
    k@L@ = 0
    t@L@ = 0.0
    h@L@ = 0.0
    a@L@ = 0.0
    b@L@ = 0.0
    b_below@L@ = 0.0
    hmax@L@ = 0.0
    last@L@ = False
    final@L@ = False
    tn@L@ = 0.0
    lfb@L@ = 0.0
    reject@L@ = False
    nonfinite@L@ = 0
    status@L@ = 0
    start@L@ = True
    active@L@ = True
'''

# Start of segment s of a lane: the prologue of run_dopri5 and _seg_dopri5.
_PAIR_LANE_START = '''
        if active@L@ and start@L@:
            start@L@ = False
            a@L@ = tb[s@L@]
            b@L@ = tb[s@L@ + 1]
            p@L@ = P@L@[s@L@]
            derive(p@L@, q@L@)
            while k@L@ < nt and tout[k@L@] <= a@L@:
                m = 0
                while m < CHUNK and k@L@ + m < nt and tout[k@L@ + m] <= a@L@:
                    m += 1
                for i in range(NX):
                    for r in range(m):
                        XT[i, r] = x@L@[i]
                _monitors_block(tout, k@L@, XT, m, p@L@, q@L@, YM)
                _summarize(tout, k@L@, YM, m, S@L@, SW@L@, t_from)
                k@L@ += m
            last@L@ = s@L@ == nseg - 1
            hmax@L@ = b@L@ - a@L@
            b_below@L@ = math.nextafter(b@L@, -math.inf)
            t@L@ = a@L@
            _rhs(t@L@, x@L@, p@L@, q@L@, k1@L@)
            stats@L@[0] += 1.0
            h@L@, hacc = _hinit(t@L@, x@L@, p@L@, q@L@, k1@L@, hmax@L@, rtol, atol, 5.0,
                                xs@L@, k2@L@, stats@L@)
            lfb@L@ = _DP_BETA * _LOG_1EM4
            reject@L@ = False
            nonfinite@L@ = 0
            for i in range(NX):
                if not (abs(k1@L@[i]) < math.inf):
                    stats@L@[5] = t@L@
                    stats@L@[6] = s@L@
                    status@L@ = 3
                    active@L@ = False
                    break
'''

# Checks at the top of a step attempt.
_PAIR_LANE_CHECK = '''
        if active@L@:
            if stats@L@[2] + stats@L@[3] >= max_steps:
                stats@L@[5] = t@L@
                stats@L@[6] = s@L@
                status@L@ = 1
                active@L@ = False
            elif 0.1 * h@L@ <= abs(t@L@) * _UROUND or not (h@L@ > 0.0):
                stats@L@[5] = t@L@
                stats@L@[6] = s@L@
                status@L@ = 2
                active@L@ = False
            else:
                final@L@ = t@L@ + 1.01 * h@L@ >= b@L@
                if final@L@:
                    h@L@ = b@L@ - t@L@
                tn@L@ = b@L@ if final@L@ else t@L@ + h@L@
'''

# The six stages, one block per stage (each block is emitted for lane A, then B).
_PAIR_STAGES = [
    '''
        if active@L@:
            hh = h@L@
            for i in range(NX):
                xs@L@[i] = x@L@[i] + hh * _DP_A21 * k1@L@[i]
            _rhs(t@L@ + _DP_C2 * hh, xs@L@, p@L@, q@L@, k2@L@)
''',
    '''
        if active@L@:
            hh = h@L@
            for i in range(NX):
                xs@L@[i] = x@L@[i] + hh * (_DP_A31 * k1@L@[i] + _DP_A32 * k2@L@[i])
            _rhs(t@L@ + _DP_C3 * hh, xs@L@, p@L@, q@L@, k3@L@)
''',
    '''
        if active@L@:
            hh = h@L@
            for i in range(NX):
                xs@L@[i] = x@L@[i] + hh * (_DP_A41 * k1@L@[i] + _DP_A42 * k2@L@[i]
                                          + _DP_A43 * k3@L@[i])
            _rhs(t@L@ + _DP_C4 * hh, xs@L@, p@L@, q@L@, k4@L@)
''',
    '''
        if active@L@:
            hh = h@L@
            for i in range(NX):
                xs@L@[i] = x@L@[i] + hh * (_DP_A51 * k1@L@[i] + _DP_A52 * k2@L@[i]
                                          + _DP_A53 * k3@L@[i] + _DP_A54 * k4@L@[i])
            _rhs(t@L@ + _DP_C5 * hh, xs@L@, p@L@, q@L@, k5@L@)
''',
    '''
        if active@L@:
            hh = h@L@
            for i in range(NX):
                xs@L@[i] = x@L@[i] + hh * (_DP_A61 * k1@L@[i] + _DP_A62 * k2@L@[i]
                                          + _DP_A63 * k3@L@[i] + _DP_A64 * k4@L@[i]
                                          + _DP_A65 * k5@L@[i])
            _rhs(tn@L@, xs@L@, p@L@, q@L@, k6@L@)
''',
    '''
        if active@L@:
            hh = h@L@
            for i in range(NX):
                xn@L@[i] = x@L@[i] + hh * (_DP_A71 * k1@L@[i] + _DP_A73 * k3@L@[i]
                                          + _DP_A74 * k4@L@[i] + _DP_A75 * k5@L@[i]
                                          + _DP_A76 * k6@L@[i])
            _rhs(tn@L@, xn@L@, p@L@, q@L@, k7@L@)
''',
]

# Error estimate, step-size control, summary of the accepted step.
_PAIR_LANE_END = '''
        if active@L@:
            hh = h@L@
            stats@L@[0] += 6.0
            err = 0.0
            for i in range(NX):
                sk = atol + rtol * max(abs(x@L@[i]), abs(xn@L@[i]))
                e = hh * (_DP_E1 * k1@L@[i] + _DP_E3 * k3@L@[i] + _DP_E4 * k4@L@[i]
                          + _DP_E5 * k5@L@[i] + _DP_E6 * k6@L@[i] + _DP_E7 * k7@L@[i]) / sk
                err += e * e
            err = math.sqrt(err / NX)
            if not (err < math.inf):
                err = math.inf
                nonfinite@L@ += 1
                if nonfinite@L@ > 40:
                    stats@L@[5] = t@L@
                    stats@L@[6] = s@L@
                    status@L@ = 3
                    active@L@ = False
            else:
                nonfinite@L@ = 0
        if active@L@:
            lerr = math.log(err)
            fac = math.exp(_DP_EXPO1 * lerr - lfb@L@)
            fac = max(_DP_FACC2, min(_DP_FACC1, fac / _DP_SAFE))
            hnew = hh / fac
            if err <= 1.0:
                lfb@L@ = _DP_BETA * max(lerr, _LOG_1EM4)
                stats@L@[2] += 1.0
                tlim = tn@L@ if last@L@ else min(tn@L@, b_below@L@)
                if k@L@ < nt and tout[k@L@] <= tlim:
                    for i in range(NX):
                        ydiff = xn@L@[i] - x@L@[i]
                        bspl = hh * k1@L@[i] - ydiff
                        c4 = ydiff - hh * k7@L@[i] - bspl
                        c5 = hh * (_DP_D1 * k1@L@[i] + _DP_D3 * k3@L@[i] + _DP_D4 * k4@L@[i]
                                   + _DP_D5 * k5@L@[i] + _DP_D6 * k6@L@[i]
                                   + _DP_D7 * k7@L@[i])
                        e1@L@[i] = hh * k1@L@[i]
                        e2@L@[i] = c4 + c5 - bspl
                        e3@L@[i] = -(c4 + 2.0 * c5)
                        e4@L@[i] = c5
                    hinv = 1.0 / hh
                    if MON_AFFINE and k@L@ > 0:
                        k@L@ = _summarize_step(tout, k@L@, tlim, t@L@, hinv, x@L@, e1@L@,
                                               e2@L@, e3@L@, e4@L@, p@L@, q@L@, AC, XT, TH,
                                               YM, S@L@, SW@L@, t_from, dtmin)
                    else:
                        while k@L@ < nt and tout[k@L@] <= tlim:
                            m = 0
                            while m < CHUNK and k@L@ + m < nt and tout[k@L@ + m] <= tlim:
                                m += 1
                            _interp_points(tout, k@L@, m, 0, t@L@, hinv, x@L@, e1@L@,
                                           e2@L@, e3@L@, e4@L@, XT, TH)
                            _monitors_block(tout, k@L@, XT, m, p@L@, q@L@, YM)
                            _summarize(tout, k@L@, YM, m, S@L@, SW@L@, t_from)
                            k@L@ += m
                for i in range(NX):
                    k1@L@[i] = k7@L@[i]
                    x@L@[i] = xn@L@[i]
                t@L@ = tn@L@
                if final@L@:
                    s@L@ += 1
                    if s@L@ == nseg:
                        active@L@ = False
                    else:
                        start@L@ = True
                else:
                    if hnew > hmax@L@:
                        hnew = hmax@L@
                    if reject@L@:
                        hnew = min(hnew, hh)
                    reject@L@ = False
                    h@L@ = hnew
            else:
                h@L@ = hh / min(_DP_FACC1, math.exp(_DP_EXPO1 * lerr) / _DP_SAFE)
                reject@L@ = True
                stats@L@[3] += 1.0
'''

_PAIR_TAIL = '''
    return statusA, statusB
'''


def _lane(block: str, lane: str) -> str:
    return block.replace("@L@", lane).replace("@n@", "0" if lane == "A" else "1")


def pair_source() -> str:
    """Source of ``_pair_dopri5``: the per-lane blocks of a step, interleaved."""
    both = lambda block: _lane(block, "A") + _lane(block, "B")  # noqa: E731
    parts = [_PAIR_HEAD, both(_PAIR_LANE_INIT), "    while activeA or activeB:\n",
             both(_PAIR_LANE_START), both(_PAIR_LANE_CHECK)]
    parts += [both(stage) for stage in _PAIR_STAGES]
    parts += [both(_PAIR_LANE_END), _PAIR_TAIL]
    return "".join(parts)


_DRIVER = '''
@njit(cache=True, error_model="numpy")
def run_@METHOD@(x0, P, tb, tout, rtol, atol, max_steps, X, Y, S, flags, t_from, stats):
    nseg = P.shape[0]
    nt = tout.shape[0]
    W = np.empty((17, NX))
    J = np.empty((NX, NX))
    M = np.empty((NX, NX))
    B = np.empty((NX, NX))
    piv = np.empty(NX, np.int64)
    SW = np.zeros((max(NMON, 1), 5))
    AC = np.empty((max(NMON, 1), 6))
    dtmin = _min_spacing(tout) if MON_AFFINE and flags == 4 else 0.0
    XT = np.empty((NX, CHUNK))
    TH = np.empty(CHUNK)
    YM = np.empty((max(NMON, 1), CHUNK))
    q = np.empty(max(NQ, 1))
    x = np.empty(NX)
    for i in range(NX):
        x[i] = x0[i]
    for i in range(NSTATS):
        stats[i] = 0.0
    k = tout.shape[0] - nt
    for s in range(nseg):
        a = tb[s]
        b = tb[s + 1]
        p = P[s]
        derive(p, q)
        tlim = a
        while k < nt and tout[k] <= tlim:
@EMIT_START@
        last = s == nseg - 1
        hmax = b - a
@SEGMENT@
        if status != 0:
            stats[6] = s
            return status
    return 0


@njit(cache=True, error_model="numpy", parallel=True)
def batch_@METHOD@(X0, P, tb, tout, rtol, atol, max_steps, X, Y, S, flags, t_from,
                   status, stats):
    nv = X0.shape[0]
    for v in prange(nv):
        # Index 0 of an array that is not filled (a placeholder of length 1).
        ix = v * (flags & 1)
        iy = v * ((flags >> 1) & 1)
        i_s = v * ((flags >> 2) & 1)
        status[v] = run_@METHOD@(X0[v], P[v], tb, tout, rtol, atol, max_steps, X[ix],
                                 Y[iy], S[i_s], flags, t_from, stats[v])
'''

_SEGMENT_CALLS = {
    "dopri5": """\
        status, k = _seg_dopri5(a, b, x, p, q, tout, k, last, rtol, atol, hmax,
                                max_steps, W, XT, TH, YM, X, Y, S, SW, AC, flags, t_from,
                                dtmin, stats)""",
    "rosenbrock": """\
        stats[4] += 1.0
        status, k = _seg_rosenbrock(a, b, x, p, q, tout, k, last, rtol, atol, hmax,
                                    max_steps, W, J, M, piv, XT, TH, YM, X, Y, S, SW,
                                    AC, flags, t_from, dtmin, stats)""",
    "auto": """\
        _rhs(a, x, p, q, W[0])
        hs, hacc = _hinit(a, x, p, q, W[0], hmax, rtol, atol, 5.0, W[1], W[2], stats)
        _jac(a, x, p, q, J)
        stats[0] += 1.0
        stats[1] += 1.0
        rho = _spectral_radius(J, M, B)
        if rho * min(hmax, hacc) > STIFFNESS_LIMIT:
            stats[4] += 1.0
            status, k = _seg_rosenbrock(a, b, x, p, q, tout, k, last, rtol, atol, hmax,
                                        max_steps, W, J, M, piv, XT, TH, YM, X, Y, S,
                                        SW, AC, flags, t_from, dtmin, stats)
        else:
            status, k = _seg_dopri5(a, b, x, p, q, tout, k, last, rtol, atol, hmax,
                                    max_steps, W, XT, TH, YM, X, Y, S, SW, AC, flags,
                                    t_from, dtmin, stats)""",
}

METHODS = tuple(_SEGMENT_CALLS)

# Summary-only batches of DOPRI5 run in pairs of variants, in their own function so
# that a sweep compiles only this path (and a full-output batch only the other).
_BATCH_PAIRS = """
@njit(cache=True, error_model="numpy", parallel=True)
def batch_pairs_dopri5(X0, P, tb, tout, rtol, atol, max_steps, S, t_from, status, stats):
    # Summary figures of DOPRI5 runs, two variants per pass; an odd last variant runs
    # next to a copy of itself whose results are dropped.
    nv = X0.shape[0]
    npair = (nv + 1) // 2
    dtmin = _min_spacing(tout)
    for i in prange(npair):
        v = 2 * i
        if v + 1 < nv:
            sa, sb = _pair_dopri5(X0[v], X0[v + 1], P[v], P[v + 1], tb, tout, rtol, atol,
                                  max_steps, S[v], S[v + 1], t_from, stats[v],
                                  stats[v + 1], dtmin)
            status[v] = sa
            status[v + 1] = sb
        else:
            spare_s = np.empty((S.shape[1], S.shape[2]))
            spare_stats = np.empty(stats.shape[1])
            sa, sb = _pair_dopri5(X0[v], X0[v], P[v], P[v], tb, tout, rtol, atol,
                                  max_steps, S[v], spare_s, t_from, stats[v], spare_stats,
                                  dtmin)
            status[v] = sa
"""


def integrator_source() -> str:
    """Source of the helpers, the integrators and the drivers of all methods."""
    integrators = _INTEGRATORS.replace("@EMIT_DOPRI5@", _emit(_INTERP_DOPRI5, 24))
    integrators = integrators.replace("@EMIT_HERMITE@", _emit(_INTERP_HERMITE, 24))
    parts = [_HELPERS, integrators, pair_source(), _BATCH_PAIRS]
    driver = _DRIVER.replace("@EMIT_START@", _emit(_INTERP_START, 12))
    for method, call in _SEGMENT_CALLS.items():
        parts.append(driver.replace("@METHOD@", method).replace("@SEGMENT@", call))
    return "\n".join(parts)
