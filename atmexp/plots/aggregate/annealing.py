"""The annealing figures (the study's Section V): qubits, T99 against instance size, the J_F sweep,
success against C_max, and the embedding tables beside the study's."""

from __future__ import annotations

import numpy as np

from atmexp.metrics.tables import annealing as tables
from atmexp.metrics.tables.rows import number, split, steps
from atmexp.plots.aggregate import FIGURES, FigureResult

X_LABELS = {"num_flights": "$N_f$", "num_conflicts": "$N_c$"}


@FIGURES.register("fig12_physical_vs_logical")
def fig12_physical_vs_logical(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    fig, ax = plt.subplots(figsize=(6, 4))
    for step in steps(rows):
        sel = [
            r for r in rows if int(number(r, "discretization.delay_step")) == step and number(r, "embedded", 1.0) > 0
        ]
        ax.scatter(
            [number(r, "logical_qubits") for r in sel],
            [number(r, "physical_qubits") for r in sel],
            s=12,
            label=f"$Δ_d$={step}",
        )
    ax.set(xlabel="logical qubits", ylabel="physical qubits", title="Physical vs logical qubits (Fig. 12)")
    ax.legend(fontsize=8)
    return FigureResult(save(fig, out), metrics=tables.physical_per_logical(rows))


@FIGURES.register("fig13_t99")
def fig13_t99(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    styles = {"chimera_c12": "-", "chimera_c16": "--"}
    for x_key, ax in zip(("num_flights", "num_conflicts"), axes):
        for (series, step), sel in split(rows, "embedding.target", "discretization.delay_step"):
            b = tables.t99_bands(sel, x_key)
            ax.errorbar(
                b.x,
                b.median,
                yerr=[b.median - b.p35, b.p65 - b.median],
                fmt="o" + styles.get(series, "-"),
                capsize=2,
                label=f"{series}, $Δ_d$={step}",
            )
        ax.set_yscale("log")
        ax.set_xlabel(X_LABELS[x_key])
    axes[0].set_ylabel("median $T_{99}$ [µs] (35–65 % bars)")
    axes[1].legend(fontsize=7)
    fig.suptitle("$T_{99}$ vs instance size (Fig. 13; emulator, $J_F$ = −1 absolute)")
    return FigureResult(
        save(fig, out), metrics={"t99_us_median": float(np.nanmedian([number(r, "t99_us") for r in rows]))}
    )


@FIGURES.register("fig14_jf_sweep")
def fig14_jf_sweep(rows, *, study, options, fetch, out) -> FigureResult:
    """The study's curve (max p over embeddings per J_F) and the median over embeddings with its
    35-65 % band: the maximum is one lucky embedding, the median is what a user should expect.
    Beside each, dashed, the same statistic of p without chain-break repair
    (``success_probability_unrepaired``: reads with every chain intact that are optimal), where the
    runs logged it. Table ``fig14_curves``: per J_F both curves, and for the embedding with the
    largest p its unrepaired p, chain-break fraction and intact fraction."""
    from atmexp.plots.canvas import plt, save

    table = tables.jf_curves(rows)
    best = tables.jf_optima(table)
    col = lambda key: [e[key] for e in table]  # noqa: E731
    jfs, ps, med = col("j_f"), col("p_max"), col("p_median")
    k, km, ku = best.k, best.k_median, best.k_unrepaired
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.plot(jfs, ps, "o-", color="C0", label="max over embeddings (the study's)")
    ax.plot(jfs, med, "s-", color="C2", label="median over embeddings")
    ax.fill_between(jfs, col("p_p35"), col("p_p65"), color="C2", alpha=0.2, label="35-65 %")
    if ku is not None:
        ax.plot(jfs, col("p_unrepaired_max"), "o--", color="C0", mfc="none", label="max, unrepaired (chains intact)")
        ax.plot(jfs, col("p_unrepaired_median"), "s--", color="C2", mfc="none", label="median, unrepaired")
        ax.fill_between(jfs, col("p_unrepaired_p35"), col("p_unrepaired_p65"), color="C2", alpha=0.08, hatch="//", lw=0)
        ax.plot(
            [jfs[ku]],
            [table[ku]["p_unrepaired_max"]],
            "o",
            color="red",
            mfc="none",
            markersize=9,
            label=f"unrepaired $J_F^{{opt}}$ = {jfs[ku]:g}",
        )
    ax.plot([jfs[k]], [ps[k]], "o", color="red", markersize=9, label=f"$J_F^{{opt}}$ = {jfs[k]:g}")
    ax.plot([jfs[km]], [med[km]], "s", color="red", markersize=8, label=f"median's $J_F^{{opt}}$ = {jfs[km]:g}")
    ax.set(
        xlabel="$J_F$ [units of the largest embedded |coefficient|]",
        ylabel="success probability",
        title="Success probability vs $J_F$ (Fig. 14); dashed: unrepaired",
    )
    ax.legend(fontsize=7)
    return FigureResult(save(fig, out), metrics=best.metrics, tables={"fig14_curves": table})


@FIGURES.register("fig15_t99_optimal_jf")
def fig15_t99_optimal_jf(rows, *, study, options, fetch, out) -> FigureResult:
    """Optimal J_F: per instance, the run with the largest p over every J_F tried (both units), so
    never worse than the fixed one. Fixed: the study's J_F = -1 in absolute units
    (``options.fixed_chain_strength``). T99 at the best J_F is that run's own T99 (same reads and
    anneal time)."""
    from atmexp.plots.canvas import plt, save

    fixed = tables.fixed_jf(rows, float(options.get("fixed_chain_strength", 1.0)))
    best = tables.best_per_instance(rows)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    colours = {s: f"C{k}" for k, s in enumerate(sorted({number(r, "discretization.delay_step") for r in rows}))}
    for label, sel, style, face in (("optimal $J_F$", best, "o-", None), ("$J_F$ = −1 absolute", fixed, "s--", "none")):
        for x_key, ax in zip(("num_flights", "num_conflicts"), axes):
            for (step,), part in split(sel, "discretization.delay_step"):
                b = tables.t99_bands(part, x_key)
                ax.errorbar(
                    list(b.x),
                    b.median,
                    yerr=[b.median - b.p35, b.p65 - b.median],
                    fmt=style,
                    color=colours.get(float(step)),
                    mfc=face,
                    capsize=2,
                    label=f"{label}, $Δ_d$={step}",
                )
            ax.set_yscale("log")
            ax.set_xlabel(X_LABELS[x_key])
    axes[0].set_ylabel("median $T_{99}$ [µs]")
    axes[1].legend(fontsize=6)
    fig.suptitle("$T_{99}$ with optimal vs fixed $J_F$ (Fig. 15)")
    return FigureResult(save(fig, out), metrics=tables.t99_medians(best, fixed))


@FIGURES.register("fig16_success_vs_cmax")
def fig16_success_vs_cmax(rows, *, study, options, fetch, out) -> FigureResult:
    """Per instance, the largest p over J_F against that run's C_max; hollow, the largest p without
    chain-break repair (``success_probability_unrepaired``) over J_F against its run's C_max, where
    the runs logged it. Table ``fig16_points``: one row per instance with both."""
    from atmexp.plots.canvas import plt, save

    table = tables.success_points(rows)
    limit = float(options.get("precision_limit", study["annealing_setup"]["precision_limit_c_max"]))
    col = lambda key: np.array([e[key] for e in table])  # noqa: E731
    x, y, xu, yu = col("c_max"), col("p"), col("c_max_unrepaired"), col("p_unrepaired")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter(x, y, s=14, label="p after chain-break repair")
    if np.any(np.isfinite(yu)):
        ax.scatter(xu, yu, s=18, facecolors="none", edgecolors="C3", label="p unrepaired (chains intact)")
    ax.axvline(limit, color="0.5", ls="--", label=f"precision limit ≈ {limit:g} (study)")
    ax.set(
        xlabel="$C_{max}$ (embedded Ising)",
        ylabel="max success probability over $J_F$",
        title="Success probability vs $C_{max}$ (Fig. 16)",
    )
    ax.legend(fontsize=8)
    metrics = tables.success_medians(x, y, "p", limit)
    if np.any(np.isfinite(yu)):
        metrics.update(tables.success_medians(xu, yu, "p_unrepaired", limit))
    return FigureResult(save(fig, out), metrics=metrics, tables={"fig16_points": table})


def _embedding_table(rows, study, key, title, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    comparison, cells = tables.embedding_table(rows, study["embedding_tables"][key])
    fig, ax = plt.subplots(figsize=(7, 2.6))
    ax.axis("off")
    ax.table(cellText=cells, colLabels=["$Δ_d$", "$N_f$ study/ours", "$N_c$", "logical", "avg physical"], loc="center")
    ax.set_title(title)
    return FigureResult(save(fig, out), comparison)


@FIGURES.register("table1_dw2x")
def table1_dw2x(rows, *, study, options, fetch, out) -> FigureResult:
    return _embedding_table(
        rows, study, "dw2x_chimera_c12", "Table I: largest embeddable instances, D-Wave 2X (C12)", out
    )


@FIGURES.register("table2_dw2000q")
def table2_dw2000q(rows, *, study, options, fetch, out) -> FigureResult:
    return _embedding_table(
        rows, study, "dw2000q_chimera_c16", "Table II: largest embeddable instances, D-Wave 2000Q (C16)", out
    )
