"""`drivetrain export fmu`: the FMU that FMPy, an independent importer, validates and runs.

Every comparison is against ``drivetrain.simulation.simulate`` of the same model and
values (the path of ``drivetrain simulate``), on FMPy's output grid, relative to the
largest magnitude of each signal (twists and the acceleration pass through zero).
"""

import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from drivetrain.cli.main import main  # noqa: E402
from drivetrain.export.fmu import steady_throttle  # noqa: E402
from drivetrain.models import build_model  # noqa: E402
from drivetrain.models.system import numeric_model  # noqa: E402
from drivetrain.simulation import TipIn, TipOut, simulate  # noqa: E402

T_END = 3.0
T_STEP = 1.0
COMPARED = ("engine_speed_rpm", "vehicle_speed_m_s", "vehicle_acceleration_m_s2",
            "engine_torque_nm", "clutch_twist_deg", "driveshaft_twist_deg")
CHANGED = {"clutch.stiffness": 800.0, "driveshaft.stiffness": 6000.0,
           "driveshaft.damping": 400.0}


def needs_compiler():
    if shutil.which("cc") is None and shutil.which("gcc") is None:
        pytest.skip("no C compiler")


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    needs_compiler()
    path = tmp_path_factory.mktemp("fmu") / "clutch_driveshaft.fmu"
    assert main(["export", "fmu", "--out", str(path), "--v0", "5"]) == 0
    return path


def start_throttle(path) -> float:
    md = read_model_description(str(path))
    return float(next(v.start for v in md.modelVariables if v.name == "throttle"))


def run_fmu(path, kind, throttle0, after, start_values=None, t_end=T_END, extra=()):
    """FMPy's run with the throttle stepped from throttle0 to `after` at T_STEP."""
    signal = np.array([(0.0, throttle0), (T_STEP, throttle0), (T_STEP, after), (t_end, after)],
                      dtype=[("time", float), ("throttle", float)])
    options = {"relative_tolerance": 1e-10} if kind == "ModelExchange" else {}
    return simulate_fmu(str(path), fmi_type=kind, stop_time=t_end, output_interval=1e-3,
                        step_size=1e-3, input=signal, start_values=start_values or {},
                        output=[*COMPARED, *extra], **options)


def assert_matches(fmu_result, maneuver, overrides=None, rtol=1e-4):
    """Every compared output equals simulate's within rtol of its largest magnitude."""
    model = numeric_model("clutch-driveshaft", "textbook", 1, overrides)
    ref = simulate(model, maneuver, v0=5.0, t_end=T_END, rtol=1e-10)
    t = fmu_result["time"]
    keep = np.abs(t - T_STEP) > 1.5e-3  # the instant of the step is on both sides of it
    by_column = {s.column: s for s in ref.signals.values()}
    for column in COMPARED:
        sig = by_column[column]
        expected = np.interp(t[keep], ref.time, sig.to_display(ref.outputs[sig.name]))
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(fmu_result[column][keep], expected, rtol=0,
                                   atol=rtol * scale, err_msg=column)


def test_fmpy_validation_finds_no_problem(fmu):
    assert validate_fmu(str(fmu)) == []


