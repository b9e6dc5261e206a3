"""The numpy-array flavour of a generated module: one call for many parameter vectors.

A sweep's matrices are the parameter-only constants of such a module
(:class:`drivetrain.models.batch.BatchModel`); here constants with every kind of
function and branch the printer knows are evaluated at columns of many variants
and compared with sympy's values and with the plain module's, variant by variant.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from numpy.testing import assert_allclose

from drivetrain.compiled.plain import plain_system

a, b, c = sp.symbols("a b c", positive=True)
x = sp.Symbol("x")

CONSTANTS = [
    sp.sqrt(a * b),
    sp.Min(a, b, c),
    sp.Max(a, c) / b,
    sp.Piecewise((a, a > b), (2 * b, c > 1), (c, True)),
    sp.Piecewise((1, sp.And(a > 1, b < 2)), (2, sp.Or(a < 0.5, c > 2.5)), (3, True)),
    sp.tanh(c) * sp.pi,
    sp.Abs(a - c) * sp.sign(b - 1),
    sp.exp(-a) * sp.log(b),
    sp.atan2(a, b) + sp.atan(c) + sp.asin(1 / (1 + a)) + sp.acos(1 / (1 + b)),
    sp.Heaviside(a - b, 0.5),
    1 / sp.sqrt(c),
    sp.Rational(1, 3),  # a number: the same for every variant
]


def _systems():
    kw = {"constants": CONSTANTS}
    args = ([x], [a, b, c], [-a * x], {"x": x})
    return plain_system(*args, **kw), plain_system(*args, **kw, arrays=True)


def test_constants_of_many_variants_in_one_call_are_sympy_s_and_the_plain_module_s():
    plain, arrays = _systems()
    assert "np.where(" in arrays.source and "np.minimum(" in arrays.source
    assert "np.arcsin(" in arrays.source and "np.logical_and(" in arrays.source
    rng = np.random.default_rng(3)
    cols = [rng.uniform(0.1, 3.0, 40) for _ in range(3)]
    values = arrays.constants(cols)
    assert np.isscalar(values[-1]) and values[-1] == 1 / 3
    for v in range(40):
        point = dict(zip((a, b, c), (float(col[v]) for col in cols), strict=True))
        one = plain.constants([point[a], point[b], point[c]])
        for k, expr in enumerate(CONSTANTS):
            got = np.broadcast_to(values[k], (40,))[v]
            exact = float(sp.N(expr.subs(point), 17))
            assert_allclose(got, exact, rtol=1e-13, err_msg=str(expr))
            assert_allclose(got, one[k], rtol=1e-15, atol=0, err_msg=str(expr))


def test_a_module_for_arrays_is_a_source_of_its_own():
    plain, arrays = _systems()
    assert arrays.source != plain.source and "numpy arrays" in arrays.source
    assert "_jac(" not in arrays.source  # no caller evaluates it for many variants
