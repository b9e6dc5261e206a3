"""Standing start: clutch engagement with stick-slip, lock-up and the shuffle after it.

Section 6.3.2: in the transient phase "the power flow from the engine to the
transmission takes place gradually" through the dry friction of the faces. The
chapter's clutch-driveshaft driveline (Table 6.1) starts from rest with the engine at
800 rpm; the throttle opens to 40 % from 0.2 s and the pedal is released over 1.5 s
from 0.3 s. The clutch slips (friction torque mu_k F_n(t) r_m N on both sides), locks
up exactly when the slip speed reaches zero with the static capacity holding, and
the step in transmitted torque at lock-up excites the shuffle.

Run with ``python examples/clutch_launch.py [--plot]``; ``--plot`` writes
clutch_launch.png into the current folder.
"""

import argparse
import math

import numpy as np

from drivetrain.models import build_model
from drivetrain.nonlinear import ClutchFrictionParameters
from drivetrain.simulation import Launch, simulate


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", action="store_true", help="write clutch_launch.png")
    args = parser.parse_args(argv)
    friction = ClutchFrictionParameters()
    model = build_model("clutch-driveshaft", clutch_friction=friction)
    launch = Launch()
    r = simulate(model, launch, t_end=3.5)
    rpm = 30.0 / math.pi
    print(
        f"launch: throttle {launch.throttle:g} % from {launch.t_step} s, pedal released over "
        f"{launch.clutch_duration} s from {launch.clutch_start} s; full capacity "
        f"{friction.static_capacity(friction.clamp_force):.0f} N m"
    )
    for e in r.events:
        i = int(np.searchsorted(r.time, e.time))
        print(
            f"  {e.time:.4f} s  clutch {e.before} -> {e.after} at "
            f"{r['engine_speed'][i] * rpm:.0f} rpm, {r['vehicle_speed'][i]:.2f} m/s"
        )
    t_lock = r.first_event_time("clutch", "locked")
    after = r.time > t_lock
    a = r["vehicle_acceleration"][after]
    print(f"  lowest engine speed {np.min(r['engine_speed']) * rpm:.0f} rpm")
    print(f"  acceleration after lock-up between {a.min():.2f} and {a.max():.2f} m/s^2")
    slip_work = np.trapezoid(r["clutch_slip_speed"] * r["clutch_friction_torque"], r.time)
    print(
        f"  energy absorbed by the faces {r.energy.dissipated['clutch_friction'][-1]:.1f} J "
        f"(trapezoid of slip speed x friction torque: {slip_work:.1f} J)"
    )
    print(f"  energy balance: relative error {r.energy.relative_error:.1e}")
    if args.plot:
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
        ax1.plot(r.time, r["engine_speed"] * rpm, label="engine")
        ax1.plot(r.time, r["clutch_disc_speed"] * rpm, label="clutch disc")
        ax1.set_ylabel("Speed [rpm]")
        ax1.legend()
        ax2.plot(r.time, r["vehicle_acceleration"])
        ax2.set_ylabel("Acceleration [m/s$^2$]")
        ax2.set_xlabel("Time [s]")
        for ax in (ax1, ax2):
            ax.axvline(t_lock, color="0.6", ls=":", lw=0.8)
            ax.grid(True, alpha=0.4)
        fig.tight_layout()
        fig.savefig("clutch_launch.png", dpi=110)
        print("  wrote clutch_launch.png")
    return r


if __name__ == "__main__":
    main()
