"""The numbers of the comparison figures beyond the study (encodings, models, solvers' TTS): per
series the median against N_f with its 35–65 % band, the per-encoding and per-model tables, and
TTS99's growth rate per flight.

>>> round(growth_fit([2, 4, 6, 8], [1.0, 4.0, 16.0, 64.0])["factor_per_flight"], 6)
2.0
"""

from __future__ import annotations

import numpy as np

from atmexp.metrics.aggregate import grouped
from atmexp.metrics.tables.rows import Bands, median, number, steps

#: Metrics of the samples, compared only over runs with a feasible optimum.
SAMPLED = ("success_probability", "t99_us")


def baseline_first(rows, key: str, baseline: str) -> list[str]:
    """The values of ``key`` in the rows, sorted, ``baseline`` first."""
    names = sorted({str(r.get(key)) for r in rows})
    return sorted(names, key=lambda n: (n != baseline, n))


def scored(rows) -> list[dict]:
    """Rows whose p is measured against a feasible optimum (an infeasible grid's exact QUBO minimum
    breaks a constraint, so reaching it is not a success worth comparing)."""
    return [
        r
        for r in rows
        if np.isfinite(number(r, "optimal_total_delay")) and np.isfinite(number(r, "success_probability"))
    ]


def bands_vs_flights(rows, key: str, names: list[str], metric: str) -> list[tuple[int, str, Bands]]:
    """Per value of ``key`` in ``names`` (with its index there), the median of ``metric`` against
    N_f with its 35–65 % band (p and T99 only over rows with a feasible optimum); values without
    a finite median are left out."""
    out = []
    for k, name in enumerate(names):
        sel = [r for r in rows if r.get(key) == name]
        if metric in SAMPLED:
            sel = scored(sel)
        g = [e for e in grouped(sel, by=["num_flights"], metrics=[metric]) if np.isfinite(e[f"{metric}_median"])]
        if g:
            out.append(
                (
                    k,
                    name,
                    Bands(
                        np.array([float(e["num_flights"]) for e in g]),
                        np.array([e[f"{metric}_median"] for e in g]),
                        np.array([e[f"{metric}_p35"] for e in g]),
                        np.array([e[f"{metric}_p65"] for e in g]),
                    ),
                )
            )
    return out


def encodings_table(rows, *, targets, baseline, large: int) -> list[dict]:
    """Per (Δ_d, encoding): medians over the instances, p and T99 over those with a feasible
    optimum, the same for instances of at least ``large`` flights (``*_large``), and the
    physical-qubit ratio to the baseline encoding on the instances both embedded on the first
    target."""
    keys = ["logical_qubits", "ancilla_qubits", "logical_couplers", "c_max_logical"]
    for t in targets:
        keys += [f"physical_qubits_{t}", f"max_chain_length_{t}", f"c_max_{t}"]
    first = f"physical_qubits_{targets[0]}"
    base = {
        (r.get("instance_fingerprint"), r.get("discretization.delay_step")): r
        for r in rows
        if r.get("encoding.name") == baseline
    }
    order = baseline_first(rows, "encoding.name", baseline)
    out = []
    for step in steps(rows):
        for enc in order:
            sel = [
                r for r in rows if int(number(r, "discretization.delay_step")) == step and r.get("encoding.name") == enc
            ]
            if not sel:
                continue
            ok = scored(sel)
            big = [r for r in sel if number(r, "num_flights") >= large]
            entry = {
                "delay_step": step,
                "encoding": enc,
                "instances": len(sel),
                "instances_large": len(big),
                "p_measured": len(ok),
                "p_positive": sum(number(r, "success_probability") > 0 for r in ok),
            }
            for t in targets:
                entry[f"embedded_{t}"] = sum(number(r, f"embedded_{t}", 0.0) > 0 for r in sel)
            for k in keys:
                entry[f"{k}_median"] = median(sel, k)
            for k in SAMPLED:
                entry[f"{k}_median"] = median(ok, k)
            entry[f"{first}_median_large"] = median(big, first)
            for k in SAMPLED:
                entry[f"{k}_median_large"] = median(scored(big), k)
            ratios = []
            for r in sel:
                b = base.get((r.get("instance_fingerprint"), r.get("discretization.delay_step")), {})
                x, y = number(r, first), number(b, first)
                if np.isfinite(x) and np.isfinite(y) and y > 0:
                    ratios.append(x / y)
            entry[f"{first}_vs_{baseline}_median"] = float(np.median(ratios)) if ratios else np.nan
            out.append(entry)
    return out


