"""The instance figures (the study's Section III): components, component sizes, degree and
treewidth fits against d_max, beside the study's numbers where it published any."""

from __future__ import annotations

import csv

import numpy as np

from atmexp.metrics.tables import instances as tables
from atmexp.metrics.tables.rows import suffixed
from atmexp.plots.aggregate import FIGURES, FigureResult


def components_tables(rows, fetch) -> list[dict]:
    """The children's ``components.csv`` rows, one per component."""
    table = []
    for row in rows:
        path = fetch(row["run_id"], "components.csv")
        if path is not None:
            with open(path) as fh:
                table.extend(csv.DictReader(fh))
    return table


@FIGURES.register("fig02_components")
def fig02_components(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import STUDY_STYLE, plt, save

    c = tables.component_counts(rows, study)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(list(c.components), list(c.components.values()), "o-", label="components (ours)")
    ax.plot(list(c.isolated), list(c.isolated.values()), "^-", label="isolated flights (ours)")
    ax.plot(
        list(c.study_components), list(c.study_components.values()), **{**STUDY_STYLE, "label": "components (study)"}
    )
    ax.plot(
        list(c.study_isolated),
        list(c.study_isolated.values()),
        **{**STUDY_STYLE, "marker": "x", "label": "isolated (study)"},
    )
    ax.set(xlabel="$d_{max}$ [min]", ylabel="count", title="Connected components vs $d_{max}$ (Fig. 2)")
    ax.legend(fontsize=8)
    return FigureResult(save(fig, out), c.comparison)


@FIGURES.register("fig03_size_histograms")
def fig03_size_histograms(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    h = tables.size_histograms(components_tables(rows, fetch))
    fig, ax = plt.subplots(figsize=(6, 4))
    for d, (counts, edges) in h.histograms.items():
        ax.step(edges[:-1], counts, where="post", label=f"$d_{{max}}$={d}")
    ax.set_xscale("log", base=2)
    ax.set(xlabel="component size [flights] (log2 bins)", ylabel="components", title="Component sizes (Fig. 3)")
    ax.legend(fontsize=7, ncol=2)
    return FigureResult(save(fig, out), h.comparison, h.metrics)


def _fit_vs_dmax(rows, stem, symbol, title, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    s = tables.fit_series(rows, stem)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(s.d_max, s.slope, yerr=s.stderr, fmt="o-", capsize=3)
    ax.set(xlabel="$d_{max}$ [min]", ylabel=symbol, title=title)
    return FigureResult(save(fig, out))


@FIGURES.register("fig04_degree")
def fig04_degree(rows, *, study, options, fetch, out) -> FigureResult:
    """The children's degree plots side by side (one per clustering rule or dataset)."""
    from atmexp.plots.canvas import plt, save

    images = [(r, fetch(r["run_id"], "figures/fig04_degree.png")) for r in rows]
    images = [(r, p) for r, p in images if p is not None]
    fig, axes = plt.subplots(1, max(len(images), 1), figsize=(6 * max(len(images), 1), 4.2), squeeze=False)
    for ax, (row, path) in zip(axes[0], images):
        ax.imshow(plt.imread(path))
        ax.set_title(f"dataset.cluster_rule = {row.get('dataset.cluster_rule', '?')}", fontsize=9)
    for ax in axes[0]:
        ax.axis("off")
    return FigureResult(save(fig, out), metrics=tables.degree_exponents(rows))


@FIGURES.register("fig05_degree_exponent")
def fig05_degree_exponent(rows, *, study, options, fetch, out) -> FigureResult:
    return _fit_vs_dmax(rows, "alpha", "α", "Degree-fit slope α vs $d_{max}$ (Fig. 5)", out)


@FIGURES.register("fig06_treewidth")
def fig06_treewidth(rows, *, study, options, fetch, out) -> FigureResult:
    from atmexp.plots.canvas import plt, save

    points = tables.treewidth_points(components_tables(rows, fetch))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for (d, (x, y, exact)), colour in zip(points.items(), plt.cm.viridis(np.linspace(0, 1, max(len(points), 1)))):
        ax.scatter(x[exact], y[exact], s=10, color=colour, label=f"$d_{{max}}$={d}")
        ax.scatter(x[~exact], y[~exact], s=14, facecolors="none", edgecolors=colour)
    ax.set(
        xlabel="component size [flights]", ylabel="treewidth (hollow: upper bound)", title="Treewidth vs size (Fig. 6)"
    )
    ax.legend(fontsize=7, ncol=2)
    return FigureResult(save(fig, out), metrics={f"gamma_dmax{d}": g for d, g in suffixed(rows, "gamma").items()})


@FIGURES.register("fig07_treewidth_slope")
def fig07_treewidth_slope(rows, *, study, options, fetch, out) -> FigureResult:
    return _fit_vs_dmax(rows, "gamma", "γ", "Treewidth–size slope γ vs $d_{max}$ (Fig. 7)", out)
