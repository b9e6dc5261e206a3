"""Benchmark: symbolic state equations and A, B, C, D of N-section chains and ladders.

**Torsional chain.**

Each section is a 1-junction carrying an inertia J_i, then a 0-junction whose branch
is a 1-junction with a spring k_i and a damper c_i (a compliant shaft, Fig. 6.10);
the 0-junction leads on to the next section, and the last shaft goes to ground. An
effort source T drives the first inertia. All parameters are symbolic; there are
2 N states (p_J1, q_K1, ...).

For each N the script times

* the derivation, ``graph.equations()`` (causality and explicit equations), and
* the linearisation, ``linearise()`` with one output (the last inertia's speed),

checks the equations against the chain's Newton equations (outside the timing), and
prints the growth exponent between sizes (slope of log time against log N; 1 is
linear). As a baseline measured in the same run it also times sympy's dense
``Matrix.jacobian`` on the same right-hand sides (up to ``--baseline-max``).

Reference figures printed beside (from other tools on another machine, so only the
order of magnitude compares): N = 20 took 33.5 s in BondGraphTools 0.4.6 and 2.0 s in
bondgraph 0.2.0; N = 50 took 226 s and 113 s. Targets: N = 50 under 1 s and N = 200
under 10 s for derivation plus A, B, C, D, with near-linear growth.

**Resistor ladder** (algebraic loops). An effort source V drives N sections, each a
1-junction with a series resistor Rs_i followed by a 0-junction with a shunt
resistor Rp_i; a spring (a capacitor, stiffness k) ends the ladder. The causality
of N - 1 series resistors is free, so the N sections form one algebraic loop; the
single state is q_C. For each N the script times the derivation and A, B, C, D
(one output, the spring's effort), checks the state equation numerically against
a nodal solve of the network with numpy (outside the timing), and prints the size
of the equations: the number of distinct sub-expressions (their shared size,
``drivetrain.bondgraph.nested.shared_size``) and ``sympy.count_ops`` (the size
written out as a tree), with their growth exponents. The baseline, timed in the
same run up to ``--ladder-baseline-max``, is ``sympy.solve`` of the ladder's nodal
equations (it expands the solution, which grows exponentially with N). Targets:
N = 30 under 2 s and N = 100 under 10 s for derivation plus A, B, C, D, and a
shared size linear in N.

Run with ``python benchmarks/bench_bondgraph.py [--sizes 10 20 50 100 200]
[--ladder-sizes 5 6 10 30 100]`` (``--sizes`` or ``--ladder-sizes`` with no value
leaves that part out); ``--profile N`` prints a cProfile summary of one chain
size instead, ``--profile-ladder N`` of one ladder.
"""

from __future__ import annotations

import argparse
import cProfile
import math
import pstats
import time

import numpy as np
import sympy as sp
from sympy.core.cache import clear_cache

from drivetrain.bondgraph import BondGraph, symbol
from drivetrain.bondgraph.nested import shared_size

# reference anchors: N -> {tool: seconds}
REFERENCE = {
    20: {"BondGraphTools 0.4.6": 33.5, "bondgraph 0.2.0": 2.0},
    50: {"BondGraphTools 0.4.6": 226.0, "bondgraph 0.2.0": 113.0},
}
TARGETS = {50: 1.0, 200: 10.0}  # N -> seconds, derivation + A, B, C, D
LADDER_TARGETS = {30: 2.0, 100: 10.0}  # N -> seconds, derivation + A, B, C, D


def chain(n: int) -> BondGraph:
    """The N-section torsional chain described in the module docstring."""
    bg = BondGraph(f"chain{n}")
    bg.add("T", "Se")
    upstream = "T"
    for i in range(1, n + 1):
        speed, shaft, twist = f"w{i}", f"s{i}", f"d{i}"
        bg.add(speed, "1")
        bg.add(f"J{i}", "I", f"J{i}")
        bg.add(shaft, "0")
        bg.add(twist, "1")
        bg.add(f"K{i}", "C", f"k{i}")
        bg.add(f"B{i}", "R", f"c{i}")
        bg.bond(upstream, speed)
        bg.bond(speed, f"J{i}")
        bg.bond(speed, shaft)
        bg.bond(shaft, twist)
        bg.bond(twist, f"K{i}")
        bg.bond(twist, f"B{i}")
        upstream = shaft  # the next section's inertia hangs on this shaft's far end
    return bg


