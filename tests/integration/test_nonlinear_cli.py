"""The command line reaches the non-linear models: --lash, launch, metrics, campbell,
modes and bode."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cli_helpers import run_command
from drivetrain.models import build_model
from drivetrain.simulation import TipIn, simulate


def test_simulate_with_lash_reports_events_energy_and_a_larger_peak(capsys):
    common = ["simulate", "--set", "vehicle.grade=-0.03", "--t-end", "2.5", "--json"]
    rc, out, _ = run_command(capsys, *common, "--lash", "driveshaft=0.05")
    assert rc == 0
    lash = json.loads(out)
    rc, out, _ = run_command(capsys, *common)
    plain = json.loads(out)
    assert [e["after"] for e in lash["events"][:2]] == ["gap", "positive_contact"]
    assert lash["energy_balance"]["relative_error"] < 1e-6
    assert "events" not in plain  # without lash the linear simulation runs
    assert lash["metrics"]["max_jerk"] > 1.5 * plain["metrics"]["max_jerk"]
    assert lash["metrics"]["first_peak_acceleration"] > plain["metrics"]["first_peak_acceleration"]


def test_two_lash_locations(capsys):
    rc, out, _ = run_command(
        capsys, "simulate", "--lash", "gearbox=0.01", "--lash", "final_drive=0.01",
        "--t-end", "1.5", "--json",
    )
    assert rc == 0
    assert json.loads(out)["energy_balance"]["relative_error"] < 1e-6


def test_launch_from_standstill(capsys):
    rc, out, _ = run_command(
        capsys, "simulate", "--maneuver", "launch", "--throttle", "40", "--t-step", "0.2",
        "--duration", "1.5", "--t-end", "2.5", "--json",
    )
    assert rc == 0
    doc = json.loads(out)
    assert doc["maneuver"] == "launch"
    assert [(e["before"], e["after"]) for e in doc["events"]] == [("slipping", "locked")]
    assert doc["energy_balance"]["dissipated_clutch_friction_j"] > 0
    assert doc["final"]["vehicle_speed_m_s"] > 1.0


def test_clutch_slip_in_the_engaged_phase(capsys):
    rc, out, _ = run_command(capsys, "simulate", "--clamp-force", "1500", "--t-end", "2", "--json")
    assert rc == 0
    events = [(e["before"], e["after"]) for e in json.loads(out)["events"]]
    assert events[:2] == [("locked", "slipping"), ("slipping", "locked")]
    rc, _, err = run_command(capsys, "simulate", "--clamp-force", "-5")
    assert rc == 2 and "clutch_friction.clamp_force" in err


def test_metrics_command_equals_the_api(capsys):
    rc, out, _ = run_command(capsys, "metrics", "--model", "driveshaft", "--t-end", "3", "--json")
    assert rc == 0
    doc = json.loads(out)["metrics"]
    ref = simulate(build_model("driveshaft"), TipIn(), t_end=3.0).metrics
    assert_allclose(doc["first_peak_acceleration"], ref.first_peak_acceleration, rtol=1e-6)
    assert_allclose(doc["settling_time"], ref.settling_time, rtol=1e-6)
    rc, out, _ = run_command(capsys, "metrics", "--model", "driveshaft", "--t-end", "3")
    assert rc == 0
    assert "first_peak_acceleration_m_s2" in out and "vdv_m_s1_75" in out


def test_metrics_with_the_anti_jerk_controller(capsys):
    base = ["metrics", "--t-end", "2.5", "--json"]
    rc, out, _ = run_command(capsys, *base)
    plain = json.loads(out)["metrics"]
    rc, out, _ = run_command(capsys, *base, "--antijerk-gain", "2")
    ctrl = json.loads(out)
    assert rc == 0 and "energy_balance" in ctrl
    ctrl = ctrl["metrics"]
    assert ctrl["first_cycle_peak_to_peak"] < 0.7 * plain["first_cycle_peak_to_peak"]
    assert ctrl["response_delay"] - plain["response_delay"] < 0.1


def test_campbell_json_plot_and_text(tmp_path, capsys):
    png = tmp_path / "campbell.png"
    rc, out, _ = run_command(
        capsys, "campbell", "--lash", "gearbox=0.01",
        "--rpm-min", "1000", "--rpm-max", "6000", "--points", "11", "--json", "--plot", png,
    )
    assert rc == 0
    doc = json.loads(out)
    assert doc["orders"] == [2.0, 4.0, 6.0]
    assert len(doc["speeds_rpm"]) == 11
    assert doc["regimes"][0] == {"gearbox_lash": "positive_contact"}
    freqs = [np.nanmax(np.array(m["frequency_hz"], dtype=float)) for m in doc["modes"]]
    for c in doc["crossings"]:
        assert_allclose(c["frequency_hz"], c["order"] * c["speed_rpm"] / 60.0, rtol=1e-12)
    assert max(freqs) > 100  # the gear mesh mode in contact
    assert png.read_bytes()[:4] == b"\x89PNG"
    rc, out, _ = run_command(capsys, "campbell", "--cylinders", "6", "--points", "5")
    assert rc == 0 and "orders 3, 6, 9" in out


def test_modes_with_lash_in_contact_are_the_linear_modes(capsys):
    # the lash's contact is as stiff as the driveshaft by default: the same modes
    rc, out, _ = run_command(capsys, "modes", "--json", "--lash", "driveshaft=0.05")
    assert rc == 0
    lash = json.loads(out)
    rc, out, _ = run_command(capsys, "modes", "--json")
    plain = json.loads(out)
    assert lash["regimes"] == {"driveshaft_lash": "positive_contact"}
    assert "regimes" not in plain
    assert [m["name"] for m in lash["modes"]] == [m["name"] for m in plain["modes"]]
    assert_allclose([m["natural_frequency_hz"] for m in lash["modes"]],
                    [m["natural_frequency_hz"] for m in plain["modes"]], rtol=1e-9)
    rc, out, _ = run_command(capsys, "modes", "--lash", "driveshaft=0.05")
    assert rc == 0 and "regimes: driveshaft_lash positive_contact" in out


def test_the_regimes_of_the_modes_are_those_of_the_steady_motion_at_v0(capsys):
    # 3 % downhill: at 5 m/s the slope drives the car, the lash sits on its coast
    # flank; at 40 m/s the drag needs engine torque, the drive flank carries it
    downhill = ["--lash", "driveshaft=0.05", "--set", "vehicle.grade=-0.03"]
    regimes = {}
    for v0 in ("5", "40"):
        rc, out, _ = run_command(capsys, "modes", "--json", *downhill, "--v0", v0)
        assert rc == 0
        regimes[v0] = json.loads(out)["regimes"]["driveshaft_lash"]
    assert regimes == {"5": "negative_contact", "40": "positive_contact"}
    # in contact both flanks are the shaft's spring: the same Bode either way
    for v0 in ("5", "40"):
        assert run_command(capsys, "bode", "--points", "5", *downhill, "--v0", v0)[0] == 0


def test_gearbox_lash_splits_the_gearbox_into_two_inertias_and_a_contact(capsys):
    rc, out, _ = run_command(capsys, "modes", "--json", "--lash", "gearbox=0.03")
    assert rc == 0
    doc = json.loads(out)
    assert doc["regimes"] == {"gearbox_lash": "positive_contact"}
    assert len(doc["modes"]) == len(build_model().state_names) + 2


def test_bode_with_lash_in_contact_is_the_linear_bode(tmp_path, capsys):
    lash, plain = tmp_path / "lash.csv", tmp_path / "plain.csv"
    assert run_command(capsys, "bode", "--points", "50", "--csv", str(lash), "--lash",
                       "driveshaft=0.05")[0] == 0
    assert run_command(capsys, "bode", "--points", "50", "--csv", str(plain))[0] == 0
    a = np.genfromtxt(lash, delimiter=",", names=True)
    b = np.genfromtxt(plain, delimiter=",", names=True)
    assert a.dtype.names == b.dtype.names
    for name in a.dtype.names:
        assert_allclose(a[name], b[name], rtol=1e-7, atol=1e-9, err_msg=name)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["simulate", "--lash", "axle=0.1"], "not a lash location"),
        (["modes", "--lash", "axle=0.1"], "not a lash location"),
        (["modes", "--model", "chain.toml", "--lash", "driveshaft=0.05"],
         "model 'chain.toml' is a custom driveline: lash"),
        (["simulate", "--lash", "gearbox"], "expected NAME=RAD"),
        (["simulate", "--lash", "gearbox=-1"], ">= 0 rad"),
        (["campbell", "--rpm-min", "3000", "--rpm-max", "2000"], "--rpm-min"),
        (["modes", "--lash", "driveshaft=0.05", "--v0", "-1"],
         "vehicle_speed = -1.0 m/s is not allowed"),
    ],
)
def test_user_errors(args, message, capsys):
    rc, _, err = run_command(capsys, *args)
    assert rc == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
