"""The anneal-schedule figures: pauses against the unpaused anneal, and reverse anneals
from a greedy and an SA state, each device's A = B crossing and freeze-out marked."""

from __future__ import annotations

import numpy as np

from atmexp.metrics.tables import schedules as tables
from atmexp.metrics.tables.rows import number
from atmexp.plots.aggregate import FIGURES, FigureResult

MARKERS = ("o", "s", "^", "D", "v", "P")


def _ratio_axis(ax) -> None:
    """A log axis of ratios, ticks at powers of 2 written as plain numbers."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_yscale("log")
    ax.yaxis.set_major_locator(LogLocator(base=2))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())


def _mark_landmarks(ax, dev: str) -> None:
    """Dotted lines at the device's A = B crossing and its freeze-out (A/B = 0.01)."""
    marks = tables.landmarks(dev.split(" ")[0])
    for key, label, ls in (("s_cross", "A = B", ":"), ("s_freeze", "A/B = 0.01", "-.")):
        if np.isfinite(marks[key]):
            ax.axvline(marks[key], color="0.5", ls=ls, lw=0.8, label=label)


@FIGURES.register("pause_sweep")
def pause_sweep(rows, *, study, options, fetch, out) -> FigureResult:
    """Per device (rows of panels) and J_F: against s_p, one line per pause length t_p, the median
    over instances of p / p₀ and of T99 / T99₀ (p₀, T99₀: the same instance's unpaused anneal,
    t_p = 0, through the same A(s), B(s)) with 35–65 % bands; the unpaused anneal is the line at 1.
    Tables ``pause_table`` (every point) and ``pause_best`` (the best pause per device and J_F)."""
    from atmexp.plots.canvas import plt, save

    table = tables.pause_table(rows)
    best = tables.pause_best(table)
    devs = tables.devices(rows)
    jfs = sorted({e["chain_strength"] for e in table})
    panels = [(jf, metric) for metric in ("p", "t99") for jf in jfs]
    fig, axes = plt.subplots(
        max(len(devs), 1),
        max(len(panels), 1),
        figsize=(3.4 * max(len(panels), 1), 3.0 * max(len(devs), 1)),
        squeeze=False,
    )
    for row_axes, dev in zip(axes, devs):
        base = {e["chain_strength"]: e for e in best if e["device"] == dev}
        for ax, (jf, metric) in zip(row_axes, panels):
            sel = [e for e in table if e["device"] == dev and e["chain_strength"] == jf and e["t_p"] > 0]
            for k, t_p in enumerate(sorted({e["t_p"] for e in sel})):
                line = sorted((e for e in sel if e["t_p"] == t_p), key=lambda e: e["s_p"])
                x = np.array([e["s_p"] for e in line])
                med = np.array([e[f"{metric}_vs_unpaused_median"] for e in line])
                lo = np.array([e[f"{metric}_vs_unpaused_p35"] for e in line])
                hi = np.array([e[f"{metric}_vs_unpaused_p65"] for e in line])
                ax.plot(
                    x, med, marker=MARKERS[k % len(MARKERS)], color=f"C{k}", ms=3, lw=1, label=f"$t_p$ = {t_p:g} µs"
                )
                ax.fill_between(x, lo, hi, color=f"C{k}", alpha=0.15, lw=0)
            ax.axhline(1.0, color="k", lw=0.8, label="unpaused")
            _mark_landmarks(ax, dev)
            _ratio_axis(ax)
            b = base.get(jf, {})
            if metric == "p":
                title = f"p / p₀, $J_F$ = −{jf:g} (p₀ median {b.get('unpaused_p_median', np.nan):.3g})"
            else:
                title = f"T99 / T99₀, $J_F$ = −{jf:g} (T99₀ median {b.get('unpaused_t99_us_median', np.nan):.3g} µs)"
            ax.set_title(f"{dev}\n{title}", fontsize=7)
            ax.set_xlabel("$s_p$", fontsize=8)
            ax.tick_params(labelsize=7)
        row_axes[0].legend(fontsize=6)
    fig.suptitle(
        "Pauses against the unpaused anneal, per instance (medians over instances, 35–65 % bands)", fontsize=10
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return FigureResult(
        save(fig, out), metrics=tables.pause_metrics(best), tables={"pause_table": table, "pause_best": best}
    )


@FIGURES.register("reverse_anneal")
def reverse_anneal(rows, *, study, options, fetch, out) -> FigureResult:
    """Per device (rows of panels) and instance (columns, by N_f): p against s*, one line per
    initial-state source with the bootstrap interval, the legend giving each start's energy above
    the optimum (ΔE = 0: the anneal starts in the optimum). Tables ``reverse_table`` (p per s*
    per device, source and instance) and ``reverse_summary`` (medians by source and start)."""
    from atmexp.plots.canvas import plt, save

    table = tables.reverse_table(rows)
    summary = tables.reverse_summary(table)
    devs = tables.devices(rows)
    insts = sorted({(e["num_flights"], e["instance"]) for e in table})
    fig, axes = plt.subplots(
        max(len(devs), 1),
        max(len(insts), 1),
        figsize=(3.2 * max(len(insts), 1), 3.0 * max(len(devs), 1)),
        squeeze=False,
        sharey=True,
    )
    sources = sorted({str(r.get("schedule.initial_state")) for r in rows})
    for row_axes, dev in zip(axes, devs):
        for ax, (n_f, inst) in zip(row_axes, insts):
            for k, source in enumerate(sources):
                sel = sorted(
                    (
                        r
                        for r in rows
                        if tables.device(r) == dev
                        and tables.instance(r) == inst
                        and str(r.get("schedule.initial_state")) == source
                    ),
                    key=lambda r: number(r, "schedule.s_star"),
                )
                if not sel:
                    continue
                x = np.array([number(r, "schedule.s_star") for r in sel])
                p = np.array([number(r, "success_probability") for r in sel])
                lo = np.array([number(r, "success_probability_ci_low", np.nan) for r in sel])
                hi = np.array([number(r, "success_probability_ci_high", np.nan) for r in sel])
                gap = next(
                    (
                        e["initial_gap"]
                        for e in table
                        if e["device"] == dev and e["instance"] == inst and e["initial_state"] == source
                    ),
                    np.nan,
                )
                yerr = np.vstack([np.clip(p - lo, 0, None), np.clip(hi - p, 0, None)])
                ax.errorbar(
                    x,
                    p,
                    yerr=np.nan_to_num(yerr),
                    marker=MARKERS[k % len(MARKERS)],
                    color=f"C{k}",
                    ms=3,
                    lw=1,
                    capsize=2,
                    label=f"from {source} (ΔE = {gap:.3g})",
                )
            _mark_landmarks(ax, dev)
            index = next((e["instance_index"] for e in table if e["instance"] == inst), "?")
            ax.set_title(f"{dev}\ncomponent {index}, $N_f$ = {n_f:g}", fontsize=7)
            ax.set_xlabel("$s^*$", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.legend(fontsize=5)
        row_axes[0].set_ylabel("p (95 % bootstrap interval)", fontsize=8)
    fig.suptitle("Reverse annealing: p against the turning point s*, per initial state", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return FigureResult(
        save(fig, out),
        metrics=tables.reverse_metrics(summary),
        tables={"reverse_table": table, "reverse_summary": summary},
    )
