"""Reading child rows: a number by key, series logged per d_max, splits, medians over finite values,
and the medians-with-bands most figures draw.

>>> rows = [{"k": "a", "components_dmax12": 3.0, "components_dmax6": 5.0}, {"k": "b", "x": "n/a"}]
>>> suffixed(rows, "components")
{6: 5.0, 12: 3.0}
>>> number(rows[1], "x"), number(rows[1], "x", 0.0)
(nan, 0.0)
>>> [k for k, _ in split(rows, "k")]
[('a',), ('b',)]
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Bands:
    """Medians against x with their 35 % and 65 % percentiles."""

    x: np.ndarray
    median: np.ndarray
    p35: np.ndarray
    p65: np.ndarray


def number(row: dict, key: str, default=np.nan) -> float:
    """``row[key]`` as a float; ``default`` when it is missing or not a number."""
    try:
        return float(row.get(key, default))
    except (TypeError, ValueError):
        return default


def suffixed(rows: list[dict], stem: str) -> dict[int, float]:
    """{d_max: value} from metrics named ``<stem>_dmax<d>`` across the rows."""
    pat = re.compile(rf"^{re.escape(stem)}_dmax(\d+)$")
    out: dict[int, float] = {}
    for row in rows:
        for key, value in row.items():
            m = pat.match(key)
            if m:
                out[int(m.group(1))] = float(value)
    return dict(sorted(out.items()))


def split(rows, *keys) -> list[tuple[tuple, list[dict]]]:
    """The rows by their values of ``keys``, ordered by those values as text."""
    out: dict[tuple, list[dict]] = {}
    for r in rows:
        out.setdefault(tuple(r.get(k) for k in keys), []).append(r)
    return sorted(out.items(), key=lambda kv: tuple(str(v) for v in kv[0]))


def steps(rows) -> list[int]:
    """The rows' distinct ``discretization.delay_step`` values, sorted."""
    return sorted({int(number(r, "discretization.delay_step")) for r in rows})


def median(rows, key) -> float:
    """The median of ``key`` over the rows where it is finite (NaN if none)."""
    vals = [v for v in (number(r, key) for r in rows) if np.isfinite(v)]
    return float(np.median(vals)) if vals else np.nan


def stats(values) -> dict[str, float]:
    """max, median and 35/65 % percentiles over the finite values (NaN when there are none)."""
    v = np.array([x for x in values if np.isfinite(x)], dtype=float)
    if not len(v):
        return {"max": np.nan, "median": np.nan, "p35": np.nan, "p65": np.nan, "n": 0}
    lo, med, hi = np.percentile(v, [35, 50, 65])
    return {"max": float(v.max()), "median": float(med), "p35": float(lo), "p65": float(hi), "n": len(v)}


def argmax(values) -> int | None:
    """Index of the largest finite value; None when none is finite."""
    v = np.asarray(values, dtype=float)
    return int(np.nanargmax(v)) if np.any(np.isfinite(v)) else None


def counts(points) -> dict:
    """How often each point occurs, in order of first occurrence."""
    out: dict = {}
    for p in points:
        out[p] = out.get(p, 0) + 1
    return out
