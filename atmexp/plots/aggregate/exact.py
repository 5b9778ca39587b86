"""The exact-layer figures (the study's Section IV): the discretisation study (Figs. 8–10) on
proven optima, and the children's validity maps (Fig. 11)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from atmexp.metrics.tables import exact as tables
from atmexp.metrics.tables.rows import number
from atmexp.plots.aggregate import FIGURES, FigureResult

#: The Δ_d whose validity maps Fig. 11 draws, in the order its panels take them.
VALIDITY_STEPS = (3, 6, 9, 18, 1, 2)


def csv_rows(rows, fetch, name) -> list[dict]:
    """The rows of every child's CSV artifact ``name``."""
    out = []
    for row in rows:
        path = fetch(row["run_id"], name)
        if path is not None:
            with open(path) as fh:
                out.extend(csv.DictReader(fh))
    return out


@FIGURES.register("fig08_discretization")
def fig08_discretization(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    grid = tables.optimal(csv_rows(rows, fetch, "discretization_grid.csv"))
    d0 = tables.d0max(tables.optimal(csv_rows(rows, fetch, "d0max.csv")))
    fig, axes = plt.subplots(2, 1, figsize=(6.5, 8))
    for d_max, sel in tables.delay_by_step(grid).items():
        axes[0].plot([a for a, _ in sel], [b for _, b in sel], "o-", label=f"$d_{{max}}$={d_max}")
    axes[0].set(xlabel="$Δ_d$ [min]", ylabel="minimum total delay [min]", title="Fig. 8 (top): one I_18 instance")
    axes[0].legend(fontsize=7, ncol=2)
    if d0.counts:
        xs, ys = zip(*d0.counts)
        sc = axes[1].scatter(xs, ys, c=list(d0.counts.values()), cmap="viridis", s=40)
        fig.colorbar(sc, ax=axes[1], label="instances")
    axes[1].axhline(6, color="0.5", ls="--", lw=0.8, label="study: $d^0_{max}$ ≤ 6 but for one")
    axes[1].set(xlabel="$N_f$", ylabel="$d^0_{max}$ [min]", title="Fig. 8 (bottom): $d^0_{max}$ over I_18")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    return FigureResult(save(fig, out), d0.comparison, d0.metrics)


@FIGURES.register("fig09_10_exact_vs_icm")
def fig09_10_exact_vs_icm(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    table = csv_rows(rows, fetch, "i60.csv")
    ok = tables.optimal(table)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, x_key, label in ((axes[0], "delay_step", "$Δ_d$ [min]"), (axes[1], "flights", "$N_f$")):
        counts = tables.delay_counts(ok, x_key)
        if counts:
            xs, ys = zip(*counts)
            sc = ax.scatter(xs, ys, c=list(counts.values()), cmap="plasma", s=30)
            fig.colorbar(sc, ax=ax, label="instances")
        ax.set(xlabel=label, ylabel="optimal total delay [min]")
    axes[1].axvline(12.5, color="0.5", ls="--", lw=0.8, label="ICM's limit in the study (12 flights)")
    axes[1].set_xscale("log")
    axes[1].legend(fontsize=7)
    fig.suptitle("Figs. 9–10: exact optima on $I_{60}$ (the study's ICM stopped at 12 flights)")
    metrics, comparison = tables.i60_summary(table)
    return FigureResult(save(fig, out), comparison, metrics)


@FIGURES.register("fig11_validity_map")
def fig11_validity_map(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    maps = []
    for row in rows:
        for step in VALIDITY_STEPS:
            path = fetch(row["run_id"], f"validity_map_dd{step}.json")
            if path is not None:
                maps.append((row, json.loads(Path(path).read_text())))
    n = min(len(maps), int(options.get("panels", 12)))
    cols = 4
    fig, axes = plt.subplots(
        max(1, (n + cols - 1) // cols), cols, figsize=(3.2 * cols, 3 * max(1, (n + cols - 1) // cols)), squeeze=False
    )
    for ax, (row, vm) in zip(axes.flat, maps[:n]):
        le, lc = vm["lambdas_encoding"], vm["lambdas_conflict"]
        ax.imshow(
            tables.validity_grid(vm),
            origin="lower",
            extent=(lc[0], lc[-1], le[0], le[-1]),
            aspect="auto",
            cmap="Greens",
            vmin=0,
            vmax=1,
        )
        ax.set_title(
            f"N_f={int(number(row, 'num_flights'))} N_c={int(number(row, 'num_conflicts'))} Δ_d={vm['delay_step']}",
            fontsize=8,
        )
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("Fig. 11: valid (green) penalty weights, x: $λ_{conflict}$, y: $λ_{encoding}$")
    fig.tight_layout()
    metrics, comparison = tables.validity_summary([m for _, m in maps])
    return FigureResult(save(fig, out), comparison, metrics)
