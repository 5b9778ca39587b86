"""The numbers of the annealing figures (the study's Section V, Figs. 12–16 and Tables I–II):
qubit counts, T99 medians with their 35–65 % bars, the J_F sweep's curves and optima, the best
run per instance and the embedding tables beside the study's.

>>> best_per_instance([{"instance_fingerprint": "a", "success_probability": 0.1, "id": 1},
...                    {"instance_fingerprint": "a", "success_probability": 0.3, "id": 2}])[0]["id"]
2
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from atmexp.metrics.aggregate import grouped
from atmexp.metrics.tables.rows import Bands, argmax, number, stats

#: p without chain-break repair: the reads with every chain intact that are optimal.
UNREPAIRED = "success_probability_unrepaired"
#: What tells one instance from another in a sweep (the params alone may not).
INSTANCE = ("instance_fingerprint", "discretization.delay_step")


def physical_per_logical(rows) -> dict[str, float]:
    """Fig. 12: the median ratio of physical to logical qubits over the runs that embedded."""
    x = np.array([number(r, "logical_qubits") for r in rows if np.isfinite(number(r, "physical_qubits"))])
    y = np.array([number(r, "physical_qubits") for r in rows if np.isfinite(number(r, "physical_qubits"))])
    return {"physical_per_logical_median": float(np.median(y / x))} if len(x) else {}


def t99_bands(rows, x_key: str) -> Bands:
    """The median T99 per value of ``x_key``, with its 35–65 % percentiles."""
    g = grouped(rows, by=[x_key], metrics=["t99_us"])
    return Bands(
        np.array([float(e[x_key]) for e in g]),
        np.array([e["t99_us_median"] for e in g]),
        np.array([e["t99_us_p35"] for e in g]),
        np.array([e["t99_us_p65"] for e in g]),
    )


def best_per_instance(rows, instance_keys=INSTANCE, metric="success_probability") -> list[dict]:
    """For each instance, the row with the largest ``metric`` (p by default) over the J_F sweep."""

    def score(r) -> float:
        v = number(r, metric, -1.0)
        return v if np.isfinite(v) else -1.0  # not logged or NaN: never the best

    best: dict[tuple, dict] = {}
    for r in rows:
        key = tuple(r.get(k) for k in instance_keys)
        if key not in best or score(r) > score(best[key]):
            best[key] = r
    return list(best.values())


def jf_curves(rows) -> list[dict]:
    """Fig. 14: per J_F (ascending), p's max, median and 35–65 % over embeddings, with and without
    chain-break repair, and for the embedding with the largest p its unrepaired p, chain-break
    fraction and intact fraction."""
    by_jf: dict[float, list[dict]] = {}
    for r in rows:
        by_jf.setdefault(-number(r, "embedding.chain_strength"), []).append(r)
    table = []
    for j in sorted(by_jf):
        sel = by_jf[j]
        ps = [number(r, "success_probability", 0.0) for r in sel]
        rep, unr = stats(ps), stats([number(r, UNREPAIRED) for r in sel])
        top = sel[int(np.argmax(ps))]
        table.append(
            {
                "j_f": j,
                "runs": len(sel),
                "p_max": rep["max"],
                "p_median": rep["median"],
                "p_p35": rep["p35"],
                "p_p65": rep["p65"],
                "p_unrepaired_max": unr["max"],
                "p_unrepaired_median": unr["median"],
                "p_unrepaired_p35": unr["p35"],
                "p_unrepaired_p65": unr["p65"],
                "p_unrepaired_n": unr["n"],
                "p_unrepaired_of_p_max": number(top, UNREPAIRED),
                "chain_break_fraction_of_p_max": number(top, "chain_break_fraction"),
                "intact_fraction_of_p_max": number(top, "intact_fraction"),
                "chain_break_fraction_median": stats([number(r, "chain_break_fraction") for r in sel])["median"],
                "intact_fraction_median": stats([number(r, "intact_fraction") for r in sel])["median"],
            }
        )
    return table


@dataclass(frozen=True)
class JfOptima:
    """Fig. 14: the indices into :func:`jf_curves` of the best J_F by p's max (``k``) and median
    (``k_median``), and without repair (``k_unrepaired``, ``k_unrepaired_median``; None where no
    run logged it); ``metrics`` says where they lie."""

    k: int
    k_median: int
    k_unrepaired: int | None
    k_unrepaired_median: int | None
    metrics: dict[str, float]


def jf_optima(table: list[dict]) -> JfOptima:
    jfs = [e["j_f"] for e in table]
    ps, med = [e["p_max"] for e in table], [e["p_median"] for e in table]
    k, km = int(np.argmax(ps)), int(np.argmax(med))
    metrics = {
        "jf_opt": jfs[k],
        "p_at_jf_opt": ps[k],
        "jf_opt_interior": float(0 < k < len(jfs) - 1),
        "jf_opt_median": jfs[km],
        "p_at_jf_opt_median": med[km],
        "jf_opt_median_interior": float(0 < km < len(jfs) - 1),
    }
    ku, kum = argmax([e["p_unrepaired_max"] for e in table]), argmax([e["p_unrepaired_median"] for e in table])
    if ku is not None:
        metrics.update(
            {
                "jf_opt_unrepaired": jfs[ku],
                "p_at_jf_opt_unrepaired": table[ku]["p_unrepaired_max"],
                "jf_opt_unrepaired_interior": float(0 < ku < len(jfs) - 1),
                "p_unrepaired_at_jf_opt": table[k]["p_unrepaired_of_p_max"],
                "jf_opt_unrepaired_median": jfs[kum],
                "p_at_jf_opt_unrepaired_median": table[kum]["p_unrepaired_median"],
                "jf_opt_unrepaired_median_interior": float(0 < kum < len(jfs) - 1),
            }
        )
    return JfOptima(k, km, ku, kum, metrics)


def fixed_jf(rows, strength: float) -> list[dict]:
    """Fig. 15: the runs at the study's fixed J_F, ``-strength`` in absolute units."""
    return [
        r
        for r in rows
        if r.get("embedding.chain_strength_mode") == "absolute" and number(r, "embedding.chain_strength") == strength
    ]


