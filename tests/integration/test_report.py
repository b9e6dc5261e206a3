"""``drivetrain report``: the section 6.5 page, its figures, and the numbers on it.

The page is written once per module, in-process through
:func:`drivetrain.cli.main.main`. Its numbers are compared with values computed here:
Table 6.2 with :func:`drivetrain.linear.modes` of each model's state space, the steady
states of Examples 6.5.1a-6.5.3a with the chapter's closed forms
(:mod:`drivetrain.physics`), and the rigid model's tip-out (Problems 6.9, 6.10) with
the exponential decay that Eq. (6.9) gives once the engine torque is -c_b omega_e.
"""

from __future__ import annotations

import contextlib
import io
import math
import struct
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from drivetrain.cli.main import main
from drivetrain.linear import modes
from drivetrain.models import build_model
from drivetrain.parameters import load_vehicle
from drivetrain.physics import (
    driveline_equivalents,
    evaluate_with_vehicle,
    steady_state_clutch_compliance,
    steady_state_clutch_driveshaft_compliance,
    steady_state_driveshaft_compliance,
    steady_state_rigid,
)
from drivetrain.report import compute_report

COMPLIANCE = ("clutch", "driveshaft", "clutch-driveshaft")
CLOSED_FORMS = {
    "rigid": steady_state_rigid,
    "clutch": steady_state_clutch_compliance,
    "driveshaft": steady_state_driveshaft_compliance,
    "clutch-driveshaft": steady_state_clutch_driveshaft_compliance,
}
RPM = 30.0 / math.pi
DEG = 180.0 / math.pi


class Page(HTMLParser):
    """Images, links, scripts and the numeric cells (data-key) of the report page."""

    def __init__(self):
        super().__init__()
        self.images: list[dict[str, str]] = []
        self.links: list[str] = []
        self.sources: list[str] = []
        self.scripts = 0
        self.cells: dict[str, tuple[float | None, str]] = {}
        self._key: str | None = None
        self._value: float | None = None
        self._text: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "script":
            self.scripts += 1
        if tag == "img":
            self.images.append(a)
        if "href" in a:
            self.links.append(a["href"])
        if "src" in a:
            self.sources.append(a["src"])
        if tag == "td" and "data-key" in a:
            self._key = a["data-key"]
            self._value = float(a["data-value"]) if "data-value" in a else None
            self._text = []

    def handle_data(self, data):
        if self._key is not None:
            self._text.append(data)

    def handle_endtag(self, tag):
        if tag == "td" and self._key is not None:
            assert self._key not in self.cells, f"duplicate data-key {self._key}"
            self.cells[self._key] = (self._value, "".join(self._text).strip())
            self._key = None

    def value(self, key: str) -> float:
        """The full-precision value of a cell."""
        assert key in self.cells, f"no cell {key!r} in the page"
        value = self.cells[key][0]
        assert value is not None, f"cell {key!r} has no value"
        return value

    def shown(self, key: str) -> float:
        """The number as printed in the cell."""
        return float(self.cells[key][1].replace("−", "-"))


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "section-6.5"  # missing; its parent exists
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        rc = main(["report", "--out", str(out)])
    page = Page()
    page.stderr = stderr.getvalue()
    if (out / "index.html").is_file():
        page.feed((out / "index.html").read_text(encoding="utf-8"))
    return rc, out, page


@pytest.fixture(scope="module")
def textbook():
    return load_vehicle("textbook")


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path.name} is not a PNG"
    return struct.unpack(">II", data[16:24])


def test_command_writes_page_and_every_figure_it_references(report):
    rc, out, page = report
    assert rc == 0
    assert (out / "index.html").is_file()
    sources = [img["src"] for img in page.images]
    assert len(sources) == len(set(sources))
    for src in sources:
        assert "/" not in src and "\\" not in src and ":" not in src, src
        assert src.endswith(".png")
        path = out / src
        assert path.is_file(), f"index.html references {src}, which was not written"
        width, height = png_size(path)
        img = next(i for i in page.images if i["src"] == src)
        assert (int(img["width"]), int(img["height"])) == (width, height)
    # no figure is written that the page does not show, and no temporary file is left
    assert sorted(p.name for p in out.glob("*.png")) == sorted(sources)
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]


