"""The ``drivetrain`` commands simulate, steady, modes, bode, equations and params.

Run in-process through :func:`drivetrain.cli.main.main` (with capsys) and, for some
cases, through the installed console script in a subprocess. Numbers are checked
against the chapter's closed forms typed here (Table 6.1 with R_p = 0.02, Examples
6.5.1a-6.5.3a, Example 6.5.4(a) with A[2][2] corrected) or against the library API the
command is a front end to. User errors must exit with status 2 and one line on stderr,
without a traceback and without leaving an output file behind.
"""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from drivetrain.cli.main import main
from drivetrain.models import build_model
from drivetrain.parameters import load_vehicle, vehicle_to_toml
from drivetrain.simulation import TipIn, simulate

# Table 6.1 (R_p = 0.02 from the listing of Fig. 6.24)
m, I_e, I_c, I_g, I_p, I_cw, I_d, I_s, I_W = 1200.0, 0.3, 0.04, 0.05, 0.01, 0.1, 0.1, 0.5, 2.0
k_C, R_e, R_Cv, R_g, R_d, R_s, R_v = 500.0, 0.01, 10.0, 0.5, 0.1, 0.1, 20.0
n_f, r_W = 4.0, 0.3
RPM = 30.0 / math.pi
BASE_COLUMNS = [
    "time_s",
    "engine_speed_rpm",
    "vehicle_speed_m_s",
    "vehicle_acceleration_m_s2",
    "engine_torque_nm",
]
TWISTS = {
    "rigid": [],
    "clutch": ["clutch_twist_deg"],
    "driveshaft": ["driveshaft_twist_deg"],
    "clutch-driveshaft": ["clutch_twist_deg", "driveshaft_twist_deg"],
}


def R_CC(R_p=0.02):
    return R_v + (R_d + R_s + n_f**2 * (R_g + R_p)) / r_W**2  # Eq. (6.11)


def R_eq(n, R_p=0.02):
    return R_v + (R_d + R_s + n_f**2 * (R_g + R_p) + n**2 * R_e) / r_W**2  # Eq. (6.7)


def I_eq(n, mass=m):
    return mass + (I_cw + I_d + I_s + I_W + n_f**2 * (I_g + I_p) + n**2 * (I_e + I_c)) / r_W**2


def run(args, capsys):
    """(exit status, stdout, stderr) of main(args); argparse errors exit via SystemExit."""
    try:
        rc = main(args)
    except SystemExit as exc:
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


def console_script() -> str:
    """The ``drivetrain`` script installed next to this interpreter (or on PATH)."""
    here = Path(sys.executable).parent / "drivetrain"
    if here.is_file():
        return str(here)
    found = shutil.which("drivetrain")
    if found is None:  # pragma: no cover - the package is installed in the test venv
        pytest.skip("the drivetrain console script is not installed")
    return found


# --- simulate ---------------------------------------------------------------------------
def test_simulate_with_defaults(capsys):
    rc, out, err = run(["simulate"], capsys)
    assert rc == 0 and err == ""
    assert out.startswith("clutch-driveshaft tip-in: 5001 samples")
    expected = simulate(build_model("clutch-driveshaft"), TipIn(), v0=5.0, t_end=5.0)
    final_v = float(
        next(line for line in out.splitlines() if "vehicle_speed [m/s]" in line).split()[-1]
    )
    assert_allclose(final_v, expected["vehicle_speed"][-1], rtol=1e-4)  # printed to 5 digits


@pytest.mark.parametrize("name", list(TWISTS))
def test_simulate_csv_has_the_standard_columns_every_millisecond(name, tmp_path, capsys):
    path = tmp_path / "f.csv"
    rc, out, _ = run(["simulate", "--model", name, "--out", str(path)], capsys)
    assert rc == 0 and f"wrote {path}" in out
    df = pd.read_csv(path)
    assert list(df.columns) == BASE_COLUMNS + TWISTS[name]
    assert len(df) == 5001
    assert_allclose(np.diff(df["time_s"]), 1e-3, rtol=1e-6)
    assert_allclose(df["time_s"].iloc[[0, -1]], [0.0, 5.0], atol=1e-12)
    # first row: the steady state of Examples 6.5.1a-6.5.3a at 5 m/s in gear 1
    n = 12.0
    row = df.iloc[0]
    assert_allclose(row["engine_speed_rpm"], n * 5.0 / r_W * RPM, rtol=1e-8)
    assert_allclose(row["vehicle_speed_m_s"], 5.0, rtol=1e-8)
    assert_allclose(row["engine_torque_nm"], r_W * R_eq(n) * 5.0 / n, rtol=1e-8)
    if name == "clutch":
        theta_C0 = r_W * R_CC() * 5.0 / (n * k_C)
        assert_allclose(row["clutch_twist_deg"], math.degrees(theta_C0), rtol=1e-8)
    # the file holds what the library computes for the same options
    expected = simulate(build_model(name), TipIn(), v0=5.0, t_end=5.0)
    assert_allclose(df["vehicle_speed_m_s"], expected["vehicle_speed"], rtol=1e-8)


