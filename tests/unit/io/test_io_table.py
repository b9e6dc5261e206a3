"""CSV tables written without pandas read back as pandas writes them."""

import io

import numpy as np
import pandas as pd
import pytest

from drivetrain.io import csv_text


def test_same_text_as_pandas_including_missing_values():
    rng = np.random.default_rng(3)
    cols = {"time_s": np.arange(7) * 1e-3, "a_m_s2": rng.normal(size=7) * 1e5,
            "b_deg": rng.normal(size=7) * 1e-7}
    cols["b_deg"][2] = np.nan
    expected = pd.DataFrame(cols).to_csv(index=False, float_format="%.9g")
    assert csv_text(cols) == expected
    back = pd.read_csv(io.StringIO(csv_text(cols)))
    np.testing.assert_allclose(back["a_m_s2"], cols["a_m_s2"], rtol=1e-9)
    assert np.isnan(back["b_deg"][2])


def test_names_that_would_need_quoting_are_refused():
    with pytest.raises(ValueError, match="quoting"):
        csv_text({"a,b": np.zeros(2)})
    assert csv_text({"x": np.ones(2)}) == "x\n1\n1\n"
