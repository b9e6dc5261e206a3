"""What the commands tell a new user: the engine map, Bode units, versions, modes, launches."""

import json
import math
import re
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

import drivetrain
from cli_helpers import run_command
from drivetrain.cli.main import build_parser
from drivetrain.models import build_model

ROOT = Path(__file__).resolve().parents[2]
RPM = 30.0 / math.pi


# --- the engine map --------------------------------------------------------------------

@pytest.mark.parametrize("v0, rpm", [("50", "19099"), ("0", "0")])
def test_simulate_outside_the_map_exits_2_naming_speed_range_and_remedy(capsys, v0, rpm):
    """Guards against `simulate --v0 50` at 19,099 rpm and -842 N m without a word."""
    rc, out, err = run_command(capsys, "simulate", "--v0", v0)
    assert rc == 2 and out == ""
    (line,) = err.strip().splitlines()
    assert f"at {rpm} rpm, outside its map's 1000-5300 rpm" in line
    assert "another gear (--gear)" in line and "--maneuver launch" in line


def test_simulate_says_on_one_stderr_line_when_the_limiter_acts(capsys):
    rc, out, err = run_command(capsys, "simulate", "--v0", "12", "--json")
    assert rc == 0
    (line,) = err.strip().splitlines()
    assert line.startswith("drivetrain simulate: warning: the engine left its map (1000-5300 rpm)")
    assert "rev limiter's fuel cut" in line
    doc = json.loads(out)
    (excursion,) = doc["map_excursions"]
    assert excursion["kind"] == "above" and excursion["limit_rpm"] == pytest.approx(5300.0)
    assert 5300.0 < excursion["extreme_speed_rpm"] < 5400.0
    # the chapter's tip-in stays inside: no warning
    rc, _, err = run_command(capsys, "simulate")
    assert rc == 0 and err == ""


def test_a_closed_throttle_table_brakes_the_engine_as_a_tip_out(capsys, tmp_path):
    """One rule for 0 %: a table held at 0 % gives the tip-out's engine braking."""
    table = tmp_path / "closed.csv"
    table.write_text("time_s,throttle_pct\n1.0,0\n3.0,0\n", encoding="utf-8")
    rc, out, _ = run_command(capsys, "simulate", "--maneuver", "table", "--table", table,
                             "--v0", "10", "--json")
    assert rc == 0
    closed = json.loads(out)["final"]
    rc, out, _ = run_command(capsys, "simulate", "--maneuver", "tip-out", "--v0", "10", "--json")
    tip_out = json.loads(out)["final"]
    for key, value in tip_out.items():
        assert closed[key] == pytest.approx(value, rel=1e-6, abs=1e-9), key
    # engine braking -c_b omega_e, Problem 6.9
    c_b = build_model().vehicle.engine.braking_coefficient
    assert_allclose(closed["engine_torque_nm"], -c_b * closed["engine_speed_rpm"] / RPM, rtol=1e-9)


# --- launch and lash ---------------------------------------------------------------------

def test_launch_reports_lock_up_time_and_slip_energy(capsys):
    args = ["simulate", "--maneuver", "launch", "--throttle", "40", "--t-step", "0.2",
            "--duration", "1.5", "--t-end", "3"]
    rc, out, err = run_command(capsys, *args)
    assert rc == 0
    found = re.search(r"clutch lock-up at ([\d.]+) s \((\d+) rpm, ([\d.]+) m/s\); the faces "
                      r"absorbed (\d+) J while slipping", out)
    assert found, out
    # docs/nonlinear.md: lock-up at 1.461 s, 878 rpm and 2.25 m/s, 7328 J in the faces
    assert float(found[1]) == pytest.approx(1.461, abs=1e-3)
    assert float(found[2]) == pytest.approx(878.0, abs=2.0)
    assert float(found[3]) == pytest.approx(2.25, abs=0.01)
    assert float(found[4]) == pytest.approx(7328.0, rel=1e-3)
    assert "below 1000 rpm from 0.2" in err  # idle at 800 rpm lies below the table
    rc, out, _ = run_command(capsys, *args, "--json")
    doc = json.loads(out)
    assert doc["lock_up_time_s"] == pytest.approx(float(found[1]), abs=1e-3)
    assert doc["clutch_slip_energy_j"] == pytest.approx(
        doc["energy_balance"]["dissipated_clutch_friction_j"], rel=1e-12)