def newton_rhs(n: int) -> dict[sp.Symbol, sp.Expr]:
    """The chain by Newton: shaft i carries tau_i = k_i q_i + c_i (w_i - w_{i+1})."""
    T = symbol("T")
    w = [symbol(f"p_J{i}") / symbol(f"J{i}") for i in range(1, n + 1)] + [sp.Integer(0)]
    tau = [T] + [
        symbol(f"k{i}") * symbol(f"q_K{i}") + symbol(f"c{i}") * (w[i - 1] - w[i])
        for i in range(1, n + 1)
    ]
    rhs = {}
    for i in range(1, n + 1):
        rhs[symbol(f"p_J{i}")] = tau[i - 1] - tau[i]
        rhs[symbol(f"q_K{i}")] = w[i - 1] - w[i]
    return rhs


def best_of(fn, repeat: int):
    """Smallest wall and CPU time of ``repeat`` calls, and the last result.

    sympy's cache is cleared before each call, so a repeat does not reuse the
    expressions built by the one before it. The CPU time of this process is less
    disturbed than the wall time when other work shares the machine.
    """
    wall, cpu, result = math.inf, math.inf, None
    for _ in range(repeat):
        clear_cache()
        t0, c0 = time.perf_counter(), time.process_time()
        result = fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return (wall, cpu), result


def measure(n: int, repeat: int, baseline_max: int) -> dict:
    bg = chain(n)
    output = {"w_last": (f"J{n}", "flow")}
    (t_derive, c_derive), eq = best_of(lambda: bg.equations(outputs=output), repeat)
    (t_lin, c_lin), (A, B, C, D) = best_of(eq.linearise, repeat)

    # correctness, outside the timing: Newton's equations and one entry pattern of A
    want = newton_rhs(n)
    assert len(eq.states) == 2 * n
    for s, f in zip(eq.states, eq.rhs, strict=True):
        assert sp.expand(f - want[s]) == 0, s
    assert A.shape == (2 * n, 2 * n) and B.shape == (2 * n, 1)
    assert C.shape == (1, 2 * n) and D.shape == (1, 1)
    assert C[0, eq.states.index(symbol(f"p_J{n}"))] == 1 / symbol(f"J{n}")

    t_base = None
    if n <= baseline_max:
        (t_base, _), A_dense = best_of(lambda: sp.Matrix(eq.rhs).jacobian(eq.states), 1)
        assert (A_dense - A).is_zero_matrix
    return {"n": n, "derive": t_derive, "linearise": t_lin, "baseline": t_base,
            "cpu": c_derive + c_lin}


def slope(a: dict, b: dict, key: str) -> float:
    return math.log(b[key] / a[key]) / math.log(b["n"] / a["n"])


def report(rows: list[dict]) -> None:
    print(f"{'N':>5} {'states':>6} {'derive [s]':>11} {'A,B,C,D [s]':>12} {'total [s]':>10}"
          f" {'CPU [s]':>8} {'exp.':>5} {'dense jac [s]':>14} {'ratio':>6}")
    prev = None
    for r in rows:
        total = r["derive"] + r["linearise"]
        r["total"] = total
        exp = f"{slope(prev, r, 'cpu'):5.2f}" if prev else "    -"
        if r["baseline"] is None:
            base = f"{'-':>14} {'-':>6}"
        else:
            base = f"{r['baseline']:14.3f} {r['baseline'] / r['linearise']:6.1f}"
        print(f"{r['n']:5d} {2 * r['n']:6d} {r['derive']:11.3f} {r['linearise']:12.3f}"
              f" {total:10.3f} {r['cpu']:8.3f} {exp} {base}")
        prev = r
    print("\ntimes are wall clock, best of the repeats; CPU: derivation + A, B, C, D")
    print("exp.: growth exponent of the CPU time against the previous size (1 = linear)")
    print("ratio: sympy Matrix.jacobian time / linearise() time, same run, same equations")
    if len(rows) >= 2:
        for key in ("derive", "linearise", "total", "cpu"):
            print(f"growth exponent {rows[0]['n']}->{rows[-1]['n']} ({key}): "
                  f"{slope(rows[0], rows[-1], key):.2f}")

    print("\nreference figures (other tools, other machine):")
    by_n = {r["n"]: r for r in rows}
    for n, tools in REFERENCE.items():
        here = by_n.get(n)
        for tool, seconds in tools.items():
            if here is None:
                print(f"  N={n:<4d} {tool:<22s} {seconds:7.1f} s   (N={n} not run here)")
            else:
                print(f"  N={n:<4d} {tool:<22s} {seconds:7.1f} s   drivetrain "
                      f"{here['total']:.3f} s, {seconds / here['total']:.0f}x")
    print("\ntargets (derivation + A, B, C, D):")
    for n, limit in TARGETS.items():
        here = by_n.get(n)
        if here is None:
            print(f"  N={n:<4d} under {limit:g} s: not run")
        else:
            verdict = "met" if here["total"] < limit else "MISSED"
            print(f"  N={n:<4d} under {limit:g} s: {here['total']:.3f} s, {verdict}")