def test_command_prints_each_stage_on_stderr(report):
    """Guards against a silent quarter of a minute: every stage is announced."""
    _, _, page = report
    stages = [line.split(": ", 1)[1].rsplit(" (", 1)[0] for line in page.stderr.splitlines()]
    assert stages[:3] == ["steady states", "tip-in responses (Examples 6.5.1b-6.5.3b)",
                          "modes and state-space matrices (Example 6.5.5)"]
    assert stages[3:6] == ["Problem 6.8", "Problem 6.9", "Problem 6.10"]
    assert stages[-1] == "writing the page" and stages[-2].endswith(" figures")
    seconds = [int(line.rsplit("(", 1)[1].split()[0]) for line in page.stderr.splitlines()]
    assert seconds == sorted(seconds)


def test_chapter_figures_are_all_there(report):
    _, _, page = report
    captions = " ".join(img["alt"] for img in page.images)
    # Figs 6.26-6.39 except 6.34 (the Simulink diagram), and the Bode plot Fig 6.40
    for number in [f"6.{k}" for k in range(26, 41) if k != 34]:
        assert f"Fig. {number} " in captions, f"Fig. {number} missing"
    for problem in ("Problem 6.8", "Problem 6.9", "Problem 6.10"):
        assert problem in captions


def test_page_is_self_contained(report):
    _, out, page = report
    text = (out / "index.html").read_text(encoding="utf-8")
    assert page.scripts == 0 and "javascript:" not in text.lower()
    assert all(link.startswith("#") for link in page.links), page.links
    for src in page.sources:
        assert "://" not in src and not src.startswith("//"), src
    assert "@import" not in text and "url(" not in text
    assert "docs/errata.md" in text


@pytest.mark.parametrize("name", COMPLIANCE)
def test_table_6_2_equals_modes_of_each_model(report, name):
    _, _, page = report
    expected = modes(build_model(name, "textbook", 1).state_space())
    prefix = f"table-6.2/{name}/"
    n_rows = sum(k.startswith(prefix) and k.endswith("/damping_ratio") for k in page.cells)
    assert n_rows == len(expected)
    for i in range(len(expected)):
        key = f"table-6.2/{name}/{i + 1}"
        for quantity, values in (
            ("natural_frequency_rad_s", expected.natural_frequency),
            ("natural_frequency_hz", expected.natural_frequency / (2 * np.pi)),
            ("damping_ratio", expected.damping_ratio),
        ):
            assert_allclose(page.value(f"{key}/{quantity}"), values[i], rtol=1e-12)
            # six significant digits on the page
            assert_allclose(page.shown(f"{key}/{quantity}"), values[i], rtol=5e-6)


@pytest.mark.parametrize("name", ["rigid", *COMPLIANCE])
def test_steady_states_equal_closed_forms(report, textbook, name):
    _, _, page = report
    cf = evaluate_with_vehicle(CLOSED_FORMS[name], textbook, 1, vehicle_speed=5.0)
    expected = {
        "engine_torque": cf.engine_torque,
        "engine_speed": cf.engine_speed * RPM,
        "clutch_twist": None if cf.clutch_twist is None else cf.clutch_twist * DEG,
        "driveshaft_twist": None if cf.driveshaft_twist is None else cf.driveshaft_twist * DEG,
    }
    for key, value in expected.items():
        cell = f"steady/{name}/{key}"
        if value is None:
            assert f"{cell}/model" not in page.cells
            continue
        assert_allclose(page.value(f"{cell}/model"), value, rtol=1e-9)
        assert_allclose(page.value(f"{cell}/closed"), value, rtol=1e-12)


def test_steady_states_against_hand_values(report, textbook):
    """omega_e0 = n v_0 / r_W in every model, and T_e0 = r_W R_eq v_0 / n: at rest the
    springs pass the torque unchanged, so every model needs the rigid model's torque."""
    _, _, page = report
    eq = driveline_equivalents(textbook, 1)
    n, r_w, v0 = 12.0, 0.30, 5.0  # Table 6.1: n_g n_f = 3 x 4, r_W = 30 cm
    for name in ("rigid", *COMPLIANCE):
        speed = page.value(f"steady/{name}/engine_speed/model")
        assert_allclose(speed, n * v0 / r_w * RPM, rtol=1e-10)
        assert_allclose(
            page.value(f"steady/{name}/engine_torque/model"),
            r_w * eq.rigid_damping * v0 / n,
            rtol=1e-9,
        )
    # the vehicle momentum is the lumped mass of each model times v_0 (Eqs 6.6-6.24)
    masses = {
        "rigid": eq.rigid_inertia,
        "clutch": eq.clutch_compliance_vehicle_inertia,
        "driveshaft": eq.driveshaft_compliance_vehicle_inertia,
        "clutch-driveshaft": eq.clutch_driveshaft_vehicle_inertia,
    }
    for name, mass in masses.items():
        assert_allclose(page.value(f"steady/{name}/p_vehicle.mass/model"), mass * v0, rtol=1e-10)