def test_lash_events_are_listed_in_the_text_output(capsys):
    """Guards against lash events shown only with --json."""
    args = ["simulate", "--lash", "driveshaft=0.05", "--set", "vehicle.grade=-0.03"]
    rc, out, _ = run_command(capsys, *args)
    assert rc == 0
    assert "2 regime changes (lash, damper stages):" in out
    rows = re.findall(r"([\d.]+) s  driveshaft_lash: (\w+) -> (\w+)", out)
    # docs/nonlinear.md: the lash opens at 1.030 s and closes at 1.077 s
    assert [(b, a) for _, b, a in rows] == [("negative_contact", "gap"),
                                           ("gap", "positive_contact")]
    assert_allclose([float(t) for t, _, _ in rows], [1.030, 1.077], atol=1e-3)
    rc, out, _ = run_command(capsys, *args, "--json")
    times = [e["time_s"] for e in json.loads(out)["events"]]
    assert_allclose([float(t) for t, _, _ in rows], times, atol=1e-4)


# --- bode -------------------------------------------------------------------------------

@pytest.mark.parametrize("points", ["0", "1", "-5"])
def test_bode_refuses_fewer_than_two_points(capsys, points):
    """Guards against --points 0 quietly giving 2 points."""
    rc, out, err = run_command(capsys, "bode", "--points", points)
    assert rc == 2 and out == ""
    assert f"--points {points}: a frequency grid needs at least 2 points" in err


def test_bode_states_its_decibel_reference(capsys, tmp_path):
    csv = tmp_path / "bode.csv"
    rc, _, _ = run_command(capsys, "bode", "--points", "5", "--csv", csv)
    assert rc == 0
    df = pd.read_csv(csv)
    speed = "vehicle_speed/engine_torque magnitude_db re 1 (m/s)/(N m)"
    accel = "vehicle_acceleration/engine_torque magnitude_db re 1 (m/s^2)/(N m)"
    assert speed in df.columns and accel in df.columns
    # a = j omega v: the two magnitudes differ by 20 log10(omega) dB
    assert_allclose(df[accel] - df[speed], 20 * np.log10(df["omega_rad_s"]), atol=1e-6)
    with pytest.raises(SystemExit):
        build_parser("bode").parse_args(["bode", "--help"])
    assert "1 (m/s)/(N m)" in capsys.readouterr().out.replace("\n", " ").replace("  ", " ")


def test_bode_plot_labels_each_magnitude_with_its_reference():
    from drivetrain.linear import frequency_response

    ss = build_model().state_space(("vehicle_speed", "vehicle_acceleration"))
    fig = frequency_response(ss, hz=np.logspace(-1, 1, 5)).plot()
    ax_mag = fig.axes[0]
    labels = [t.get_text() for t in ax_mag.get_legend().get_texts()]
    assert labels == ["vehicle_speed/engine_torque [dB re 1 (m/s)/(N m)]",
                      "vehicle_acceleration/engine_torque [dB re 1 (m/s^2)/(N m)]"]
    assert "dB re 1" in ax_mag.get_ylabel()


# --- version, app, steady ------------------------------------------------------------------

def test_version_is_the_package_version(capsys):
    rc, out, _ = run_command(capsys, "--version")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert rc == 0 and out.strip() == f"drivetrain {project['version']}"
    assert drivetrain.__version__ == project["version"]


def test_every_app_option_has_a_description():
    parser = build_parser("app")
    (sub,) = [a for a in parser._actions if a.dest == "command"]
    app = sub.choices["app"]
    for action in app._actions:
        assert action.help and action.help.strip(), action.option_strings


def test_steady_json_has_the_twists_of_the_text_with_units(capsys):
    rc, text, _ = run_command(capsys, "steady", "--v0", "5")
    rc, out, _ = run_command(capsys, "steady", "--v0", "5", "--json")
    assert rc == 0
    doc = json.loads(out)
    for name in ("clutch_twist", "driveshaft_twist"):
        shown = float(re.search(rf"{name} \[deg\]\s+(\S+)", text)[1])
        assert doc[f"{name}_deg"] == pytest.approx(shown, rel=1e-5)
        assert doc["units"][f"{name}_deg"] == "deg"
    # Example 6.5.1a: theta_C0 = T_C0 / k_C at 5 m/s
    steady = build_model().steady_state(5.0)
    k_c = build_model().vehicle.clutch.stiffness
    torque = steady.outputs["clutch_torque"]
    assert doc["clutch_twist_deg"] == pytest.approx(math.degrees(torque / k_c), rel=1e-9)


# --- modes and campbell ----------------------------------------------------------------------

