"""Tune the clutch spring for a smooth tip-in: a grid sweep of its stiffness and damping.

Section 6.5.5 of the driveline chapter lists tuning the natural frequencies through
stiffnesses and adjusting the damping as the first ways to reduce shuffle.  This
script sweeps the clutch stiffness and damping of the clutch-driveshaft model
(Fig 6.23) over a 25 x 12 grid, reports the variant with the smallest first-cycle
peak-to-peak acceleration after a full-throttle tip-in and the sensitivities; given
an output folder, it also writes the table (Parquet), a sensitivity plot and a heat
map there.

Run with ``python examples/sweep_clutch.py [OUTPUT_FOLDER]``.
"""

import sys
from pathlib import Path

import numpy as np

from drivetrain.figures import save_figure
from drivetrain.sweep import grid_design, run_sweep


def main(folder: Path | None) -> None:
    design = grid_design(["clutch.stiffness=250:1000:25", "clutch.damping=2:24:12"])
    result = run_sweep(design, "clutch-driveshaft")
    p2p = result.outputs["first_cycle_p2p"]
    best = int(np.nanargmin(p2p))
    df = result.to_dataframe()
    print(f"{len(df)} variants in {result.info['elapsed_s']:.2f} s")
    print("smoothest tip-in (smallest first-cycle peak-to-peak acceleration):")
    print(df.iloc[best].to_string())
    print("sensitivities (relative change per relative change of the parameter):")
    print(result.sensitivities().round(3).to_string())

    if folder is None:
        return
    result.to_parquet(folder / "sweep_clutch.parquet")
    save_figure(result.plot(), folder / "sweep_clutch_sensitivity.png")
    save_figure(result.plot_heatmap(output="first_cycle_p2p"), folder / "sweep_clutch_map.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else None)
