"""The interactive study app, driven headless."""

import matplotlib
import numpy as np

from drivetrain.app import Slider, StudyApp
from drivetrain.cli.main import main
from drivetrain.linear import modes
from drivetrain.models import build_model

matplotlib.use("Agg")


def test_slider_changes_recompute_the_response_and_the_modes():
    app = StudyApp(sliders=(Slider("driveshaft.damping"), Slider("clutch.stiffness")), t_end=3.0)
    fig = app.figure()
    slider = fig._drivetrain_widgets[0]
    slider.set_val(800.0)  # as if the user dragged it
    # independently: modes of a model rebuilt with the same damping
    ref = modes(build_model(overrides={"driveshaft.damping": 800.0}).state_space())
    osc = ref.is_oscillatory
    np.testing.assert_allclose(
        app.current["shuffle"][0], ref.natural_frequency_hz[osc][0], rtol=1e-9
    )
    assert app.current["shuffle"][1] > app.baseline["shuffle"][1]
    line = fig.axes[0].lines[1]
    np.testing.assert_allclose(line.get_ydata(), app.current["acceleration"])
    assert app.summary().startswith("shuffle")


def test_app_snapshot_command(tmp_path):
    out = tmp_path / "study.png"
    assert main(["app", "--snapshot", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_app_set_starts_the_study_from_the_given_design(tmp_path, monkeypatch):
    """Guards against ``app`` lacking the ``--set`` that the other model commands take."""
    made = []
    monkeypatch.setattr(StudyApp, "figure", lambda self: made.append(self) or _blank())
    out = tmp_path / "study.png"
    assert main(["app", "--set", "clutch.stiffness=800", "--snapshot", str(out)]) == 0
    app = made[0]
    assert app.base_values["clutch.stiffness"] == 800.0
    # independently: the shuffle mode of the model built with that stiffness
    ref = modes(build_model(overrides={"clutch.stiffness": 800.0}).state_space())
    np.testing.assert_allclose(
        app.baseline["shuffle"][0], ref.natural_frequency_hz[ref.is_oscillatory][0], rtol=1e-9
    )


def test_app_set_rejects_an_unknown_parameter(tmp_path, capsys):
    assert main(["app", "--set", "clutch.stifness=800", "--snapshot", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "clutch.stifness" in err


def _blank():
    from matplotlib.figure import Figure

    return Figure()
