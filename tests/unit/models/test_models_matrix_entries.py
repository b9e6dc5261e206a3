"""Matrix entries as one printed numpy function of the parameter columns (models.numeric).

The printed source names every function by its module, so that a later process runs
it with only those modules bound; here entries with functions and branches are
printed, stored as plain data and evaluated against sympy at many columns at once.
"""

from __future__ import annotations

import json

import numpy as np
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.models.batch import _derive_entries
from drivetrain.models.numeric import MatrixEntries

a, b, c = sp.symbols("a b c", positive=True)


def test_entries_with_functions_and_branches_evaluate_as_sympy_does():
    A = sp.Matrix([
        [sp.sqrt(a * b), 0, sp.Min(a, b, c)],
        [sp.Piecewise((a, a > b), (2 * b, True)), sp.tanh(c) * sp.pi, 0],
        [sp.Max(a, c) / b, sp.Abs(a - c), sp.exp(-a) * sp.log(b)],
    ])
    B = sp.Matrix([[0], [sp.atan2(a, b)], [sp.Rational(1, 3) * c]])
    entries = _derive_entries([A, B], [a, b, c])
    assert "numpy.sqrt(" in entries.source and "functools.reduce(" in entries.source
    stored = MatrixEntries.from_data(json.loads(json.dumps(entries.data())))
    rng = np.random.default_rng(3)
    cols = [rng.uniform(0.1, 3.0, 7) for _ in range(3)]
    Am, Bm = stored.fill(cols, 7)
    for v in range(7):
        point = dict(zip((a, b, c), (col[v] for col in cols), strict=True))
        assert_allclose(Am[v], np.array(A.subs(point).evalf(), dtype=float), rtol=1e-13)
        assert_allclose(Bm[v], np.array(B.subs(point).evalf(), dtype=float), rtol=1e-13)


def test_all_zero_matrices_have_no_function():
    entries = _derive_entries([sp.zeros(2, 2)], [a])
    assert entries.source is None
    (Z,) = MatrixEntries.from_data(entries.data()).fill([np.ones(3)], 3)
    assert Z.shape == (3, 2, 2) and not Z.any()