# -- resistor ladder ------------------------------------------------------------------


def ladder(n: int) -> BondGraph:
    """The N-section resistor ladder described in the module docstring."""
    bg = BondGraph(f"ladder{n}")
    bg.add("V", "Se")
    upstream = "V"
    for i in range(1, n + 1):
        series, node = f"s{i}", f"n{i}"
        bg.add(series, "1")
        bg.add(f"Rs{i}", "R", f"Rs{i}")
        bg.add(node, "0")
        bg.add(f"Rp{i}", "R", f"Rp{i}")
        bg.bond(upstream, series)
        bg.bond(series, f"Rs{i}")
        bg.bond(series, node)
        bg.bond(node, f"Rp{i}")
        upstream = node
    bg.add("C", "C", "k")
    bg.bond(upstream, "C")
    return bg


def nodal_current(V: float, vc: float, rs: np.ndarray, rp: np.ndarray) -> float:
    """Current into the spring from the nodal equations of the ladder, solved by numpy.

    Node i (1..N-1) between Rs_i and Rs_{i+1} carries Rp_i to ground; node N is the
    spring at effort vc.
    """
    n = len(rs)
    g = np.zeros((n - 1, n - 1))
    b = np.zeros(n - 1)
    for i in range(n - 1):
        g[i, i] = 1 / rs[i] + 1 / rp[i] + 1 / rs[i + 1]
        if i > 0:
            g[i, i - 1] = -1 / rs[i]
        if i < n - 2:
            g[i, i + 1] = -1 / rs[i + 1]
    if n > 1:
        b[0] += V / rs[0]
        b[-1] += vc / rs[-1]
    before = np.linalg.solve(g, b)[-1] if n > 1 else V
    return (before - vc) / rs[-1] - vc / rp[-1]


def nodal_sympy(n: int) -> sp.Expr:
    """The baseline: dq_C/dt from ``sympy.solve`` of the ladder's nodal equations."""
    V, k, q = symbol("V"), symbol("k"), symbol("q_C")
    rs = [symbol(f"Rs{i}") for i in range(1, n + 1)]
    rp = [symbol(f"Rp{i}") for i in range(1, n + 1)]
    v = [V] + [symbol(f"v{i}") for i in range(1, n)] + [k * q]
    eqs = [(v[i - 1] - v[i]) / rs[i - 1] - v[i] / rp[i - 1] - (v[i] - v[i + 1]) / rs[i]
           for i in range(1, n)]
    sol = sp.solve(eqs, v[1:n], dict=True)[0] if n > 1 else {}
    return (v[n - 1].xreplace(sol) - k * q) / rs[-1] - k * q / rp[-1]


def check_ladder(eq, n: int, rng: np.random.Generator) -> None:
    """The derived dq_C/dt against the nodal solve at random parameters and states."""
    for _ in range(3):
        values = {p.name: rng.uniform(0.5, 2.0) for p in eq.parameters}
        q, V = rng.uniform(-1.0, 1.0, 2)
        got = eq.lambdify(values)([q], [V])[0]
        rs = np.array([values[f"Rs{i}"] for i in range(1, n + 1)])
        rp = np.array([values[f"Rp{i}"] for i in range(1, n + 1)])
        want = nodal_current(V, values["k"] * q, rs, rp)
        assert abs(got - want) <= 1e-9 * max(1.0, abs(want)), (n, got, want)


def measure_ladder(n: int, repeat: int, baseline_max: int, rng: np.random.Generator) -> dict:
    bg = ladder(n)
    output = {"v_C": ("C", "effort")}
    (t_derive, c_derive), eq = best_of(lambda: bg.equations(outputs=output), repeat)
    (t_lin, c_lin), (A, B, C, D) = best_of(eq.linearise, repeat)
    assert [s.name for s in eq.states] == ["q_C"]
    assert A.shape == (1, 1) and B.shape == (1, 1) and C.shape == (1, 1) and D.shape == (1, 1)
    check_ladder(eq, n, rng)
    t_base = None
    if n <= baseline_max:
        (t_base, _), want = best_of(lambda: nodal_sympy(n), 1)
        # the two expressions agree at a random point
        point = {s: sp.Float(rng.uniform(0.5, 2.0)) for s in want.free_symbols}
        assert abs(complex((eq.rhs[0] - want).xreplace(point))) < 1e-9
    return {"n": n, "derive": t_derive, "linearise": t_lin, "baseline": t_base,
            "cpu": c_derive + c_lin, "shared": shared_size(eq.rhs), "ops": sp.count_ops(eq.rhs[0])}


