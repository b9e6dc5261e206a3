"""Anti-jerk control of the engine torque (section 6.5.5, item 3).

"Regulating the input power to the system by controlling the engine torque": the
torque demand of the chapter's 100 % tip-in (Example 6.5.3, clutch and driveshaft
compliances, 5 m/s) is reduced in proportion to the speed difference across the
compliance, omega_e - n omega_w, and, in a second variant, also shaped by a
first-order filter. The driveability metrics are compared with the uncontrolled
response.

Run with ``python examples/antijerk.py [--plot]``; ``--plot`` writes antijerk.png
into the current folder.
"""

import argparse

from drivetrain.control import AntiJerkController
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, simulate

CONTROLLERS = {
    "none": None,
    "feedback K = 2": AntiJerkController(gain=2.0),
    "feedback + 20 ms shaping": AntiJerkController(gain=1.5, time_constant=0.02),
}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", action="store_true", help="write antijerk.png")
    args = parser.parse_args(argv)
    model = build_model("clutch-driveshaft")
    results = {
        label: simulate(model, TipIn(), t_end=2.5, controller=c)
        for label, c in CONTROLLERS.items()
    }
    print("100 % tip-in at 1 s from 5 m/s, clutch-driveshaft model")
    print(
        f"  {'controller':26s} {'delay [s]':>10s} {'p-p [m/s2]':>11s} {'settle [s]':>11s} "
        f"{'jerk [m/s3]':>12s}"
    )
    for label, r in results.items():
        m = r.metrics
        print(
            f"  {label:26s} {m.response_delay:10.4f} {m.first_cycle_peak_to_peak:11.3f} "
            f"{m.settling_time:11.3f} {m.max_jerk:12.2f}"
        )
    if args.plot:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 3.5))
        for label, r in results.items():
            ax.plot(r.time, r["vehicle_acceleration"], label=label)
        ax.set_xlim(0.9, 2.5)
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Vehicle acceleration [m/s$^2$]")
        ax.grid(True, alpha=0.4)
        ax.legend()
        fig.tight_layout()
        fig.savefig("antijerk.png", dpi=110)
        print("  wrote antijerk.png")
    return results


if __name__ == "__main__":
    main()