def encodings_metrics(table: list[dict], *, targets) -> dict[str, float]:
    """The parent's metrics: each finite median of the drawn quantities per encoding and Δ_d."""
    metrics = {}
    for e in table:
        stem = f"{e['encoding']}_dd{e['delay_step']}"
        for k in ("logical_qubits", f"physical_qubits_{targets[0]}", f"c_max_{targets[0]}", "success_probability"):
            if np.isfinite(e[f"{k}_median"]):
                metrics[f"{stem}_{k}_median"] = e[f"{k}_median"]
    return metrics


def models_table(rows, *, targets, baseline: str) -> list[dict]:
    """Per model: how many instances have a feasible optimum (and how many of those the baseline
    model has none for), medians of the optimum, qubits, C_max and p, and the optimum's median
    ratio to the baseline's on the instances both solve."""
    keys = ["optimal_total_delay", "logical_qubits", "ancilla_qubits", "logical_couplers", "c_max_logical"]
    for t in targets:
        keys += [f"physical_qubits_{t}", f"c_max_{t}"]
    base = {r.get("instance_fingerprint"): r for r in rows if r.get("model.name") == baseline}
    out = []
    for name in baseline_first(rows, "model.name", baseline):
        sel = [r for r in rows if r.get("model.name") == name]
        feasible = [r for r in sel if np.isfinite(number(r, "optimal_total_delay"))]
        rescued = [
            r
            for r in feasible
            if not np.isfinite(number(base.get(r.get("instance_fingerprint"), {}), "optimal_total_delay"))
        ]
        ok = scored(sel)
        entry = {
            "model": name,
            "instances": len(sel),
            "feasible": len(feasible),
            f"feasible_not_{baseline}": len(rescued),
            "p_measured": len(ok),
            "p_positive": sum(number(r, "success_probability") > 0 for r in ok),
        }
        for t in targets:
            entry[f"embedded_{t}"] = sum(number(r, f"embedded_{t}", 0.0) > 0 for r in sel)
        for k in keys:
            entry[f"{k}_median"] = median(sel, k)
        entry["success_probability_median"] = median(ok, "success_probability")
        ratios = []
        for r in feasible:
            b = number(base.get(r.get("instance_fingerprint"), {}), "optimal_total_delay")
            if np.isfinite(b) and b > 0:
                ratios.append(number(r, "optimal_total_delay") / b)
        entry[f"optimal_total_delay_vs_{baseline}_median"] = float(np.median(ratios)) if ratios else np.nan
        entry["manoeuvres_median"] = median(feasible, "optimal_manoeuvres")
        out.append(entry)
    return out


def models_metrics(table: list[dict]) -> dict[str, float]:
    """The parent's metrics: feasible instances and each finite median of the optimum, logical
    qubits and p per model."""
    metrics = {}
    for e in table:
        metrics[f"{e['model']}_feasible"] = float(e["feasible"])
        for k in ("optimal_total_delay", "logical_qubits", "success_probability"):
            if np.isfinite(e[f"{k}_median"]):
                metrics[f"{e['model']}_{k}_median"] = e[f"{k}_median"]
    return metrics