def test_simulate_plot_writes_a_png(tmp_path, capsys):
    path = tmp_path / "f.png"
    rc, out, _ = run(["simulate", "--model", "clutch", "--t-end", "2", "--plot", str(path)], capsys)
    assert rc == 0 and f"wrote {path}" in out
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]


def mt_torque(omega, throttle):
    """MT formula of Fig. 6.25 with the WOT fit of Fig. 6.24, N in rpm."""
    p = np.polyfit(
        [1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 5000, 5300],
        [80, 98, 100, 105, 110, 112, 109, 111, 104, 96.6],
        2,
    )
    rpm = np.asarray(omega) * RPM
    return np.polyval(p, rpm) * np.exp(
        -((1.003 * rpm) ** 1.824) * np.log1p(np.exp(-11.12 - 0.0888 * np.asarray(throttle)))
    )


def simulate_csv(tmp_path, capsys, *args):
    path = tmp_path / "f.csv"
    rc, _, err = run(["simulate", "--model", "clutch", "--out", str(path), *args], capsys)
    assert rc == 0, err
    df = pd.read_csv(path)
    return df["time_s"].to_numpy(), df["engine_speed_rpm"].to_numpy() / RPM, df


def test_every_maneuver(tmp_path, capsys):
    """Each --maneuver applies its torque law (CSV values have 9 digits: rtol 1e-7)."""
    # tip-in at 60 % from 2 s
    t, w, df = simulate_csv(
        tmp_path,
        capsys,
        "--maneuver",
        "tip-in",
        "--throttle",
        "60",
        "--t-step",
        "2",
        "--t-end",
        "3",
    )
    sel = t >= 2.0
    assert_allclose(df["engine_torque_nm"][sel], mt_torque(w[sel], 60.0), rtol=1e-7)
    assert_allclose(df["engine_torque_nm"][~sel], r_W * R_eq(12.0) * 5.0 / 12.0, rtol=1e-7)
    # tip-out from 10 m/s: engine braking -0.1 omega_e (Problem 6.9)
    t, w, df = simulate_csv(tmp_path, capsys, "--maneuver", "tip-out", "--v0", "10")
    assert_allclose(df["engine_torque_nm"][t >= 1.0], -0.1 * w[t >= 1.0], rtol=1e-7)
    assert_allclose(df["vehicle_speed_m_s"].iloc[0], 10.0, rtol=1e-9)
    # a 1.5 s pulse, braking after it (Problem 6.11)
    t, w, df = simulate_csv(tmp_path, capsys, "--maneuver", "pulse", "--duration", "1.5")
    during, after = (t >= 1.0) & (t < 2.5), t >= 2.5
    assert_allclose(df["engine_torque_nm"][during], mt_torque(w[during], 100.0), rtol=1e-7)
    assert_allclose(df["engine_torque_nm"][after], -0.1 * w[after], rtol=1e-7)
    # a ramp 0 -> 80 % over 0.4 s
    t, w, df = simulate_csv(
        tmp_path, capsys, "--maneuver", "ramp", "--throttle", "80", "--duration", "0.4"
    )
    throttle = np.clip((t - 1.0) / 0.4 * 80.0, 0.0, 80.0)
    sel = t >= 1.0
    assert_allclose(df["engine_torque_nm"][sel], mt_torque(w[sel], throttle[sel]), rtol=1e-7)
    # a throttle table from CSV
    table = tmp_path / "thr.csv"
    table.write_text("time_s,throttle_pct\n0.5,20\n1.5,70\n", encoding="utf-8")
    t, w, df = simulate_csv(tmp_path, capsys, "--maneuver", "table", "--table", str(table))
    throttle = np.interp(t, [0.5, 1.5], [20.0, 70.0])
    sel = t >= 0.5
    assert_allclose(df["engine_torque_nm"][sel], mt_torque(w[sel], throttle[sel]), rtol=1e-7)


