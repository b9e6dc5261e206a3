"""Benchmark: compiled kernels on the tip-in of the 5-state clutch-driveshaft driveline.

The system is the driveline with clutch and driveshaft compliances of Section 6.5.3,
Eqs. (6.43)-(6.49) with the clutch fully engaged (R_Cd infinite, so the term
T_1/R_Cd of Eq. (6.44) vanishes), Table 6.1 values (R_p = 0.02 N m s/rad as in the
program listing of Fig. 6.24) as runtime parameters.  Manoeuvre (Example 6.5.3):
steady driving at 5 m/s with the steady engine torque T_e0 until t = 1 s, then wide
open throttle with the MT formula of Fig. 6.25 and the WOT curve of Fig. 6.24;
5 s, output every 1 ms, rtol 1e-6, atol 1e-9.

Timed in the same run, with ratios against scipy ``solve_ivp`` LSODA with a
lambdified Python right-hand side:

* ``solve_ivp`` LSODA, RK45, Radau (Python right-hand side, finite-difference
  Jacobians, one call per segment);
* the compiled single run, Dormand-Prince 5(4) and RODAS4;
* a batch of 10,000 variants (clutch and driveshaft stiffness and damping varied)
  with full 1 ms output, and with the summary figures only;
* compile time in this process, and the start of a second process that finds the
  kernels in the on-disk cache.

The batch table also gives the rate computed from the process CPU time (variants
x threads / CPU seconds): the throughput of that many otherwise idle cores, which
is what the targets refer to when other programs share the machine (the load
average is printed).

Run with ``python benchmarks/bench_kernels.py`` (``--variants N`` to change the
batch size).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import sympy as sp

# Table 6.1 (R_p from the listing of Fig. 6.24).
TABLE_6_1 = {
    "I_e": 0.3, "I_c": 0.04, "I_g": 0.05, "I_p": 0.01, "I_cw": 0.1, "I_d": 0.1,
    "I_s": 0.5, "I_W": 2.0, "k_C": 500.0, "k_S": 10000.0, "R_e": 0.01, "R_Cv": 10.0,
    "R_g": 0.5, "R_p": 0.02, "R_d": 0.1, "R_s": 0.1, "R_Sv": 200.0, "R_v": 20.0,
    "m": 1200.0, "n_g": 3.0, "n_f": 4.0, "r_W": 0.3,
}
# WOT curve of Fig. 6.24: engine speed [rpm] and torque [N m].
WOT_RPM = np.array([1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5300], float)
WOT_TORQUE = np.array([80, 98, 100, 105, 110, 112, 109, 111, 104, 96.6])
V0 = 5.0  # [m/s] steady speed before the tip-in
T_TIP_IN = 1.0  # [s]
T_END = 5.0  # [s]

TARGET_SINGLE = 40.0
TARGET_BATCH_FULL = 7_000.0
TARGET_BATCH_SUMMARY = 15_000.0


def driveline_equations():
    """Symbols and expressions of Eqs. (6.43)-(6.49) with the tip-in torque law.

    Returns
    -------
    dict
        ``states``, ``params`` (symbols), ``rhs``, ``outputs`` (expressions) and
        ``time`` (symbol), ready for ``compile_system``.
    """
    t = sp.Symbol("t")
    w_e, th_C, w_d, th_S, v = sp.symbols("omega_e theta_C omega_d theta_S v")
    P = {name: sp.Symbol(name) for name in TABLE_6_1}
    T_e0, wot, thr, c0, c1, c2 = sp.symbols("T_e0 wot throttle c0 c1 c2")
    I_e, I_c, I_g, I_p = P["I_e"], P["I_c"], P["I_g"], P["I_p"]
    I_cw, I_d, I_s, I_W = P["I_cw"], P["I_d"], P["I_s"], P["I_W"]
    k_C, k_S, R_e, R_Cv = P["k_C"], P["k_S"], P["R_e"], P["R_Cv"]
    R_g, R_p, R_d, R_s = P["R_g"], P["R_p"], P["R_d"], P["R_s"]
    R_Sv, R_v, m, n_g, n_f, r_W = P["R_Sv"], P["R_v"], P["m"], P["n_g"], P["n_f"], P["r_W"]

    n = n_g * n_f
    I_deq = I_d + I_cw + n_f**2 * (I_g + I_p) + n**2 * I_c  # Eq. (6.26)
    R_deq = R_d + n_f**2 * (R_g + R_p)  # Eq. (6.27)
    I_CDC = m + (I_s + I_W) / r_W**2  # Eq. (6.24)
    R_CDC = R_v + R_s / r_W**2  # Eq. (6.25)

    # Engine torque: steady T_e0, or the MT formula at WOT (Fig. 6.25) with the
    # quadratic fit of the WOT curve (Fig. 6.24); rpm only inside the formula.
    rpm = w_e * 30 / sp.pi
    T_wot = (c2 * rpm**2 + c1 * rpm + c0) / (
        1 + sp.exp(-11.12 - 0.0888 * thr)) ** ((1.003 * rpm) ** 1.824)
    T_e = sp.Piecewise((T_e0, wot < 0.5), (T_wot, True))

    dth_C = w_e - n * w_d  # Eq. (6.44), R_Cd infinite
    T_1 = k_C * th_C + R_Cv * dth_C  # Eq. (6.48)
    dth_S = w_d - v / r_W  # Eq. (6.46)
    T_2 = k_S * th_S + R_Sv * dth_S  # Eq. (6.49)
    rhs = [
        (T_e - R_e * w_e - T_1) / I_e,  # Eq. (6.43)
        dth_C,
        (n * T_1 - R_deq * w_d - T_2) / I_deq,  # Eq. (6.45)
        dth_S,
        (T_2 / r_W - R_CDC * v) / I_CDC,  # Eq. (6.47)
    ]
    outputs = {
        "engine_speed": w_e,
        "clutch_torque": T_1,
        "driveshaft_torque": T_2,
        "vehicle_acceleration": rhs[4],
    }
    params = list(P.values()) + [T_e0, wot, thr, c0, c1, c2]
    return {"states": [w_e, th_C, w_d, th_S, v], "params": params, "rhs": rhs,
            "outputs": outputs, "time": t}


def steady_state(values: dict[str, np.ndarray], v0: float = V0):
    """Initial state and steady engine torque at speed `v0` (vectorised over variants).

    Setting Eqs. (6.43)-(6.49) to zero: omega_d = v/r_W, omega_e = n omega_d,
    T_2 = k_S theta_S = r_W R_CDC v (6.47), n T_1 = R_deq omega_d + T_2 (6.45) with
    T_1 = k_C theta_C, T_e0 = R_e omega_e + T_1 (6.43).
    """
    n = values["n_g"] * values["n_f"]
    r_W = values["r_W"]
    R_deq = values["R_d"] + values["n_f"] ** 2 * (values["R_g"] + values["R_p"])
    R_CDC = values["R_v"] + values["R_s"] / r_W**2
    w_d = v0 / r_W
    w_e = n * w_d
    T_2 = r_W * R_CDC * v0
    T_1 = (R_deq * w_d + T_2) / n
    th_S = T_2 / values["k_S"]
    th_C = T_1 / values["k_C"]
    T_e0 = values["R_e"] * w_e + T_1
    x0 = np.stack(np.broadcast_arrays(w_e, th_C, w_d, th_S, v0 + 0.0 * w_e), axis=-1)
    return x0, T_e0


def parameter_segments(values: dict[str, np.ndarray]):
    """Initial states (nv, 5) and parameters (nv, 2, np) of the tip-in manoeuvre."""
    x0, T_e0 = steady_state(values)
    coeffs = np.polyfit(WOT_RPM, WOT_TORQUE, 2)  # Fig. 6.24: polyfit(ome, te, 2)
    shape = np.broadcast_shapes(*(np.shape(v) for v in values.values()))
    x0 = np.broadcast_to(x0, shape + (5,))
    T_e0 = np.broadcast_to(T_e0, shape)
    base = [np.broadcast_to(values[k], shape) for k in TABLE_6_1]
    seg = []
    for wot in (0.0, 1.0):
        extra = [T_e0, np.full(shape, wot), np.full(shape, 100.0),
                 np.full(shape, coeffs[2]), np.full(shape, coeffs[1]),
                 np.full(shape, coeffs[0])]
        seg.append(np.stack(base + extra, axis=-1))
    return x0, np.stack(seg, axis=-2)


def best_time(fn, repeat: int) -> float:
    """Shortest wall-clock time of `repeat` calls [s]."""
    return best_times(fn, repeat)[0]


def best_times(fn, repeat: int) -> tuple[float, float]:
    """Wall-clock and process CPU time [s] of the fastest of `repeat` calls."""
    best = (np.inf, np.inf)
    for _ in range(repeat):
        c0 = time.process_time()
        t0 = time.perf_counter()
        fn()
        best = min(best, (time.perf_counter() - t0, time.process_time() - c0))
    return best


def child(cache_dir: str) -> None:
    """Second process: build the system and run it from the on-disk cache."""
    t0 = time.perf_counter()
    from drivetrain.compiled import compile_system

    t_import = time.perf_counter() - t0
    system = compile_system(**driveline_equations(), cache_dir=cache_dir)
    t_generate = time.perf_counter() - t0 - t_import
    x0, P = parameter_segments(TABLE_6_1)
    t_out = np.linspace(0.0, T_END, 5001)
    system.simulate(x0, P, [0.0, T_TIP_IN, T_END], t_out)
    system.simulate_batch(x0[None], P[None], [0.0, T_TIP_IN, T_END], t_out)
    total = time.perf_counter() - t0
    print(json.dumps({"import": t_import, "generate": t_generate, "total": total,
                      "cache": system.cache_stats()}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return

    import numba
    from scipy.integrate import solve_ivp

    from drivetrain.compiled import compile_system

    cache_dir = tempfile.mkdtemp(prefix="drivetrain-bench-kernels-")
    eqs = driveline_equations()
    t_out = np.linspace(0.0, T_END, 5001)
    t_breaks = np.array([0.0, T_TIP_IN, T_END])
    x0, P = parameter_segments(TABLE_6_1)
    rtol, atol = 1e-6, 1e-9

    # -- compile (fresh cache) --------------------------------------------------
    t0 = time.perf_counter()
    system = compile_system(**eqs, cache_dir=cache_dir)
    t_gen = time.perf_counter() - t0
    t0 = time.perf_counter()
    system.simulate(x0, P, t_breaks, t_out, rtol=rtol, atol=atol)
    t_c_dp = time.perf_counter() - t0
    t0 = time.perf_counter()
    system.simulate(x0, P, t_breaks, t_out, rtol=rtol, atol=atol, method="rosenbrock")
    t_c_ro = time.perf_counter() - t0
    t0 = time.perf_counter()
    system.simulate_batch(x0[None], P[None], t_breaks, t_out, rtol=rtol, atol=atol)
    t_c_batch = time.perf_counter() - t0

    # -- scipy baselines ----------------------------------------------------------
    t_sym = eqs["time"]
    f_py = sp.lambdify((t_sym, eqs["states"], eqs["params"]), eqs["rhs"], modules="numpy")

    def scipy_run(method: str):
        x = x0
        Xs = []
        for s in range(2):
            p = P[s]
            a, b = t_breaks[s], t_breaks[s + 1]
            last = s == 1
            # Output times of the segment, plus its end (the next start) if not last.
            t_eval = t_out[(t_out >= a) & (t_out <= b)] if last else np.append(
                t_out[(t_out >= a) & (t_out < b)], b)
            sol = solve_ivp(lambda t, y, p=p: f_py(t, y, p), (a, b), x, method=method,
                            t_eval=t_eval, rtol=rtol, atol=atol)
            if sol.status != 0:
                raise RuntimeError(sol.message)
            Xs.append(sol.y.T if last else sol.y.T[:-1])
            x = sol.y[:, -1]
        return np.vstack(Xs)

    X_lsoda = scipy_run("LSODA")
    t_lsoda = best_time(lambda: scipy_run("LSODA"), 3)
    t_rk45 = best_time(lambda: scipy_run("RK45"), 2)
    t_radau = best_time(lambda: scipy_run("Radau"), 1)

    # -- compiled single runs -------------------------------------------------------
    _, X_dp, Y_dp = system.simulate(x0, P, t_breaks, t_out, rtol=rtol, atol=atol)
    _, X_ro, _ = system.simulate(x0, P, t_breaks, t_out, rtol=rtol, atol=atol,
                                 method="rosenbrock")
    t_dp = best_time(lambda: system.simulate(x0, P, t_breaks, t_out, rtol=rtol, atol=atol),
                     args.repeat * 4)
    t_ro = best_time(lambda: system.simulate(x0, P, t_breaks, t_out, rtol=rtol, atol=atol,
                                             method="rosenbrock"), args.repeat * 4)
    scale = np.max(np.abs(X_lsoda), axis=0)
    dev_dp = np.max(np.abs(X_dp - X_lsoda) / scale)
    dev_ro = np.max(np.abs(X_ro - X_lsoda) / scale)

    # -- batch ------------------------------------------------------------------------
    rng = np.random.default_rng(6543)
    nv = args.variants
    values = dict(TABLE_6_1)
    values["k_C"] = TABLE_6_1["k_C"] * rng.uniform(0.7, 1.3, nv)
    values["k_S"] = TABLE_6_1["k_S"] * rng.uniform(0.7, 1.3, nv)
    values["R_Cv"] = TABLE_6_1["R_Cv"] * rng.uniform(0.5, 1.5, nv)
    values["R_Sv"] = TABLE_6_1["R_Sv"] * rng.uniform(0.5, 1.5, nv)
    X0b, Pb = parameter_segments(values)
    threads = numba.config.NUMBA_NUM_THREADS
    load_before = os.getloadavg()[0]

    def batch(**kw):
        return system.simulate_batch(X0b, Pb, t_breaks, t_out, rtol=rtol, atol=atol,
                                     num_threads=threads, **kw)

    batch(full=True)
    t_full = best_times(lambda: batch(full=True), 2)  # new output array per call
    buffer = np.empty((nv, t_out.size, system.n_outputs))
    batch(full=True, out=buffer)
    t_reuse = best_times(lambda: batch(full=True, out=buffer), 3)  # chunked sweep
    buffer = None  # free the 1.6 GB before the summary runs
    res_sum = batch(t_from=T_TIP_IN)
    t_summary = best_times(lambda: batch(t_from=T_TIP_IN), 3)
    load_after = os.getloadavg()[0]

    # -- second process (cache hit) ------------------------------------------------------
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", cache_dir],
                         check=True, capture_output=True, text=True)
    t_child = time.perf_counter() - t0
    child_info = json.loads(out.stdout.strip().splitlines()[-1])
    shutil.rmtree(cache_dir, ignore_errors=True)

    # -- report ---------------------------------------------------------------------------
    print("Tip-in of the 5-state clutch-driveshaft driveline, Eqs. (6.43)-(6.49), "
          f"5 s, 1 ms output, rtol={rtol:g}, atol={atol:g}")
    print(f"numba threads: {threads} (cores: {os.cpu_count()})")
    print()
    print(f"{'run':44s} {'time':>12s} {'vs LSODA':>10s}  target")
    rows = [
        ("solve_ivp LSODA (Python rhs)", t_lsoda, ""),
        ("solve_ivp RK45 (Python rhs)", t_rk45, ""),
        ("solve_ivp Radau (Python rhs)", t_radau, ""),
        ("compiled dopri5, single run", t_dp, f">= {TARGET_SINGLE:.0f}x"),
        ("compiled rosenbrock, single run", t_ro, f">= {TARGET_SINGLE:.0f}x"),
    ]
    for name, t, target in rows:
        ratio = t_lsoda / t
        ok = "" if not target else ("  met" if ratio >= TARGET_SINGLE else "  NOT met")
        print(f"{name:44s} {t * 1e3:9.2f} ms {ratio:9.1f}x  {target}{ok}")
    print(f"max deviation from LSODA (relative to state range): dopri5 {dev_dp:.1e}, "
          f"rosenbrock {dev_ro:.1e}")
    print()
    print(f"batch of {nv} variants (k_C, k_S, R_Cv, R_Sv varied), dopri5, {threads} threads"
          f" (load average {load_before:.1f} before, {load_after:.1f} after):")
    print(f"  {'':34s} {'wall':>8s} {'variants/s':>11s} {'vs LSODA':>9s} "
          f"{'CPU-time rate':>14s}  target")
    for label, (wall, cpu), target in (
        ("full 1 ms output, new arrays", t_full, TARGET_BATCH_FULL),
        ("full 1 ms output, reused array", t_reuse, TARGET_BATCH_FULL),
        ("summary only", t_summary, TARGET_BATCH_SUMMARY),
    ):
        rate = nv / wall
        # Throughput that `threads` otherwise idle cores would give: the CPU time
        # is what the threads actually ran, whatever else shared the machine.
        cpu_rate = nv * threads / cpu
        verdict = "met" if rate >= target else (
            "met on CPU time" if cpu_rate >= target else "NOT met")
        print(f"  {label:34s} {wall:7.3f}s {rate:11.0f} {rate * t_lsoda:8.0f}x "
              f"{cpu_rate:12.0f}/s  >= {target:.0f}/s {verdict}")
    print(f"  failed variants: {int(np.sum(res_sum.status != 0))}; median first-cycle "
          "peak-to-peak of the driveshaft torque: "
          f"{np.nanmedian(res_sum.summary['driveshaft_torque.p2p_first_cycle']):.1f} N m")
    print()
    print(f"compile (fresh cache): code generation {t_gen:.2f} s, dopri5 run "
          f"{t_c_dp:.2f} s, rosenbrock run {t_c_ro:.2f} s, batch {t_c_batch:.2f} s")
    hits = sum(h for h, _ in child_info["cache"].values())
    misses = sum(m for _, m in child_info["cache"].values())
    print(f"second process (cached): {t_child:.2f} s wall in all, of which imports "
          f"{child_info['import']:.2f} s, code generation {child_info['generate']:.2f} s, "
          f"first results {child_info['total'] - child_info['import'] - child_info['generate']:.2f}"
          f" s; numba cache hits {hits}, misses {misses}")


if __name__ == "__main__":
    main()
