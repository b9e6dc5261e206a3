"""``drivetrain bondgraph FILE``: output formats, exit status and messages for bad files.

Run both in-process through :func:`drivetrain.cli.main.main` and, for some cases,
through the installed ``drivetrain`` console script in a subprocess.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from cli_helpers import run_command
from drivetrain.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
EXAMPLE_FILES = sorted((EXAMPLES / "bondgraphs").glob("*.toml"))


def S(names):
    return sp.symbols(names, real=True)


def assert_same(a, b):
    assert sp.simplify(sp.sympify(a) - sp.sympify(b)) == 0, f"{a} != {b}"


def console_script() -> str:
    """The ``drivetrain`` script installed next to this interpreter (or on PATH)."""
    here = Path(sys.executable).parent / "drivetrain"
    if here.is_file():
        return str(here)
    found = shutil.which("drivetrain")
    if found is None:
        pytest.skip("the drivetrain console script is not installed")
    return found


def run_script(*args):
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run(
        [console_script(), *map(str, args)], capture_output=True, text=True, timeout=120,
        env=env, check=False,
    )


def write(tmp_path, text, name="model.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


TORSIONAL = EXAMPLES / "bondgraphs" / "torsional_6_2_1.toml"
GEARS = EXAMPLES / "bondgraphs" / "rigid_gear_pair.toml"
DIFFERENTIAL = EXAMPLES / "bondgraphs" / "open_differential.toml"


def read_json_equations(text):
    """Parse the --json output; every name is read as a real symbol of the lists given."""
    data = json.loads(text)
    names = data["states"] + data["inputs"] + data["parameters"]
    local = {n: sp.Symbol(n, real=True) for n in names}
    eqs = {k: sp.sympify(v, locals=local) for k, v in data["equations"].items()}
    return data, eqs


# -- output formats ------------------------------------------------------------------------


def test_text_output_of_example_6_2_1(capsys):
    rc, out, err = run_command(capsys, "bondgraph", TORSIONAL)
    assert rc == 0 and err == ""
    lines = out.strip().splitlines()
    assert [ln.split(" = ")[0] for ln in lines] == ["dp_J/dt", "dq_K/dt"]
    local = {n: sp.Symbol(n, real=True) for n in ("T", "J", "K_T", "B_T", "p_J", "q_K")}
    T, J, K, B, p, q = (local[n] for n in ("T", "J", "K_T", "B_T", "p_J", "q_K"))
    assert_same(sp.sympify(lines[0].split(" = ")[1], locals=local), T - K * q - B * p / J)
    assert_same(sp.sympify(lines[1].split(" = ")[1], locals=local), p / J)


def test_json_output_of_example_6_2_1(capsys):
    rc, out, err = run_command(capsys, "bondgraph", "--json", TORSIONAL)
    assert rc == 0 and err == ""
    data, eqs = read_json_equations(out)
    assert data["states"] == ["p_J", "q_K"]
    assert data["inputs"] == ["T"]
    assert data["parameters"] == ["B_T", "J", "K_T"]
    assert data["eliminated"] == {} and data["effective_parameters"] == {}
    T, J, K, B, p, q = S("T J K_T B_T p_J q_K")
    assert_same(eqs["p_J"], T - K * q - B * p / J)
    assert_same(eqs["q_K"], p / J)


def test_json_output_of_the_rigid_gear_pair_reports_the_merge(capsys):
    rc, out, _ = run_command(capsys, "bondgraph", "--json", GEARS)
    assert rc == 0
    data, eqs = read_json_equations(out)
    T, J1, J2, n, p = S("T J_1 J_2 n p_J1")
    Jeq = J1 + J2 / n**2  # section 6.4.3
    assert data["states"] == ["p_J1"]
    assert data["eliminated"] == {"J2": "J1"}
    local = {s.name: s for s in (J1, J2, n)}
    assert_same(sp.sympify(data["effective_parameters"]["J1"], locals=local), Jeq)
    # damper b = 0.02 on the output shaft is seen as b / n^2 at the input
    assert_same(eqs["p_J1"], T - sp.Rational(2, 100) / n**2 * p / Jeq)


def test_json_output_of_the_open_differential_matches_lagrange(capsys):
    """Wheel speeds (wL, wR), carrier speed (wL + wR)/2, torque T on the carrier."""
    rc, out, _ = run_command(capsys, "bondgraph", "--json", DIFFERENTIAL)
    assert rc == 0
    data, eqs = read_json_equations(out)
    assert data["states"] == ["p_IL", "p_IR"]
    assert list(data["eliminated"]) == ["Ic"]
    T, Iw, Ic, Rw, wL, wR = S("T I_W I_c R_W wL wR")
    M = sp.Matrix([[Iw + Ic / 4, Ic / 4], [Ic / 4, Iw + Ic / 4]])
    acc = M.LUsolve(sp.Matrix([T / 2 - Rw * wL, T / 2 - Rw * wR]))
    pL, pR = S("p_IL p_IR")
    sub = {pL: Iw * wL, pR: Iw * wR}
    assert_same(eqs["p_IL"].xreplace(sub), Iw * acc[0])
    assert_same(eqs["p_IR"].xreplace(sub), Iw * acc[1])


def test_latex_output(capsys):
    rc, out, _ = run_command(capsys, "bondgraph", "--latex", TORSIONAL)
    assert rc == 0
    rows = out.strip().splitlines()
    assert rows[0] == "\\begin{align*}" and rows[-1] == "\\end{align*}"
    T, J, K, B, p, q = S("T J K_T B_T p_J q_K")
    assert rows[1] == r"\frac{d p_{J}}{dt} &= " + sp.latex(T - K * q - B * p / J) + r" \\"
    assert rows[2] == r"\frac{d q_{K}}{dt} &= " + sp.latex(p / J)


def test_dot_output_has_a_stroke_on_every_bond(capsys):
    rc, out, _ = run_command(capsys, "bondgraph", "--dot", TORSIONAL)
    assert rc == 0
    edges = re.findall(r'^\s*"(\w+)" -> "(\w+)" \[(.*)\];$', out, flags=re.M)
    assert [(t, h) for t, h, _ in edges] == [("T", "w"), ("w", "J"), ("w", "K"), ("w", "B")]
    # by hand: w receives T's effort, J receives w's (integral), w receives K's and B's
    assert [("tee" in a and "arrowtail" not in a) for _, _, a in edges] == [
        True, True, False, False]
    assert all("arrowtail=\"tee\"" in a for _, _, a in edges[2:])


def test_output_formats_are_mutually_exclusive(capsys):
    with pytest.raises(SystemExit) as info:
        main(["bondgraph", "--json", "--latex", str(TORSIONAL)])
    assert info.value.code == 2
    capsys.readouterr()


def test_console_script_prints_json_equations():
    proc = run_script("bondgraph", "--json", TORSIONAL)
    assert proc.returncode == 0, proc.stderr
    _, eqs = read_json_equations(proc.stdout)
    T, J, K, B, p, q = S("T J K_T B_T p_J q_K")
    assert_same(eqs["p_J"], T - K * q - B * p / J)
    assert_same(eqs["q_K"], p / J)


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: p.name)
def test_every_shipped_example_runs(capsys, path):
    for flags in ([], ["--json"], ["--latex"], ["--dot"]):
        rc, out, err = run_command(capsys, "bondgraph", *flags, path)
        assert rc == 0, err
        assert out.strip() and err == ""


def test_there_are_example_files():
    assert len(EXAMPLE_FILES) >= 2


def test_python_api_example_script_runs():
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / "bondgraph_example.py")],
        capture_output=True, text=True, timeout=120, check=False,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    assert proc.returncode == 0, proc.stderr
    assert "J_1 + J_2/n**2" in proc.stdout


# -- bad files: exit status 2, one line on stderr, no traceback ----------------------------

GOOD_HEAD = """\
    [elements.T]
    type = "Se"
    [elements.w]
    type = "1"
    [elements.J]
    type = "I"
    value = "J"
