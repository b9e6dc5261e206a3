"""docs/drivelines.md: every component type is documented, and every example loads.

The examples' steady speeds are checked against the product of their ratios (the
planetary one by Willis' equation), and the chapter's chain built from its parts
against the built-in model.
"""

import re
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

from drivetrain.components.registry import COMPONENT_TYPES
from drivetrain.linear import modes
from drivetrain.models import build_model
from drivetrain.models.custom import load_custom_model

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "drivelines.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```toml\n(.*?)```", DOC, flags=re.S)
EXAMPLES = {m.group(1): b for b in BLOCKS if (m := re.search(r'^name = "([^"]+)"', b, re.M))}
R_W = 0.30  # the set's wheel radius, Table 6.1


def section(type_name: str) -> str:
    match = re.search(rf"^### `{type_name}`\n(.*?)(?=^### |^## )", DOC, flags=re.S | re.M)
    assert match, f"no section for {type_name!r}"
    return match.group(1)


@pytest.mark.parametrize("type_name", list(COMPONENT_TYPES))
def test_every_type_and_key_is_documented(type_name):
    text = section(type_name)
    for key in COMPONENT_TYPES[type_name].keys():
        assert f"| `{key}` " in text, f"{type_name}.{key} is not in docs/drivelines.md"
    assert "Ports:" in text and "Signals:" in text


def load(tmp_path, name):
    path = tmp_path / f"{name}.toml"
    path.write_text(EXAMPLES[name], encoding="utf-8")
    return load_custom_model(path)


def speed_ratio(model) -> float:
    """Engine speed / wheel speed in the steady state at 10 m/s."""
    steady = model.steady_state(10.0)
    return steady.engine_speed / (10.0 / R_W)


def test_every_toml_block_loads(tmp_path):
    assert set(EXAMPLES) == {
        "rwd-sketch", "clutch-driveshaft-from-parts", "full-from-parts", "dmf-constant-mesh",
        "planetary-final-drive",
    }
    for name in EXAMPLES:
        model = load(tmp_path, name)
        assert model.name == name
        # every parameter of every component type has its unit (models.values)
        assert all(model.parameters.unit(s) for s in model.parameters), name
    assert_allclose(speed_ratio(load(tmp_path, "rwd-sketch")), 3.0 * 4.0, rtol=1e-10)


def test_chapter_chain_from_parts_is_the_built_in_model(tmp_path):
    model = load(tmp_path, "clutch-driveshaft-from-parts")
    reference = build_model("clutch-driveshaft", "textbook", gear=2)
    assert model.state_names == reference.state_names
    got, ref = modes(model.state_space()), modes(reference.state_space())
    assert_allclose(got.natural_frequency, ref.natural_frequency, rtol=1e-10)
    assert_allclose(speed_ratio(model), 2.0 * 4.0, rtol=1e-10)  # n_g n_f


def test_split_chain_from_parts_is_the_built_in_full_model(tmp_path):
    """The doc's split chain is Fig 6.17: the same states, equations, outputs and modes."""
    model = load(tmp_path, "full-from-parts")
    reference = build_model("full", "textbook")
    assert model.state_names == reference.state_names
    assert model.equations_text() == reference.equations.to_text()
    assert set(model.outputs) == set(reference.outputs)
    got, ref = modes(model.state_space()), modes(reference.state_space())
    assert_allclose(got.natural_frequency, ref.natural_frequency, rtol=1e-10)
    assert_allclose(speed_ratio(model), 3.0 * 4.0, rtol=1e-10)  # n_g n_f


def test_dual_mass_example_has_every_compliance_as_an_output(tmp_path):
    model = load(tmp_path, "dmf-constant-mesh")
    compliances = {n for n, s in model.signals.items() if s.variable == "q"}
    assert compliances == {
        "dual_mass_twist", "clutch_twist", "propshaft_twist", "driveshaft_twist",
        "tyre_deflection",
    }
    assert model.signals["tyre_deflection"].unit == "m"
    assert_allclose(speed_ratio(model), 1.5 * (4.0 / 3.0) * 4.0, rtol=1e-9)  # n_0 n_2 n_f


def test_planetary_example_follows_willis(tmp_path):
    model = load(tmp_path, "planetary-final-drive")
    n_planetary = (30 + 78) / 30  # ring held, sun in, carrier out
    assert_allclose(speed_ratio(model), 1.6 * 1.875 * n_planetary, rtol=1e-10)


def test_python_snippet_builds_the_rear_wheel_drive(monkeypatch):
    snippet = re.search(r"```python\n(.*?)```", DOC, flags=re.S).group(1)
    monkeypatch.chdir(ROOT)
    scope: dict = {}
    exec(compile(snippet, "docs/drivelines.md", "exec"), scope)  # noqa: S102 - the doc's own code
    assert "propshaft_twist" in scope["model"].signals
    assert "propshaft_twist" in scope["rwd"].signals
    assert_allclose(speed_ratio(scope["rwd"]), 3.0 * 4.0, rtol=1e-10)