def test_the_fmu_has_the_variables_of_the_simulate_csv_and_every_parameter(fmu):
    md = read_model_description(str(fmu))
    by_name = {v.name: v for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert outputs == list(COMPARED)
    assert by_name["engine_speed_rpm"].unit == "rpm"
    assert by_name["clutch_twist_deg"].unit == "deg"
    assert by_name["clutch.stiffness"].unit == "N m/rad"
    assert by_name["vehicle.mass"].causality == "parameter"
    assert float(by_name["driveshaft.stiffness"].start) == 10000.0  # Table 6.1
    assert by_name["throttle"].causality == "input"
    model = build_model("clutch-driveshaft")
    dotted = {b.dotted for b in model.assembly.bindings.values()}
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert params == dotted | {"engine.braking_coefficient", "v0"}
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    with zipfile.ZipFile(fmu) as zf:
        assert "binaries/linux64/clutch_driveshaft.so" in zf.namelist()


@pytest.mark.parametrize("kind", ["ModelExchange", "CoSimulation"])
def test_a_tip_in_equals_simulate(fmu, kind):
    result = run_fmu(fmu, kind, start_throttle(fmu), 100.0)
    assert_matches(result, TipIn(throttle=100.0, t_step=T_STEP))


def test_co_simulation_at_1_ms_reproduces_model_exchange(fmu):
    """The internal integrator's error control: one 1 ms communication step per output."""
    throttle0 = start_throttle(fmu)
    me = run_fmu(fmu, "ModelExchange", throttle0, 100.0)
    cs = run_fmu(fmu, "CoSimulation", throttle0, 100.0)
    keep = np.abs(cs["time"] - T_STEP) > 1.5e-3
    for column in COMPARED:
        # ME reports the event instant twice; interpolate it away from the step
        expected = np.interp(cs["time"][keep], me["time"], me[column])
        np.testing.assert_allclose(cs[column][keep], expected, rtol=0,
                                   atol=1e-4 * np.max(np.abs(expected)), err_msg=column)


@pytest.mark.parametrize("kind", ["ModelExchange", "CoSimulation"])
def test_stiffness_and_damping_set_through_start_values_equal_simulate_with_them(fmu, kind):
    """The values an importer sets before initialisation reach the steady state and the
    dynamics (the FMU solves its steady state in its own initialisation)."""
    model = build_model("clutch-driveshaft", overrides=CHANGED)
    throttle0, _ = steady_throttle(model, 5.0)
    result = run_fmu(fmu, kind, throttle0, 100.0, start_values=CHANGED)
    assert_matches(result, TipIn(throttle=100.0, t_step=T_STEP), overrides=CHANGED)


def test_the_initialisation_solves_the_steady_state_of_the_values_it_is_given(fmu):
    """A new vehicle damping changes the steady torque; a new v0 the speed: the FMU's
    steady throttle and torque are those of the Python steady state and map."""
    values = {"vehicle.damping": 35.0, "v0": 8.0}
    model = build_model("clutch-driveshaft", overrides={"vehicle.damping": 35.0})
    throttle0, torque0 = steady_throttle(model, 8.0)
    result = run_fmu(fmu, "ModelExchange", throttle0, throttle0, start_values=values,
                     t_end=1.2, extra=("steady_throttle", "steady_engine_torque"))
    np.testing.assert_allclose(result["steady_throttle"][0], throttle0, rtol=1e-9)
    np.testing.assert_allclose(result["steady_engine_torque"][0], torque0, rtol=1e-9)
    np.testing.assert_allclose(result["vehicle_speed_m_s"], 8.0, rtol=1e-9)
    np.testing.assert_allclose(result["engine_torque_nm"], torque0, rtol=1e-8)


def test_a_closed_throttle_is_engine_braking_as_in_a_tip_out(fmu):
    """At 0 % the FMU releases the pedal (-c_b omega_e), the rule of a tip-out."""
    result = run_fmu(fmu, "ModelExchange", start_throttle(fmu), 0.0)
    assert_matches(result, TipOut(t_step=T_STEP))


def test_the_sources_compile_on_their_own_with_the_standard_headers(fmu, tmp_path):
    """The sources build without the package, with the FMI 2.0 headers FMPy ships in
    place of the FMU's own declarations."""
    with zipfile.ZipFile(fmu) as zf:
        names = [n for n in zf.namelist() if n.startswith("sources/")]
        zf.extractall(tmp_path, members=names)
    sources = tmp_path / "sources"
    c_files = sorted(sources.glob("*.c"))
    assert len(c_files) == 2
    compiler = shutil.which("gcc") or shutil.which("cc")
    for headers in ("own", "standard"):
        if headers == "standard":
            for header in Path(fmpy.__file__).parent.joinpath("c-code").glob("fmi2*.h"):
                shutil.copy(header, sources / header.name)
        for c_file in c_files:
            done = subprocess.run(
                [compiler, "-c", "-std=c99", "-Wall", "-Werror", "-I", str(sources),
                 str(c_file), "-o", str(tmp_path / f"{c_file.stem}.o")],
                capture_output=True, text=True,
            )
            assert done.returncode == 0, f"{headers} headers, {c_file.name}: {done.stderr}"


def test_without_a_compiler_the_command_exits_2_and_source_only_still_writes(
        tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    out = tmp_path / "a.fmu"
    assert main(["export", "fmu", "--out", str(out), "--model", "rigid"]) == 2
    err = capsys.readouterr().err
    assert "no C compiler" in err and "--source-only" in err
    assert not out.exists()
    assert main(["export", "fmu", "--out", str(out), "--model", "rigid", "--source-only"]) == 0
    with zipfile.ZipFile(out) as zf:
        names = zf.namelist()
    assert not [n for n in names if n.startswith("binaries/")]
    assert "sources/drivetrain_fmu.c" in names and "sources/a_model.c" in names
    assert validate_fmu(str(out)) == []


@pytest.mark.parametrize("args", [
    ["--lash", "driveshaft=0.05"],
    ["--clutch-slip"],
    ["--model", str(Path(__file__).resolve().parents[2] / "examples/dual_mass_flywheel.toml")],
])
def test_a_nonlinear_model_is_refused_with_exit_2(tmp_path, args, capsys):
    out = tmp_path / "n.fmu"
    assert main(["export", "fmu", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert "linear drivelines only" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_custom_chain_exports_with_its_components_parameters(tmp_path):
    """A TOML chain's own instances (a propeller shaft) are parameters with the unit and
    meaning of their component's fields, and Co-Simulation equals simulate."""
    needs_compiler()
    from drivetrain.models import load_custom_model

    toml = Path(__file__).resolve().parents[2] / "examples/rwd_propshaft.toml"
    path = tmp_path / "rwd.fmu"
    assert main(["export", "fmu", "--out", str(path), "--model", str(toml)]) == 0
    md = read_model_description(str(path))
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["propshaft.stiffness"].unit == "N m/rad"
    assert by_name["propshaft_twist_deg"].causality == "output"
    model = load_custom_model(toml)
    ref = simulate(model.numeric, TipIn(throttle=100.0, t_step=T_STEP), v0=5.0, t_end=2.0,
                   rtol=1e-10)
    signal = np.array([(0.0, start_throttle(path)), (T_STEP, start_throttle(path)),
                       (T_STEP, 100.0), (2.0, 100.0)], dtype=[("time", float), ("throttle", float)])
    got = simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=2.0, output_interval=1e-3,
                       input=signal, output=["engine_speed_rpm", "propshaft_twist_deg"])
    keep = np.abs(got["time"] - T_STEP) > 1.5e-3
    for name in ("engine_speed", "propshaft_twist"):
        sig = ref.signals[name]
        expected = np.interp(got["time"][keep], ref.time, sig.to_display(ref.outputs[name]))
        np.testing.assert_allclose(got[sig.column][keep], expected, rtol=0,
                                   atol=1e-4 * np.max(np.abs(expected)), err_msg=name)