def test_simulate_set_gear_and_vehicle(tmp_path, capsys):
    """--set, --gear 2 and --vehicle textbook-table reach the model: first rows against the
    closed-form steady states of Example 6.5.1a."""
    _, _, df = simulate_csv(tmp_path, capsys, "--set", "clutch.stiffness=800", "--t-end", "1.5")
    theta = r_W * R_CC() * 5.0 / (12.0 * 800.0)
    assert_allclose(df["clutch_twist_deg"].iloc[0], math.degrees(theta), rtol=1e-7)
    _, w, df = simulate_csv(tmp_path, capsys, "--gear", "2", "--t-end", "1.5")
    assert_allclose(w[0], 8.0 * 5.0 / r_W, rtol=1e-8)
    assert_allclose(df["engine_torque_nm"].iloc[0], r_W * R_eq(8.0) * 5.0 / 8.0, rtol=1e-7)
    _, _, df = simulate_csv(tmp_path, capsys, "--vehicle", "textbook-table", "--t-end", "1.5")
    assert_allclose(
        df["engine_torque_nm"].iloc[0], r_W * R_eq(12.0, R_p=0.5) * 5.0 / 12.0, rtol=1e-7
    )


def test_vehicle_from_a_toml_file(tmp_path, capsys):
    """A TOML written by vehicle_to_toml: the rigid mode of Eq. (6.9), -R_eq / I_eq, with the
    file's mass of 1500 kg."""
    path = tmp_path / "car.toml"
    params = load_vehicle("textbook").with_overrides({"vehicle.mass": 1500.0})
    path.write_text(vehicle_to_toml(params), encoding="utf-8")
    rc, out, _ = run(["modes", "--json", "--model", "rigid", "--vehicle", str(path)], capsys)
    assert rc == 0
    (mode,) = json.loads(out)["modes"]
    assert_allclose(mode["eigenvalue"], [-R_eq(12.0) / I_eq(12.0, 1500.0), 0.0], rtol=1e-10)
    rc, _, _ = run(
        ["simulate", "--model", "rigid", "--vehicle", str(path), "--out", str(tmp_path / "o.csv")],
        capsys,
    )
    assert rc == 0 and (tmp_path / "o.csv").is_file()


def test_simulate_json(capsys):
    rc, out, _ = run(["simulate", "--model", "driveshaft", "--json"], capsys)
    assert rc == 0
    doc = json.loads(out)
    assert doc["model"] == "driveshaft" and doc["maneuver"] == "tip-in"
    assert set(doc["final"]) == set(BASE_COLUMNS[1:] + TWISTS["driveshaft"])


# --- modes, steady, equations, bode, params ---------------------------------------------
def clutch_A():
    """Example 6.5.4(a) with A[2][2] = -(R_CC + n^2 R_Cv / r_W^2) / I_CC."""
    n = 12.0
    I_CC = m + (I_cw + I_d + I_s + I_W + n_f**2 * (I_g + I_p) + n**2 * I_c) / r_W**2  # (6.10)
    return np.array(
        [
            [-(R_e + R_Cv) / I_e, -k_C / I_e, n * R_Cv / (r_W * I_e)],
            [1.0, 0.0, -n / r_W],
            [
                n * R_Cv / (r_W * I_CC),
                n * k_C / (r_W * I_CC),
                -(R_CC() + n**2 * R_Cv / r_W**2) / I_CC,
            ],
        ]
    )