@pytest.mark.parametrize(
    "model, names",
    [
        ("rigid", ["rigid-body"]),
        ("clutch", ["rigid-body", "shuffle", "shuffle"]),
        ("clutch-driveshaft", ["rigid-body", "shuffle", "shuffle", "clutch", "final_drive"]),
        ("full", ["rigid-body", "shuffle", "shuffle", "driveshaft", "clutch", "final_drive",
                  "final_drive"]),
    ],
)
def test_modes_are_named_from_their_energy(capsys, model, names):
    rc, out, _ = run_command(capsys, "modes", "--model", model, "--json")
    assert rc == 0
    doc = json.loads(out)
    assert [m["name"] for m in doc["modes"]] == names
    rc, text, _ = run_command(capsys, "modes", "--model", model)
    assert [line.split()[-1] for line in text.splitlines()[3:]] == names
    if "shuffle" in names:  # the shuffle is the lowest oscillatory mode
        oscillatory = [m for m in doc["modes"] if m["eigenvalue"][1] != 0.0]
        shuffle = [m for m in doc["modes"] if m["name"] == "shuffle"]
        assert shuffle[0]["natural_frequency_hz"] == min(
            m["natural_frequency_hz"] for m in oscillatory)


def test_campbell_says_why_nothing_crosses_and_shows_both(capsys, tmp_path):
    rc, out, _ = run_command(capsys, "campbell")
    assert rc == 0
    f_mode = float(re.search(r"mode 1:\s+([\d.]+) to", out)[1])
    band_low = 2 * 1000.0 / 60.0  # order 2 at 1000 rpm [Hz]
    assert (f"below the lowest order line (order 2 at 1000 rpm is {band_low:.3g} Hz); "
            f"order 2 reaches {f_mode:.3g} Hz only at {60 * f_mode / 2:.0f} rpm") in out
    from drivetrain.nonlinear import campbell_diagram

    diagram = campbell_diagram(build_model("clutch-driveshaft"),
                               np.linspace(1000.0, 6000.0, 11), (2.0, 4.0, 6.0))
    ax = diagram.plot().axes[0]
    low, high = ax.get_ylim()
    assert low < f_mode and high > 6 * 6000.0 / 60.0  # the mode and the top order line
    assert ax.get_yscale() == "log"
    assert any("no crossing" in t.get_text() for t in ax.texts)
    # where the lines do meet the mode, no reason is given
    crossing = campbell_diagram(build_model("clutch-driveshaft"),
                                np.linspace(40.0, 200.0, 17), (2.0,))
    assert crossing.result.crossings and crossing.result.no_crossing_reason() is None


# --- report --------------------------------------------------------------------------------

def test_report_prints_each_stage_on_stderr(capsys, monkeypatch, tmp_path):
    """The report runs a quarter of a minute: each stage is announced on stderr."""
    from drivetrain.cli import report_cmd

    stages = []

    def fake_build(out, vehicle, overrides, progress):
        for stage in ("steady states", "Problem 6.8"):
            progress(stage)
            stages.append(stage)
        return Path(out) / "index.html"

    monkeypatch.setattr(report_cmd, "build_report", fake_build)
    rc, out, err = run_command(capsys, "report", "--out", tmp_path / "r")
    assert rc == 0 and out.strip() == f"wrote {tmp_path / 'r' / 'index.html'}"
    assert re.fullmatch(r"drivetrain report: steady states \(\d+ s\)\n"
                        r"drivetrain report: Problem 6.8 \(\d+ s\)\n", err)
    assert stages == ["steady states", "Problem 6.8"]
    assert sys.modules["drivetrain.report"].build_report is not fake_build


def test_sweep_warns_when_variants_left_the_map(capsys, tmp_path):
    out = tmp_path / "s.csv"
    rc, _, err = run_command(capsys, "sweep", "--vary", "clutch.stiffness=400,800", "--v0", "12",
                             "--t-end", "3", "--out", out)
    assert rc == 0
    # the first sweep of this worker's cache also says that it compiles the kernel
    lines = [x for x in err.splitlines() if not x.startswith("drivetrain sweep: compiling")]
    assert lines == ["drivetrain sweep: warning: 2 of 2 variants left the engine map's "
                     "speed range (column left_engine_map; docs/parameters.md)"]
    assert list(pd.read_csv(out)["left_engine_map [-]"]) == [1.0, 1.0]
    rc, _, err = run_command(capsys, "sweep", "--vary", "clutch.stiffness=400,800", "--t-end", "3",
                             "--out", out)
    assert rc == 0 and "left the engine map" not in err
    assert list(pd.read_csv(out)["left_engine_map [-]"]) == [0.0, 0.0]