#: tts_compare's series: (label, solver, metric, factor to seconds or sweeps).
TTS_SECONDS = (
    ("emulator, anneal basis", "qpu_emulator", "t99_us", 1e-6),
    ("emulator, wall clock", "qpu_emulator", "tts99_wall_s", 1.0),
    ("sa", "sa", "tts99_wall_s", 1.0),
    ("tabu", "tabu", "tts99_wall_s", 1.0),
    ("pt_icm", "pt_icm", "tts99_wall_s", 1.0),
)
TTS_SWEEPS = (
    ("emulator", "qpu_emulator", "tts99_sweeps", 1.0),
    ("sa", "sa", "tts99_sweeps", 1.0),
    ("pt_icm", "pt_icm", "tts99_sweeps", 1.0),
)


def growth_fit(n_f, tts) -> dict[str, float]:
    """Least-squares fit ln TTS = a + κ·N_f over the finite positive points: the growth rate κ
    (per flight), its standard error and the factor e^κ per added flight; NaN below 3 points."""
    x, y = np.asarray(n_f, float), np.asarray(tts, float)
    keep = np.isfinite(x) & np.isfinite(y) & (y > 0)
    x, y = x[keep], np.log(y[keep])
    if len(x) < 3 or np.ptp(x) == 0:
        return {"rate": np.nan, "rate_se": np.nan, "factor_per_flight": np.nan, "points": int(len(x))}
    A = np.vstack([np.ones_like(x), x]).T
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    dof = len(x) - 2
    sigma2 = float(np.sum((y - A @ coef) ** 2) / dof) if dof > 0 else np.nan
    se = float(np.sqrt(sigma2 * np.linalg.inv(A.T @ A)[1, 1])) if dof > 0 else np.nan
    return {"rate": float(coef[1]), "rate_se": se, "factor_per_flight": float(np.exp(coef[1])), "points": int(len(x))}


def tts_steps(rows) -> list[int]:
    """The Δ_d of the runs that logged one."""
    return sorted(
        {
            int(number(r, "discretization.delay_step"))
            for r in rows
            if np.isfinite(number(r, "discretization.delay_step"))
        }
    )


def tts_series(
    rows, *, label: str, solver: str, key: str, factor: float, unit: str, step: int
) -> tuple[Bands, dict, dict[str, float]] | None:
    """One series of :data:`TTS_SECONDS` or :data:`TTS_SWEEPS` at Δ_d = ``step``: its median TTS99
    per N_f with the 35–65 % band (in seconds or sweeps), its row of ``tts_table`` and its metrics
    for the parent; None without runs."""
    sel = [
        r
        for r in rows
        if r.get("solver.name") == solver
        and int(number(r, "discretization.delay_step", -1)) == step
        and np.isfinite(number(r, key))
    ]
    if not sel:
        return None
    g = grouped(sel, by=["num_flights"], metrics=[key, "success_probability"])
    bands = Bands(
        np.array([float(e["num_flights"]) for e in g]),
        np.array([e[f"{key}_median"] for e in g]) * factor,
        np.array([e[f"{key}_p35"] for e in g]) * factor,
        np.array([e[f"{key}_p65"] for e in g]) * factor,
    )
    fit = growth_fit(bands.x, bands.median)
    all_v = np.array([number(r, key) for r in sel]) * factor
    entry = {
        "series": label,
        "unit": unit,
        "delay_step": step,
        "runs": len(sel),
        "p_median": float(np.nanmedian([number(r, "success_probability") for r in sel])),
        "tts99_median": float(np.median(all_v)),
        "growth_rate_per_flight": fit["rate"],
        "growth_rate_se": fit["rate_se"],
        "factor_per_flight": fit["factor_per_flight"],
        "fit_points": fit["points"],
    }
    stem = f"{label.replace(', ', '_').replace(' ', '_')}_{unit}_d{step}"
    metrics = {f"{stem}_tts99_median": entry["tts99_median"]}
    if np.isfinite(fit["rate"]):
        metrics[f"{stem}_growth_rate"] = fit["rate"]
    return bands, entry, metrics
