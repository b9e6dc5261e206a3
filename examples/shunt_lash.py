"""Shunt: a full-throttle tip-in through driveline lash (section 6.1).

"The existence of a large gear backlash in the driveline will amplify this type of
oscillation starting with an initial jerk." The chapter's clutch-driveshaft driveline
(Fig 6.23, Table 6.1) runs downhill at 5 m/s with the engine braking, so the
driveshaft's 0.05 rad of free play rests on its coast flank; at t = 1 s the throttle
opens fully. The run is repeated without lash, and the driveability metrics of both
are printed with the lash events and the energy balance.

Run with ``python examples/shunt_lash.py [--plot]``; ``--plot`` writes shunt_lash.png
into the current folder.
"""

import argparse

from drivetrain.models import build_model
from drivetrain.nonlinear import regime_model
from drivetrain.simulation import TipIn, simulate

GRADE = -0.03  # rad, downhill: overrun before the tip-in
WIDTH = 0.05  # rad of free play in the driveshaft


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", action="store_true", help="write shunt_lash.png")
    args = parser.parse_args(argv)
    results = {}
    for label, lash in (("with lash", {"driveshaft": WIDTH}), ("without lash", None)):
        # both with regimes, so that both report their energy balance
        model = regime_model(build_model(
            "clutch-driveshaft", overrides={"vehicle.grade": GRADE}, lash=lash
        ))
        results[label] = simulate(model, TipIn(), t_end=2.5)
    print(f"tip-in at 1 s, 5 m/s downhill (grade {GRADE} rad), driveshaft lash {WIDTH} rad")
    print(f"  {'':28s} {'with lash':>12s} {'without':>12s}")
    rows = [
        ("response delay [s]", "response_delay"),
        ("first peak [m/s^2]", "first_peak_acceleration"),
        ("max jerk (10 Hz) [m/s^3]", "max_jerk"),
        ("first-cycle p-p [m/s^2]", "first_cycle_peak_to_peak"),
        ("settling time [s]", "settling_time"),
    ]
    for text, name in rows:
        a = getattr(results["with lash"].metrics, name)
        b = getattr(results["without lash"].metrics, name)
        print(f"  {text:28s} {a:12.4g} {b:12.4g}")
    r = results["with lash"]
    for e in r.events:
        print(f"  {e.time:8.4f} s  {e.element}: {e.before} -> {e.after}")
    for label, res in results.items():
        print(f"  energy balance {label}: relative error {res.energy.relative_error:.1e}")
    if args.plot:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 3.5))
        for label, res in results.items():
            ax.plot(res.time, res["vehicle_acceleration"], label=label)
        for e in r.events:
            ax.axvline(e.time, color="0.6", ls=":", lw=0.8)
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Vehicle acceleration [m/s$^2$]")
        ax.set_xlim(0.8, 2.5)
        ax.grid(True, alpha=0.4)
        ax.legend()
        fig.tight_layout()
        fig.savefig("shunt_lash.png", dpi=110)
        print("  wrote shunt_lash.png")
    return results


if __name__ == "__main__":
    main()
