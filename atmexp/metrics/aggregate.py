"""Aggregating a sweep's child runs: a summary table and grouped medians with percentiles.

The study reports the median over instances with the 35 % and 65 % percentiles as error bars
(docs/model.md §6); :func:`grouped` computes exactly that for every metric, per value of the declared
grouping keys. Rows are plain dicts (``run_id``, ``status``, then params and metrics by name), so
this module needs no MLflow.

>>> rows = [{"k": "a", "m": 1.0}, {"k": "a", "m": 3.0}, {"k": "b", "m": 5.0}]
>>> [(g["k"], g["n"], g["m_median"]) for g in grouped(rows, by=["k"], metrics=["m"])]
[('a', 2, 2.0), ('b', 1, 5.0)]
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence

import numpy as np

PERCENTILES = (35.0, 65.0)


def _number(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return v


def _sort_key(value):
    """Numbers, and lists of numbers as MLflow logs them ("[6, 12]"), in numeric order; then text."""
    nums = [_number(p.strip()) for p in str(value).strip("[]").split(",")]
    if all(isinstance(n, float) for n in nums):
        return (0, tuple(nums), "")
    return (1, (), str(value))


def grouped(rows: Sequence[dict], *, by: Sequence[str], metrics: Sequence[str]) -> list[dict]:
    """One row per distinct value of ``by``: n, and <metric>_median / _p35 / _p65 / _n."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row.get(k) for k in by), []).append(row)
    out = []
    for key in sorted(groups, key=lambda t: tuple(_sort_key(v) for v in t)):
        members = groups[key]
        entry = {k: v for k, v in zip(by, key)}
        entry["n"] = len(members)
        for m in metrics:
            vals = np.array([float(r[m]) for r in members if _is_finite(r.get(m))], dtype=float)
            entry[f"{m}_n"] = len(vals)
            if len(vals):
                lo, med, hi = np.percentile(vals, [PERCENTILES[0], 50.0, PERCENTILES[1]])
                entry.update({f"{m}_median": float(med), f"{m}_p35": float(lo), f"{m}_p65": float(hi)})
            else:
                entry.update({f"{m}_median": math.nan, f"{m}_p35": math.nan, f"{m}_p65": math.nan})
        out.append(entry)
    return out


def _is_finite(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def to_csv(rows: Iterable[dict]) -> str:
    rows = list(rows)
    fields: list[str] = []
    for r in rows:
        fields.extend(k for k in r if k not in fields)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fields, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()
