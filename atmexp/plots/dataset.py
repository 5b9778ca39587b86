"""The study's Figs. 1–7 (Section III, the instances) as PNGs, drawn with matplotlib's Agg backend.

Each function takes plain arrays/records and a path, writes the PNG atomically and returns the
path. Where the study published a number (components and isolated flights per d_max), it is drawn
beside ours.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from atmexp.instances.stats import Fit, degree_histogram
from atmexp.plots.canvas import STUDY_STYLE, plt, save


def fig1_map(
    lat: np.ndarray,
    lon: np.ndarray,
    flight: np.ndarray,
    pair: tuple[int, int] | None,
    pair_points: Mapping[int, np.ndarray] | None,
    path: Path,
    *,
    title: str,
) -> Path:
    """All routes, thin; one conflicting pair highlighted with its conflicting points."""
    fig, ax = plt.subplots(figsize=(9, 5))
    bounds = np.r_[0, np.flatnonzero(np.diff(flight)) + 1, len(flight)]
    for a, b in zip(bounds[:-1], bounds[1:]):
        ax.plot(lon[a:b], lat[a:b], color="tab:blue", lw=0.3, alpha=0.25)
    if pair is not None:
        for f, colour in zip(pair, ("tab:red", "tab:orange")):
            sel = flight == f
            ax.plot(lon[sel], lat[sel], color=colour, lw=2.2, label=f"flight {f}", zorder=4)
            if pair_points and f in pair_points:
                idx = pair_points[f]
                ax.scatter(
                    lon[sel][idx],
                    lat[sel][idx],
                    color="k",
                    s=1.5,
                    zorder=5,
                    label="conflicting points" if f == pair[0] else None,
                )
        ax.legend(loc="lower left", fontsize=8)
    ax.set_xlabel("longitude [°]")
    ax.set_ylabel("latitude [°]")
    ax.set_title(title)
    ax.set_aspect(1.3)
    return save(fig, path)


def fig2_components(
    dmax: Sequence[int],
    components: Sequence[int],
    isolated: Sequence[int],
    path: Path,
    *,
    study: Mapping[str, Sequence[int]] | None = None,
) -> Path:
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(dmax, components, "o-", label="components (non-isolated)")
    ax.plot(dmax, isolated, "^-", label="isolated flights")
    ax.plot(dmax, np.add(components, isolated), "v-", label="components incl. isolated")
    if study:
        ax.plot(study["d_max"], study["components"], **{**STUDY_STYLE, "label": "study: components"})
        ax.plot(study["d_max"], study["isolated"], **{**STUDY_STYLE, "marker": "x", "label": "study: isolated"})
    ax.set_xlabel("$d_{max}$ [min]")
    ax.set_ylabel("count")
    ax.legend(fontsize=8)
    ax.set_title("Connected components vs $d_{max}$ (Fig. 2)")
    return save(fig, path)


def fig3_size_histograms(sizes_by_dmax: Mapping[int, np.ndarray], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6, 4))
    largest = max((int(s.max()) for s in sizes_by_dmax.values() if len(s)), default=2)
    bins = 2.0 ** np.arange(0, int(np.ceil(np.log2(max(largest, 2)))) + 2)
    for d, sizes in sorted(sizes_by_dmax.items()):
        counts, edges = np.histogram(sizes, bins=bins)
        ax.step(edges[:-1], counts, where="post", label=f"$d_{{max}}$={d}")
    ax.set_xscale("log", base=2)
    ax.set_yscale("symlog", linthresh=1)
    ax.set_xlabel("component size [flights] (log2 bins)")
    ax.set_ylabel("components")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Component sizes (Fig. 3)")
    return save(fig, path)


def fig4_degree(degrees: np.ndarray, fit: Fit, path: Path, *, max_delay: int) -> Path:
    centres, density = degree_histogram(degrees)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.semilogy(centres, density, "o", label="degree density (bins of 5)")
    if np.isfinite(fit.slope):
        xs = np.linspace(centres.min(), centres.max(), 50)
        ax.semilogy(
            xs, 10 ** (fit.intercept + fit.slope * xs), "-", label=f"fit: α = {fit.slope:.4f} ± {fit.stderr:.4f}"
        )
    ax.set_xlabel("degree")
    ax.set_ylabel("density")
    ax.legend(fontsize=8)
    ax.set_title(f"Degree distribution at $d_{{max}}$ = {max_delay} (Fig. 4)")
    return save(fig, path)


def fit_vs_dmax(dmax: Sequence[int], fits: Sequence[Fit], path: Path, *, symbol: str, title: str) -> Path:
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(dmax, [f.slope for f in fits], yerr=[f.stderr for f in fits], fmt="o-", capsize=3)
    ax.set_xlabel("$d_{max}$ [min]")
    ax.set_ylabel(symbol)
    ax.set_title(title)
    return save(fig, path)


def fig6_treewidth(
    points_by_dmax: Mapping[int, tuple[np.ndarray, np.ndarray, np.ndarray]], fits: Mapping[int, Fit], path: Path
) -> Path:
    """Treewidth vs size; hollow markers are upper bounds (not proven exact)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for (d, (sizes, widths, exact)), colour in zip(
        sorted(points_by_dmax.items()), plt.cm.viridis(np.linspace(0, 1, len(points_by_dmax)))
    ):
        ax.scatter(sizes[exact], widths[exact], s=10, color=colour, label=f"$d_{{max}}$={d}")
        ax.scatter(sizes[~exact], widths[~exact], s=14, facecolors="none", edgecolors=colour)
        f = fits[d]
        if np.isfinite(f.slope) and len(sizes):
            xs = np.array([sizes.min(), sizes.max()])
            ax.plot(xs, f.intercept + f.slope * xs, color=colour, lw=0.8)
    ax.set_xlabel("component size [flights]")
    ax.set_ylabel("treewidth (hollow: upper bound)")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Treewidth vs size (Fig. 6)")
    return save(fig, path)