def report_ladder(rows: list[dict]) -> None:
    print(f"{'N':>5} {'derive [s]':>11} {'A,B,C,D [s]':>12} {'total [s]':>10} {'CPU [s]':>8}"
          f" {'exp.':>5} {'shared':>7} {'exp.':>5} {'ops':>7} {'exp.':>5}"
          f" {'sympy.solve [s]':>16} {'ratio':>7}")
    prev = None
    for r in rows:
        r["total"] = r["derive"] + r["linearise"]
        exps = [f"{slope(prev, r, key):5.2f}" if prev else "    -"
                for key in ("cpu", "shared", "ops")]
        if r["baseline"] is None:
            base = f"{'-':>16} {'-':>7}"
        else:
            base = f"{r['baseline']:16.3f} {r['baseline'] / r['total']:7.1f}"
        print(f"{r['n']:5d} {r['derive']:11.3f} {r['linearise']:12.3f} {r['total']:10.3f}"
              f" {r['cpu']:8.3f} {exps[0]} {r['shared']:7d} {exps[1]} {r['ops']:7d} {exps[2]}"
              f" {base}")
        prev = r
    print("\ntimes are wall clock, best of the repeats; CPU: derivation + A, B, C, D")
    print("shared: distinct sub-expressions of dq_C/dt; ops: sympy.count_ops (written as a tree)")
    print("exp.: growth exponent against the previous size (1 = linear)")
    print("ratio: sympy.solve of the nodal equations / derivation + A, B, C, D, same run")
    if len(rows) >= 2:
        for key in ("total", "cpu", "shared", "ops"):
            print(f"growth exponent {rows[0]['n']}->{rows[-1]['n']} ({key}): "
                  f"{slope(rows[0], rows[-1], key):.2f}")
    by_n = {r["n"]: r for r in rows}
    print("\ntargets (derivation + A, B, C, D):")
    for n, limit in LADDER_TARGETS.items():
        here = by_n.get(n)
        if here is None:
            print(f"  N={n:<4d} under {limit:g} s: not run")
        else:
            verdict = "met" if here["total"] < limit else "MISSED"
            print(f"  N={n:<4d} under {limit:g} s: {here['total']:.3f} s, {verdict}")


def profile(bg: BondGraph, outputs: dict) -> None:
    prof = cProfile.Profile()
    prof.enable()
    eq = bg.equations(outputs=outputs)
    eq.linearise()
    prof.disable()
    pstats.Stats(prof).sort_stats("cumulative").print_stats(25)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 20, 50, 100, 200])
    parser.add_argument("--ladder-sizes", type=int, nargs="*", default=[5, 6, 10, 30, 100])
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument("--baseline-max", type=int, default=100,
                        help="largest N for the dense-jacobian baseline")
    parser.add_argument("--ladder-baseline-max", type=int, default=6,
                        help="largest ladder N for the sympy.solve baseline")
    parser.add_argument("--profile", type=int, metavar="N", help="cProfile one chain size")
    parser.add_argument("--profile-ladder", type=int, metavar="N", help="cProfile one ladder")
    args = parser.parse_args(argv)
    if args.profile:
        profile(chain(args.profile), {"w_last": (f"J{args.profile}", "flow")})
        return
    if args.profile_ladder:
        profile(ladder(args.profile_ladder), {"v_C": ("C", "effort")})
        return
    # one small derivation first so that imports and sympy's caches are warm
    chain(2).equations().linearise()
    ladder(2).equations().linearise()
    if args.sizes:
        print("torsional chain")
        rows = [measure(n, args.repeat, args.baseline_max) for n in sorted(set(args.sizes))]
        report(rows)
    if args.ladder_sizes:
        print("\nresistor ladder (one algebraic loop through all sections)")
        rng = np.random.default_rng(1)
        rows = [measure_ladder(n, args.repeat, args.ladder_baseline_max, rng)
                for n in sorted(set(args.ladder_sizes))]
        report_ladder(rows)


if __name__ == "__main__":
    main()
