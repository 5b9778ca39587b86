"""The numbers of the anneal-schedule experiments: ``pause_sweep`` (p and T99 against
the pause point s_p per pause length t_p, each run compared with the same instance's unpaused
anneal, t_p = 0) and ``reverse_anneal`` (p against the turning point s* per initial-state source).

A device is the pair (annealing functions, hardware target) a run logged; an instance is its
``instance_fingerprint`` (else ``instance.index``). Pure functions of the FINISHED child rows.

>>> rows = [
...     {"solver.annealing_functions": "DW_2000Q_6", "embedding.target": "chimera_c16", "instance_fingerprint": "a",
...      "embedding.chain_strength": "0.5", "schedule.t_p": str(t), "schedule.s_p": "0.4",
...      "success_probability": p, "t99_us": t99, "schedule_duration_us": 20.0 + t}
...     for t, p, t99 in [(0, 0.2, 400.0), (10, 0.4, 300.0)]
... ]
>>> [(e["t_p"], e["p_vs_unpaused_median"], e["t99_vs_unpaused_median"]) for e in pause_table(rows)]
[(0.0, 1.0, 1.0), (10.0, 2.0, 0.75)]
"""

from __future__ import annotations

import numpy as np

from atmexp.metrics.tables.rows import median, number, stats
from atmexp.schedules.functions import annealing_functions

#: The A/B ratio below which the emulator's moves have all but stopped (docs/emulator.md).
FREEZE_RATIO = 0.01


def device(row) -> str:
    """The device a run emulated: its annealing functions and hardware target."""
    return f"{row.get('solver.annealing_functions', '?')} ({row.get('embedding.target', '?')})"


def instance(row) -> str:
    """The run's instance: its fingerprint, else its component index."""
    return str(row.get("instance_fingerprint") or row.get("instance.index"))


def devices(rows) -> list[str]:
    """The devices of the rows, in reverse order of name (the 2000Q before the Advantages)."""
    return sorted({device(r) for r in rows}, reverse=True)


def landmarks(name: str) -> dict[str, float]:
    """Where device ``name``'s A(s) = B(s) (``s_cross``) and where A/B falls below
    :data:`FREEZE_RATIO` (``s_freeze``); NaN for a name without published functions.

    >>> landmarks("DW_2000Q_6")["s_cross"] < landmarks("DW_2000Q_6")["s_freeze"]
    True
    """
    try:
        f = annealing_functions(name)
    except ValueError:
        return {"s_cross": np.nan, "s_freeze": np.nan}
    return {"s_cross": f.s_where_ratio(1.0), "s_freeze": f.s_where_ratio(FREEZE_RATIO)}


def _ratio(x: float, y: float) -> float:
    return x / y if np.isfinite(x) and np.isfinite(y) and y > 0 else np.nan


def _unpaused(rows) -> dict[tuple, dict[str, float]]:
    """Per (device, J_F, instance): p, its interval and T99 of the unpaused runs (t_p = 0; one
    schedule whatever s_p says, so their medians; the interval spans theirs)."""
    out: dict[tuple, list[dict]] = {}
    for r in rows:
        if number(r, "schedule.t_p") == 0:
            out.setdefault((device(r), number(r, "embedding.chain_strength"), instance(r)), []).append(r)
    return {
        k: {
            "p": median(v, "success_probability"),
            "ci_low": float(np.nanmin([number(r, "success_probability_ci_low") for r in v] + [np.inf])),
            "ci_high": float(np.nanmax([number(r, "success_probability_ci_high") for r in v] + [-np.inf])),
            "t99": median(v, "t99_us"),
        }
        for k, v in out.items()
    }


def pause_table(rows) -> list[dict]:
    """Per (device, J_F, t_p, s_p): the instances, median (35–65 %) p and T99 over them, and the
    medians over instances of p / p₀ and T99 / T99₀, p₀ and T99₀ the same instance's unpaused run
    on the same device at the same J_F; ``improved`` / ``worse``: instances whose p's interval lies
    wholly above / below the unpaused one's."""
    base = _unpaused(rows)
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        key = (device(r), number(r, "embedding.chain_strength"), number(r, "schedule.t_p"), number(r, "schedule.s_p"))
        groups.setdefault(key, []).append(r)
    out = []
    for (dev, jf, t_p, s_p), sel in sorted(groups.items()):
        p_ratio, t_ratio, improved, worse = [], [], 0, 0
        for r in sel:
            b = base.get((dev, jf, instance(r)))
            if b is None:
                continue
            p_ratio.append(_ratio(number(r, "success_probability"), b["p"]))
            t_ratio.append(_ratio(number(r, "t99_us"), b["t99"]))
            if t_p > 0:
                improved += number(r, "success_probability_ci_low") > b["ci_high"]
                worse += number(r, "success_probability_ci_high") < b["ci_low"]
        p, t99 = stats(number(r, "success_probability") for r in sel), stats(number(r, "t99_us") for r in sel)
        out.append(
            {
                "device": dev,
                "chain_strength": jf,
                "t_p": t_p,
                "s_p": s_p,
                "schedule_duration_us": median(sel, "schedule_duration_us"),
                "instances": len(sel),
                "p_median": p["median"],
                "p_p35": p["p35"],
                "p_p65": p["p65"],
                "t99_us_median": t99["median"],
                "p_vs_unpaused_median": stats(p_ratio)["median"],
                "p_vs_unpaused_p35": stats(p_ratio)["p35"],
                "p_vs_unpaused_p65": stats(p_ratio)["p65"],
                "t99_vs_unpaused_median": stats(t_ratio)["median"],
                "t99_vs_unpaused_p35": stats(t_ratio)["p35"],
                "t99_vs_unpaused_p65": stats(t_ratio)["p65"],
                "improved": int(improved),
                "worse": int(worse),
            }
        )
    return out