@pytest.mark.parametrize(("name", "count"), [("rigid", 1), ("clutch", 3), ("clutch-driveshaft", 5)])
def test_modes_json(name, count, capsys):
    rc, out, _ = run(["modes", "--json", "--model", name], capsys)
    assert rc == 0
    doc = json.loads(out)
    assert doc["model"] == name
    assert len(doc["modes"]) == count
    keys = {"eigenvalue", "natural_frequency_rad_s", "natural_frequency_hz", "damping_ratio",
            "name"}
    for mode in doc["modes"]:
        assert set(mode) == keys
        re, im = mode["eigenvalue"]
        assert_allclose(mode["natural_frequency_rad_s"], math.hypot(re, im), rtol=1e-12)
        assert_allclose(mode["natural_frequency_hz"], math.hypot(re, im) / (2 * math.pi))
        assert_allclose(mode["damping_ratio"], -re / math.hypot(re, im), rtol=1e-12)
    freqs = [mode["natural_frequency_rad_s"] for mode in doc["modes"]]
    assert freqs == sorted(freqs)
    if name == "clutch":
        got = np.array([complex(*mode["eigenvalue"]) for mode in doc["modes"]])
        want = np.linalg.eigvals(clutch_A())
        key = lambda z: (round(abs(z), 6), -z.imag)  # noqa: E731
        assert_allclose(sorted(got, key=key), sorted(want, key=key), rtol=1e-9)


def test_modes_table(capsys):
    rc, out, _ = run(["modes", "--model", "clutch"], capsys)
    assert rc == 0 and out.startswith("clutch, gear 1") and "Damping" in out


def test_steady_json(capsys):
    rc, out, _ = run(["steady", "--v0", "5", "--json", "--model", "clutch"], capsys)
    assert rc == 0
    doc = json.loads(out)
    assert {"states", "engine_torque_nm", "engine_speed_rpm", "vehicle_speed_m_s"} <= set(doc)
    n = 12.0
    theta_C0 = r_W * R_CC() * 5.0 / (n * k_C)  # Example 6.5.1a
    I_CC = m + (I_cw + I_d + I_s + I_W + n_f**2 * (I_g + I_p) + n**2 * I_c) / r_W**2
    assert_allclose(doc["engine_speed_rpm"], n * 5.0 / r_W * RPM, rtol=1e-12)
    assert_allclose(doc["engine_torque_nm"], R_e * n * 5.0 / r_W + k_C * theta_C0, rtol=1e-10)
    assert_allclose(doc["vehicle_speed_m_s"], 5.0, rtol=1e-12)
    assert_allclose(
        list(doc["states"].values()), [I_e * n * 5.0 / r_W, theta_C0, I_CC * 5.0], rtol=1e-10
    )


def test_steady_json_defaults(capsys):
    """``steady --v0 5 --json`` on the default clutch-driveshaft model: T_e0 = r_W R_eq v0 / n
    (Eq. 6.9 at rest, the same in every model) and theta_S0 = r_W R_CDC v0 / k_S."""
    rc, out, _ = run(["steady", "--v0", "5", "--json"], capsys)
    assert rc == 0
    doc = json.loads(out)
    assert doc["model"] == "clutch-driveshaft"
    assert_allclose(doc["engine_torque_nm"], r_W * R_eq(12.0) * 5.0 / 12.0, rtol=1e-10)
    assert_allclose(doc["engine_speed_rpm"], 12.0 * 5.0 / r_W * RPM, rtol=1e-12)
    assert_allclose(doc["vehicle_speed_m_s"], 5.0, rtol=1e-12)
    R_CDC = R_v + R_s / r_W**2  # Eq. (6.25)
    assert_allclose(doc["states"]["q_driveshaft.spring"], r_W * R_CDC * 5.0 / 10000.0, rtol=1e-10)


def test_steady_text(capsys):
    rc, out, _ = run(["steady", "--v0", "10", "--model", "driveshaft"], capsys)
    assert rc == 0 and "driveshaft_twist [deg]" in out


@pytest.mark.parametrize("fmt", ["text", "latex", "json"])
def test_equations_formats(fmt, capsys):
    rc, out, _ = run(["equations", "--model", "clutch", "--format", fmt], capsys)
    assert rc == 0
    if fmt == "text":
        assert "dp_engine.inertia/dt =" in out and "dq_clutch.spring/dt =" in out
    elif fmt == "latex":
        assert out.startswith("\\begin{align") and "\\frac" in out
    else:
        doc = json.loads(out)
        assert doc["model"] == "clutch"
        assert doc["states"] == ["p_engine.inertia", "q_clutch.spring", "p_vehicle.mass"]
        assert doc["parameter_values"]["k_C"] == k_C
        assert doc["parameter_values"]["R_p"] == 0.02
        assert doc["parameter_units"]["k_C"] == "N m/rad" and doc["parameter_units"]["m"] == "kg"


