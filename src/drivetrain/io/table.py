"""CSV text of numeric tables, without a data-frame library."""

from __future__ import annotations

import numpy as np

__all__ = ["csv_text"]


def csv_text(columns: dict[str, np.ndarray], float_format: str = "%.9g") -> str:
    """The CSV text of equal-length numeric columns under their names.

    Numbers are written with `float_format`; NaN as an empty field (as spreadsheet
    programs and pandas read a missing value).  Names must not need quoting.
    """
    names = list(columns)
    for n in names:
        if any(c in n for c in ',"\n'):
            raise ValueError(f"column name {n!r} would need quoting")
    data = [np.asarray(v, dtype=float) for v in columns.values()]
    lines = [",".join(names)]
    row = ",".join([float_format] * len(data))
    if any(np.isnan(v).any() for v in data):
        lines += [",".join("" if x != x else float_format % x for x in r)
                  for r in zip(*(v.tolist() for v in data), strict=True)]
    else:
        lines += [row % r for r in zip(*(v.tolist() for v in data), strict=True)]
    return "\n".join(lines) + "\n"