def t99_medians(best, fixed) -> dict[str, float]:
    """Fig. 15: the median T99 at each instance's best J_F and at the fixed one."""
    med_best = float(np.nanmedian([number(r, "t99_us") for r in best])) if best else np.nan
    med_fixed = float(np.nanmedian([number(r, "t99_us") for r in fixed])) if fixed else np.nan
    return {"t99_us_median_optimal_jf": med_best, "t99_us_median_fixed_jf": med_fixed}


def success_points(rows) -> list[dict]:
    """Fig. 16: one row per instance, its best run by p and its best by unrepaired p: C_max, J_F
    and p of each."""
    best_u = {tuple(r.get(k) for k in INSTANCE): r for r in best_per_instance(rows, metric=UNREPAIRED)}
    table = []
    for r in best_per_instance(rows):
        u = best_u[tuple(r.get(k) for k in INSTANCE)]
        table.append(
            {
                "instance_fingerprint": r.get("instance_fingerprint"),
                "delay_step": r.get("discretization.delay_step"),
                "num_flights": number(r, "num_flights"),
                "c_max": number(r, "c_max"),
                "j_f": -number(r, "embedding.chain_strength"),
                "p": number(r, "success_probability"),
                "p_unrepaired_same_run": number(r, UNREPAIRED),
                "c_max_unrepaired": number(u, "c_max"),
                "j_f_unrepaired": -number(u, "embedding.chain_strength"),
                "p_unrepaired": number(u, UNREPAIRED),
            }
        )
    return table


def success_medians(x, y, stem: str, limit: float) -> dict[str, float]:
    """Fig. 16: the median p of the points with C_max below half the precision limit and of those
    within 80 % of it."""
    below, near = y[x < limit / 2], y[x >= 0.8 * limit]
    below, near = below[np.isfinite(below)], near[np.isfinite(near)]
    return {
        f"{stem}_median_below_half_limit": float(np.median(below)) if len(below) else np.nan,
        f"{stem}_median_near_limit": float(np.median(near)) if len(near) else np.nan,
    }


def embedding_table(rows, ref: dict) -> tuple[list[dict], list[list]]:
    """Tables I–II: per row of the study's table, our run at that Δ_d with the nearest logical
    qubit count; the comparison rows and the cells drawn ("study / ours")."""
    comparison, cells = [], []
    for step, nf, nc, lq, pq in zip(
        ref["delta_d"], ref["N_f"], ref["N_c"], ref["logical_qubits"], ref["avg_physical_qubits"]
    ):
        sel = [r for r in rows if int(number(r, "discretization.delay_step")) == step]
        ours = min(sel, key=lambda r: abs(number(r, "logical_qubits") - lq), default=None)
        if ours is None:
            continue
        phys = number(ours, "physical_qubits_mean", number(ours, "physical_qubits"))
        comparison.append(
            {
                "delta_d": step,
                "N_f_study": nf,
                "N_c_study": nc,
                "logical_qubits_study": lq,
                "avg_physical_qubits_study": pq,
                "N_f_ours": number(ours, "num_flights"),
                "N_c_ours": number(ours, "num_conflicts"),
                "logical_qubits_ours": number(ours, "logical_qubits"),
                "avg_physical_qubits_ours": phys,
                "relative_error": (phys - pq) / pq,
            }
        )
        cells.append(
            [
                step,
                f"{nf} / {int(number(ours, 'num_flights'))}",
                f"{nc} / {int(number(ours, 'num_conflicts'))}",
                f"{lq} / {int(number(ours, 'logical_qubits'))}",
                f"{pq} / {phys:.0f}",
            ]
        )
    return comparison, cells