"""

BAD_FILES = {
    "invalid_toml": ('bonds = [["T", "w"]]\n[elements.T]\ntype = Se\n', ["line 3"]),
    "unknown_type": (
        'bonds = [["T", "w"], ["w", "J"]]\n' + GOOD_HEAD + '[elements.X]\ntype = "Q"\n',
        ["'X'", "unknown type 'Q'"],
    ),
    "bond_to_unknown_element": (
        'bonds = [["T", "w"], ["w", "J"], ["w", "Nope"]]\n' + GOOD_HEAD,
        ["'Nope'", "unknown element"],
    ),
    "element_without_bond": (
        'bonds = [["T", "w"], ["w", "J"]]\n' + GOOD_HEAD + '[elements.D]\ntype = "R"\nvalue = 1\n',
        ["'D'", "no bond"],
    ),
    "one_port_with_two_bonds": (
        'bonds = [["T", "w"], ["w", "J"], ["v", "J"], ["T", "v"]]\n' + GOOD_HEAD
        + '[elements.v]\ntype = "0"\n',
        ["'T'", "port used twice"],
    ),
    "tf_with_two_bonds_in": (
        'bonds = [["T", "w"], ["w", "J"], ["w", "tf"], ["v", "tf"], ["v", "J2"]]\n' + GOOD_HEAD
        + '[elements.v]\ntype = "1"\n[elements.tf]\ntype = "TF"\nratio = "n"\n'
        '[elements.J2]\ntype = "I"\nvalue = "J2"\n',
        ["'tf'", "2 in and 0 out"],
    ),
    "causality_conflict": (
        'bonds = [["E1", "z"], ["E2", "z"], ["z", "C"]]\n[elements.E1]\ntype = "Se"\n'
        '[elements.E2]\ntype = "Se"\n[elements.z]\ntype = "0"\n'
        '[elements.C]\ntype = "C"\nvalue = "k"\n',
        ["'E1'", "'E2'", "causality conflict"],
    ),
    "negative_inertia": (
        'bonds = [["T", "w"], ["w", "J"]]\n' + GOOD_HEAD.replace('"J"\n', "-2.0\n"),
        ["'J'", "inertia must be positive", "-2"],
    ),
    "zero_stiffness": (
        'bonds = [["T", "w"], ["w", "J"], ["w", "K"]]\n' + GOOD_HEAD
        + '[elements.K]\ntype = "C"\nvalue = 0\n',
        ["'K'", "stiffness must be positive"],
    ),
    "infinite_inertia": (
        'bonds = [["T", "w"], ["w", "J"]]\n' + GOOD_HEAD.replace('"J"\n', '"1/0"\n'),
        ["'J'", "finite real number"],
    ),
}


def _check_one_line_error(rc, err, needles):
    assert rc == 2
    assert "Traceback" not in err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert err.startswith("drivetrain bondgraph: error: ")
    for needle in needles:
        assert needle in err, err


@pytest.mark.parametrize("flags", [[], ["--json"], ["--dot"]], ids=["text", "json", "dot"])
@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_file_exits_2_with_one_line(capsys, tmp_path, case, flags):
    text, needles = BAD_FILES[case]
    path = write(tmp_path, text, f"{case}.toml")
    rc, out, err = run_command(capsys, "bondgraph", *flags, path)
    assert out == ""
    _check_one_line_error(rc, err, needles)


def test_missing_file_exits_2(capsys, tmp_path):
    path = tmp_path / "does_not_exist.toml"
    rc, _, err = run_command(capsys, "bondgraph", path)
    _check_one_line_error(rc, err, ["does_not_exist.toml", "cannot read"])


def test_binary_file_exits_2(capsys, tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\x00")
    rc, _, err = run_command(capsys, "bondgraph", path)
    _check_one_line_error(rc, err, ["binary.toml", "UTF-8"])


def test_console_script_bad_file_exits_2_without_traceback(tmp_path):
    # one case only: the script takes seconds to start; main() covers the rest
    text, needles = BAD_FILES["causality_conflict"]
    proc = run_script("bondgraph", write(tmp_path, text, "causality_conflict.toml"))
    assert proc.stdout == ""
    _check_one_line_error(proc.returncode, proc.stderr, needles)


# --- declared outputs and --state-space ------------------------------------------------
MSD = EXAMPLES / "bondgraphs" / "mass_spring_damper.toml"


def _hand_msd(m, k, c):
    """Mass-spring-damper by hand, states p = m dx/dt and q = x:
    dp/dt = F - k q - c p/m, dq/dt = p/m; outputs dx/dt, k x and the source's speed."""
    A = [[-c / m, -k], [1 / m, 0]]
    B = [[1], [0]]
    C = [[1 / m, 0], [0, k], [1 / m, 0]]
    D = [[0], [0], [0]]
    return {"A": A, "B": B, "C": C, "D": D}