def test_equations_of_a_model_with_lash_and_of_each_clutch_phase(capsys):
    """The lash law is in the equations: no torque across the gap, the contact spring's
    k_S (q - b/2) beyond it (at rest, so no damper torque); the slipping clutch's
    structure has the disc inertia and the friction torque T_cl as an input."""
    import sympy as sp

    rc, out, _ = run(["equations", "--lash", "driveshaft=0.05", "--format", "json"], capsys)
    assert rc == 0
    doc = json.loads(out)
    assert "q_driveshaft_lash.spring" in doc["states"] and "driveshaft_lash" in doc["regimes"]
    values = doc["parameter_values"]
    plain = {n: n.replace(".", "__") for n in doc["states"]}  # dotted names: not Python
    text = doc["equations"]["p_vehicle.mass"]
    for name, new in plain.items():
        text = text.replace(name, new)
    symbols = {n: sp.Symbol(n) for n in [*values, *plain.values(), "T_e"]}
    rhs = sp.sympify(text, locals=symbols)
    at_rest = {symbols[n]: v for n, v in values.items()}
    at_rest.update({symbols[n]: 0.0 for n in plain.values()})
    q = symbols[plain["q_driveshaft_lash.spring"]]
    assert float(rhs.subs({**at_rest, q: 0.01})) == 0.0  # inside the gap of +-0.025 rad
    assert_allclose(float(rhs.subs({**at_rest, q: 0.035})),
                    values["k_S"] * (0.035 - 0.025) / values["r_W"], rtol=1e-12)
    rc, out, _ = run(["equations", "--clutch-slip", "--phase", "slipping"], capsys)
    assert rc == 0 and "# slipping clutch" in out
    assert "dp_clutch_friction.disc_inertia/dt =" in out and "T_cl" in out
    rc, out, _ = run(["equations", "--clutch-slip"], capsys)
    assert rc == 0 and "# locked clutch" in out and "T_cl" not in out
    rc, _, err = run(["equations", "--phase", "slipping"], capsys)
    assert rc == 2 and "needs --clutch-slip" in err and "Traceback" not in err


def test_bode_csv_and_plot(tmp_path, capsys):
    """Example 6.5.5b for the clutch model: magnitude of C (j w I - A)^-1 B of Example
    6.5.4(a), input T_e, outputs v and a."""
    csv, png = tmp_path / "b.csv", tmp_path / "b.png"
    args = ["bode", "--model", "clutch", "--csv", str(csv), "--plot", str(png), "--points", "30"]
    rc, _, _ = run(args, capsys)
    assert rc == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    df = pd.read_csv(csv)
    assert len(df) == 30
    A = clutch_A()
    B = np.array([1.0 / I_e, 0.0, 0.0])
    C = np.vstack([[0.0, 0.0, 1.0], A[2]])
    H = np.array([C @ np.linalg.solve(1j * w * np.eye(3) - A, B) for w in df["omega_rad_s"]])
    assert_allclose(df["omega_rad_s"], 2 * math.pi * df["frequency_hz"], rtol=1e-8)
    speed = [c for c in df.columns if c.startswith("vehicle_speed") and "magnitude_db" in c]
    accel = [c for c in df.columns if c.startswith("vehicle_acc") and "magnitude_db" in c]
    assert_allclose(df[speed[0]], 20 * np.log10(np.abs(H[:, 0])), atol=1e-6)
    assert_allclose(df[accel[0]], 20 * np.log10(np.abs(H[:, 1])), atol=1e-6)


def test_params(capsys):
    rc, out, _ = run(["params"], capsys)
    assert rc == 0
    line = next(line for line in out.splitlines() if line.startswith("clutch.stiffness"))
    assert float(line.split()[1]) == k_C
    rc, out, _ = run(["params", "--json", "--set", "vehicle.mass=1500"], capsys)
    rows = {r["name"]: r["value"] for r in json.loads(out)}
    assert rows["vehicle.mass"] == 1500.0 and rows["final_drive.input_damping"] == 0.02