def pause_best(table: list[dict]) -> list[dict]:
    """Per (device, J_F): the unpaused median p and T99, and the pause (s_p, t_p) with the highest
    median p / p₀ and the one with the lowest median T99 / T99₀, with those ratios."""
    out = []
    keys = sorted({(e["device"], e["chain_strength"]) for e in table})
    for dev, jf in keys:
        sel = [e for e in table if e["device"] == dev and e["chain_strength"] == jf]
        base = [e for e in sel if e["t_p"] == 0]
        paused = [e for e in sel if e["t_p"] > 0]
        entry = {
            "device": dev,
            "chain_strength": jf,
            "unpaused_p_median": float(np.median([e["p_median"] for e in base])) if base else np.nan,
            "unpaused_t99_us_median": float(np.median([e["t99_us_median"] for e in base])) if base else np.nan,
        }
        by_p = [e for e in paused if np.isfinite(e["p_vs_unpaused_median"])]
        by_t = [e for e in paused if np.isfinite(e["t99_vs_unpaused_median"])]
        best_p = max(by_p, key=lambda e: e["p_vs_unpaused_median"]) if by_p else None
        best_t = min(by_t, key=lambda e: e["t99_vs_unpaused_median"]) if by_t else None
        for stem, e in (("best_p", best_p), ("best_t99", best_t)):
            entry[f"{stem}_s_p"] = e["s_p"] if e else np.nan
            entry[f"{stem}_t_p"] = e["t_p"] if e else np.nan
            entry[f"{stem}_p_vs_unpaused"] = e["p_vs_unpaused_median"] if e else np.nan
            entry[f"{stem}_t99_vs_unpaused"] = e["t99_vs_unpaused_median"] if e else np.nan
            entry[f"{stem}_improved"] = e["improved"] if e else 0
        entry["pauses_improving_any"] = sum(e["improved"] > 0 for e in paused)
        entry["pauses"] = len(paused)
        out.append(entry)
    return out


def _stem(dev: str) -> str:
    return dev.split(" ")[0].replace(".", "_")


def pause_metrics(best: list[dict]) -> dict[str, float]:
    """The parent's metrics: per device and J_F, the unpaused median p and the best pause's median
    p / p₀ and T99 / T99₀."""
    metrics = {}
    for e in best:
        stem = f"{_stem(e['device'])}_jf{e['chain_strength']:g}"
        for k in ("unpaused_p_median", "best_p_p_vs_unpaused", "best_t99_t99_vs_unpaused"):
            if np.isfinite(e[k]):
                metrics[f"{stem}_{k}"] = float(e[k])
    return metrics


def reverse_table(rows) -> list[dict]:
    """Per (device, initial-state source, instance): N_f, the initial state's energy above the
    optimum (``initial_gap``; 0: the anneal starts in the optimum), p at each s* (``p_s<s*>``),
    and the s* with the highest p."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((device(r), str(r.get("schedule.initial_state")), instance(r)), []).append(r)
    s_values = sorted({number(r, "schedule.s_star") for r in rows})
    out = []
    for (dev, source, inst), sel in sorted(
        groups.items(), key=lambda kv: (kv[0][0], kv[0][1], median(kv[1], "num_flights"))
    ):
        gap = median(sel, "initial_state_energy") - median(sel, "reference_energy")
        gap = 0.0 if np.isfinite(gap) and abs(gap) < 1e-9 else gap
        entry = {
            "device": dev,
            "initial_state": source,
            "instance": inst,
            "instance_index": sel[0].get("instance.index"),
            "num_flights": median(sel, "num_flights"),
            "initial_gap": gap,
            "start_optimal": bool(np.isfinite(gap) and gap == 0.0),
        }
        by_s = {number(r, "schedule.s_star"): number(r, "success_probability") for r in sel}
        for s in s_values:
            entry[f"p_s{s:g}"] = by_s.get(s, np.nan)
        finite = {s: p for s, p in by_s.items() if np.isfinite(p)}
        best = max(finite, key=lambda s: (finite[s], -s)) if finite else np.nan
        entry["best_s_star"] = best
        entry["best_p"] = finite.get(best, np.nan)
        out.append(entry)
    return out


def reverse_summary(table: list[dict]) -> list[dict]:
    """Per (device, source, whether the start is the optimum): the instances and the median p at
    each s* over them."""
    s_cols = [k for k in (table[0] if table else {}) if k.startswith("p_s")]
    groups: dict[tuple, list[dict]] = {}
    for e in table:
        groups.setdefault((e["device"], e["initial_state"], e["start_optimal"]), []).append(e)
    out = []
    for (dev, source, optimal), sel in sorted(groups.items()):
        entry = {"device": dev, "initial_state": source, "start_optimal": optimal, "instances": len(sel)}
        for k in s_cols:
            entry[k] = median(sel, k)
        out.append(entry)
    return out


def reverse_metrics(summary: list[dict]) -> dict[str, float]:
    """The parent's metrics: per device, source and start, the median p at each s*."""
    metrics = {}
    for e in summary:
        stem = f"{_stem(e['device'])}_{e['initial_state']}_{'optimal' if e['start_optimal'] else 'excited'}_start"
        for k, v in e.items():
            if k.startswith("p_s") and np.isfinite(v):
                metrics[f"{stem}_{k}"] = float(v)
    return metrics