def test_state_space_of_a_mass_spring_damper_is_the_hand_derivation(capsys):
    rc, out, err = run_command(capsys, "bondgraph", MSD, "--state-space", "--json")
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["states"] == ["p_m", "q_k"]
    assert doc["inputs"] == ["F"]
    assert doc["outputs"] == ["velocity", "spring_force", "source_speed"]
    m, k, c = S("m k c")
    names = {"m": m, "k": k, "c": c}
    hand = _hand_msd(m, k, c)
    for key, rows in hand.items():
        got = doc["symbolic"][key]
        for g_row, h_row in zip(got, rows, strict=True):
            for g, h in zip(g_row, h_row, strict=True):
                assert sp.simplify(sp.sympify(g, locals=names) - h) == 0, (key, g, h)
    numeric = _hand_msd(2.0, 50.0, 0.4)  # the file's [parameters]
    for key, rows in numeric.items():
        np.testing.assert_allclose(np.array(doc["numeric"][key], float), rows, rtol=1e-12)


def test_state_space_text_prints_both_sets_of_matrices(capsys):
    rc, out, err = run_command(capsys, "bondgraph", MSD, "--state-space")
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[:3] == ["states: p_m, q_k", "inputs: F",
                         "outputs: velocity, spring_force, source_speed"]
    assert "A = [[-c/m, -k], [1/m, 0]]" in lines
    assert "# with m = 2, k = 50, c = 0.4" in lines
    assert "A = [[-0.2, -50], [0.5, 0]]" in lines
    assert "C = [[0.5, 0], [0, 50], [0.5, 0]]" in lines