@pytest.mark.parametrize(
    ("key", "v0", "gear"), [("problem-6.9", 10.0, 1), ("problem-6.10", 15.0, 2)]
)
def test_rigid_tip_out_decays_exponentially(report, textbook, key, v0, gear):
    """Eq. (6.9) with T_e = -c_b omega_e = -c_b n v / r_W: I_eq dv/dt = -(R_eq + c_b n^2/r_W^2) v,
    so v(5 s) = v_0 exp(-4 s (R_eq + c_b n^2 / r_W^2) / I_eq) after the release at 1 s."""
    _, _, page = report
    eq = driveline_equivalents(textbook, gear)
    n, r_w, c_b = eq.overall_ratio, textbook.wheel.radius, 0.1  # Problem 6.9: T_be = -0.1 w_e
    rate = (eq.rigid_damping + c_b * n**2 / r_w**2) / eq.rigid_inertia
    v_end = v0 * math.exp(-4.0 * rate)
    assert_allclose(page.value(f"final/{key}/rigid/vehicle_speed"), v_end, rtol=1e-6)
    assert_allclose(page.value(f"final/{key}/rigid/vehicle_acceleration"), -rate * v_end, rtol=1e-5)
    assert_allclose(page.value(f"final/{key}/rigid/engine_speed"), n * v_end / r_w * RPM, rtol=1e-6)
    # the compliant models end close to the rigid one: their oscillations have died out
    for name in COMPLIANCE:
        assert_allclose(page.value(f"final/{key}/{name}/vehicle_speed"), v_end, rtol=1e-3)


def test_missing_parent_folder_exits_2_and_creates_nothing(tmp_path, capsys):
    out = tmp_path / "no-such-folder" / "report"
    rc = main(["report", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert "does not exist" in err and "no-such-folder" in err
    assert not (tmp_path / "no-such-folder").exists()


def test_out_that_is_a_file_exits_2(tmp_path, capsys):
    out = tmp_path / "report"
    out.write_text("not a folder")
    assert main(["report", "--out", str(out)]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert out.read_text() == "not a folder"


@pytest.mark.parametrize(
    "args",
    [["--set", "clutch.stiffness=-5"], ["--vehicle", "no-such-set"], ["--set", "clutch.stiffness"]],
)
def test_failed_computation_writes_nothing(tmp_path, capsys, args):
    out = tmp_path / "report"
    assert main(["report", "--out", str(out), *args]) == 2
    assert capsys.readouterr().err.startswith("drivetrain report: error:")
    assert not out.exists()


def test_overrides_reach_every_analysis():
    """--set values are those of the computed content; a one-gear set skips 6.8 and 6.10."""
    overrides = {"clutch.stiffness": 800.0, "gearbox.ratios": [3.0]}
    content = compute_report("textbook", overrides)
    expected = modes(build_model("clutch", "textbook", 1, overrides).state_space())
    computed = content.modal["clutch"].natural_frequency
    assert_allclose(computed, expected.natural_frequency, rtol=1e-12)
    # theta_C0 = r_W R_CC v_0 / (n k_C) with the new stiffness
    eq = driveline_equivalents(content.vehicle, 1)
    rows = {r.key: r for r in next(s for s in content.steady if s.model == "clutch").rows}
    assert_allclose(
        rows["clutch_twist"].model_value,
        0.3 * eq.clutch_compliance_vehicle_damping * 5 / (12 * 800),
        rtol=1e-9,
    )
    assert [p.key for p in content.problems] == ["problem-6.9"]
    assert len(content.skipped) == 2 and all("gear 2" in s for s in content.skipped)
