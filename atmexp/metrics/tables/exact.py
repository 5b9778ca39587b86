"""The numbers of the exact-layer figures (the study's Section IV, Figs. 8–11): proven optima
against Δ_d and N_f, d0_max per instance, and what the validity maps show.

Tables are the children's CSV rows as read (``discretization_grid.csv``, ``d0max.csv``,
``i60.csv``: ``status`` and the solve's numbers, as text) and their validity maps (the JSON of
``validity_map_dd<Δ_d>.json``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from atmexp.metrics.tables.rows import counts


def optimal(table: list[dict]) -> list[dict]:
    """The solves proven optimal."""
    return [r for r in table if r["status"] == "optimal"]


def delay_by_step(grid: list[dict]) -> dict[int, list[tuple[int, float]]]:
    """Fig. 8 (top): per d_max (ascending), (Δ_d, minimum total delay) in order of Δ_d."""
    return {
        d_max: sorted((int(r["delay_step"]), float(r["total_delay"])) for r in grid if int(r["d_max"]) == d_max)
        for d_max in sorted({int(r["d_max"]) for r in grid})
    }


@dataclass(frozen=True)
class D0Max:
    """Fig. 8 (bottom): instances per (N_f, d0_max), and how many have d0_max ≤ 6 beside the study."""

    counts: dict[tuple[int, int], int]
    metrics: dict[str, float]
    comparison: list[dict]


def d0max(d0: list[dict]) -> D0Max:
    le6 = sum(int(r["d0_max"]) <= 6 for r in d0)
    comparison = (
        [
            {
                "statistic": "instances with d0_max > 6",
                "ours": len(d0) - le6,
                "study": 1,
                "note": f"of {len(d0)} proven here; the study reports one exception",
            }
        ]
        if d0
        else []
    )
    return D0Max(
        counts((int(r["flights"]), int(r["d0_max"])) for r in d0),
        {"d0max_instances": len(d0), "d0max_le6": le6},
        comparison,
    )


def delay_counts(ok: list[dict], x_key: str) -> dict[tuple[float, float], int]:
    """Figs. 9–10: proven optima per (``x_key``, total delay)."""
    return counts((float(r[x_key]), float(r["total_delay"])) for r in ok)


def i60_summary(table: list[dict]) -> tuple[dict[str, float], list[dict]]:
    """Figs. 9–10: counts of the solves by outcome, and the largest component proven optimal
    beside the study's ICM limit of 12 flights."""
    ok = optimal(table)
    beyond = sum(int(r["flights"]) > 12 for r in ok)
    comparison = [
        {
            "statistic": "largest I_60 component solved",
            "ours": max((int(r["flights"]) for r in ok), default=0),
            "study": 12,
            "note": "study: ICM, not proven; ours: RC2, proven optimal",
        }
    ]
    metrics = {
        "solves": len(table),
        "proven_optimal": len(ok),
        "timeouts": sum(r["status"] == "timeout" for r in table),
        "proven_beyond_12_flights": beyond,
    }
    return metrics, comparison


def validity_grid(vm: dict) -> np.ndarray:
    """A validity map's cells as numbers (NaN where undecided)."""
    return np.array([[np.nan if v is None else float(v) for v in r] for r in vm["valid"]])


def validity_summary(maps: list[dict]) -> tuple[dict[str, float], list[dict]]:
    """Fig. 11: how many valid regions are box-shaped, and how many switch thresholds fall on
    multiples of Δ_d/d_max, beside what the study states."""
    box = [m["box_shaped"] for m in maps if m["box_shaped"] is not None]
    multiples_e = multiples_c = total_e = total_c = 0
    for m in maps:
        quantum = m["delay_step"] / m["max_delay"]
        for key in ("switch_encoding", "switch_conflict"):
            v = m.get(key)
            if v is None:
                continue
            hit = abs(v / quantum - round(v / quantum)) < 1e-6
            if key == "switch_encoding":
                total_e, multiples_e = total_e + 1, multiples_e + hit
            else:
                total_c, multiples_c = total_c + 1, multiples_c + hit
    metrics = {
        "maps": len(maps),
        "box_shaped": sum(box),
        "switch_encoding_on_multiples": multiples_e,
        "switch_encoding_total": total_e,
        "switch_conflict_on_multiples": multiples_c,
        "switch_conflict_total": total_c,
    }
    comparison = [
        {
            "statistic": "box-shaped valid regions",
            "ours": f"{sum(box)}/{len(box)}",
            "study": "all instances up to 7 flights / 9 conflicts",
        },
        {
            "statistic": "thresholds at multiples of Δ_d/d_max (λ_encoding; λ_conflict)",
            "ours": f"{multiples_e}/{total_e}; {multiples_c}/{total_c}",
            "study": "yes (stated)",
        },
    ]
    return metrics, comparison