def test_declared_outputs_appear_in_the_equations(capsys):
    rc, out, _ = run_command(capsys, "bondgraph", MSD)
    assert rc == 0
    assert "velocity = p_m/m" in out.splitlines()
    assert "spring_force = k*q_k" in out.splitlines()


def test_state_space_without_parameters_is_symbolic_only(capsys):
    rc, out, _ = run_command(capsys, "bondgraph", TORSIONAL, "--state-space")
    assert rc == 0
    assert "A = [[-B_T/J, -K_T], [1/J, 0]]" in out and "# with" not in out
    assert "outputs: (none)" in out and "C = []" in out


def test_state_space_does_not_combine_with_dot(capsys):
    rc, _, err = run_command(capsys, "bondgraph", MSD, "--state-space", "--dot")
    assert rc == 2 and "does not combine with --dot" in err


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ('[outputs]\ny = { speed = "m" }', "output 'y': expected { effort"),
        ('[outputs]\ny = { flow = "nowhere" }', "output 'y': unknown element 'nowhere'"),
        ('[outputs]\ny = { effort = 9 }', "output 'y': bond 9 does not exist"),
        ('[outputs]\ny = { effort = "v" }', "element 'v' (1) has no single effort"),
        ("[parameters]\nmass = 2.0", "parameter 'mass': not a symbol"),
        ('[parameters]\nm = "2"', "parameter 'm': expected a number, got a string"),
        ("[parameters]\nm = nan", "parameter 'm': expected a finite number"),
    ],
)
def test_bad_outputs_and_parameters_name_the_entry(tmp_path, capsys, table, message):
    text = MSD.read_text(encoding="utf-8").split("[outputs]")[0] + table + "\n"
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    rc, out, err = run_command(capsys, "bondgraph", path, "--state-space")
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert message in err, err