# --- user errors --------------------------------------------------------------------------
ERRORS = {
    "unknown model": (["simulate", "--model", "nope"], "unknown model 'nope'"),
    "unknown --set": (["simulate", "--set", "clutch.stifness=3"], "clutch.stifness"),
    "--set without =": (["simulate", "--set", "clutch.stiffness"], "NAME=VALUE"),
    "bad --v0": (["simulate", "--v0", "abc"], "'abc' is not a number"),
    "bad --set number": (["simulate", "--set", "clutch.stiffness=abc"], "clutch.stiffness"),
    "negative mass": (["simulate", "--set", "vehicle.mass=-5"], "vehicle.mass"),
    "no such gear": (["simulate", "--gear", "3"], "gear = 3"),
    "gear 0": (["simulate", "--gear", "0"], "gear = 0"),
    "t-end before t-step": (["simulate", "--t-end", "0.5"], "--t-end 0.5"),
    "negative throttle": (["simulate", "--throttle", "-5"], "throttle"),
    "table without file": (["simulate", "--maneuver", "table"], "--table"),
    "unknown maneuver": (["simulate", "--maneuver", "launchpad"], "--maneuver"),
    "steady bad --v0": (["steady", "--v0", "abc"], "'abc' is not a number"),
    "steady no --v0": (["steady"], "--v0"),
    "modes unknown model": (["modes", "--model", "nope"], "unknown model"),
    "params unknown set": (["params", "--vehicle", "nope"], "unknown vehicle 'nope'"),
}


def _error_cases(tmp_path):
    """Error cases; the simulate ones also ask for --out, which must not appear."""
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("name = \n[engine\n", encoding="utf-8")
    neg_toml = tmp_path / "neg.toml"
    text = vehicle_to_toml(load_vehicle("textbook")).replace("mass = 1200.0", "mass = -1200.0")
    neg_toml.write_text(text, encoding="utf-8")
    cases = dict(ERRORS)
    cases["invalid TOML"] = (["simulate", "--vehicle", str(bad_toml)], "bad.toml")
    cases["missing TOML"] = (["simulate", "--vehicle", str(tmp_path / "no.toml")], "no.toml")
    cases["negative mass in TOML"] = (["simulate", "--vehicle", str(neg_toml)], "mass")
    cases["missing table"] = (
        ["simulate", "--maneuver", "table", "--table", str(tmp_path / "none.csv")],
        "none.csv",
    )
    return cases


@pytest.mark.parametrize(
    "case", [*ERRORS, "invalid TOML", "missing TOML", "negative mass in TOML", "missing table"]
)
def test_user_errors_exit_2_with_one_line(case, tmp_path, capsys):
    args, expected = _error_cases(tmp_path)[case]
    out_file = tmp_path / "out" / "f.csv"
    out_file.parent.mkdir()
    if args[0] == "simulate":
        args = [*args, "--out", str(out_file), "--plot", str(out_file.with_suffix(".png"))]
    rc, out, err = run(args, capsys)
    assert rc == 2
    assert out == ""
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("drivetrain"), err
    assert expected in lines[0], err
    assert list(out_file.parent.iterdir()) == []  # no output file and no temporary


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["simulate", "--out", "{missing}/f.csv"], "does not exist"),
        (["simulate", "--plot", "{missing}/f.png"], "does not exist"),
        (["simulate", "--out", "{tmp}"], "is a folder"),
        (["bode", "--csv", "{missing}/b.csv"], "does not exist"),
        (["bode", "--plot", "{missing}/b.png"], "does not exist"),
    ],
)
def test_output_into_a_missing_folder(args, expected, tmp_path, capsys):
    """Checked before any computing: exit 2, one line, nothing written."""
    missing = tmp_path / "missing"
    args = [a.format(missing=missing, tmp=tmp_path) for a in args]
    rc, out, err = run(args, capsys)
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and expected in err
    assert not missing.exists()
    assert list(tmp_path.iterdir()) == []


# --- the installed console script ---------------------------------------------------------
def test_console_script_simulate_csv(tmp_path):
    path = tmp_path / "f.csv"
    proc = subprocess.run(
        [console_script(), "simulate", "--model", "clutch", "--t-end", "2", "--out", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        env=os.environ | {"MPLBACKEND": "Agg"},
    )
    assert proc.returncode == 0, proc.stderr
    df = pd.read_csv(path)
    assert list(df.columns) == BASE_COLUMNS + ["clutch_twist_deg"] and len(df) == 2001


@pytest.mark.parametrize(
    "args", [["simulate", "--v0", "abc"], ["simulate", "--set", "vehicle.mass=-5"]]
)
def test_console_script_user_error(args, tmp_path):
    out_file = tmp_path / "f.csv"
    proc = subprocess.run(
        [console_script(), *args, "--out", str(out_file)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert not out_file.exists()
