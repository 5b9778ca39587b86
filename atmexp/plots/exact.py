"""Figures of the exact layer: the validity map (Fig. 11) and the discretisation study (Figs. 8–10)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap

from atmexp.plots.canvas import plt, save


def validity_map_figure(vm, path: Path, *, title: str) -> Path:
    """Valid (green) / invalid (grey) over (λ_conflict, λ_encoding), refined boundary points on top."""
    arr = vm.as_array()
    fig, ax = plt.subplots(figsize=(5.2, 4.6))
    le, lc = np.array(vm.lambdas_encoding), np.array(vm.lambdas_conflict)
    ax.pcolormesh(
        _edges(lc), _edges(le), arr, cmap=ListedColormap(["0.8", "tab:green"]), vmin=0, vmax=1, shading="flat"
    )
    for b in vm.boundary:
        x, y = (b.fixed, b.midpoint) if b.axis == "encoding" else (b.midpoint, b.fixed)
        ax.plot(x, y, "k.", ms=3)
    if vm.switch_encoding is not None:
        ax.axhline(vm.switch_encoding, color="k", lw=0.8, ls="--")
    if vm.switch_conflict is not None:
        ax.axvline(vm.switch_conflict, color="k", lw=0.8, ls="--")
    ax.set_xlabel("$λ_{conflict}$")
    ax.set_ylabel("$λ_{encoding}$")
    shape = {True: "box-shaped", False: "not box-shaped", None: "shape undecided"}[vm.box_shaped]
    ax.set_title(f"{title}\n(green: valid; {shape})", fontsize=9)
    return save(fig, path)


def _edges(centres: np.ndarray) -> np.ndarray:
    if len(centres) == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    mids = (centres[1:] + centres[:-1]) / 2
    return np.r_[centres[0] - (mids[0] - centres[0]), mids, centres[-1] + (centres[-1] - mids[-1])]


def delay_vs_step(table: Mapping[int, Mapping[int, float]], path: Path, *, title: str) -> Path:
    """Fig. 8 (top): minimum total delay against Δ_d, one line per d_max."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for d_max, row in sorted(table.items()):
        steps = sorted(row)
        ax.plot(steps, [row[s] for s in steps], "o-", label=f"$d_{{max}}$={d_max}")
    ax.set(xlabel="$Δ_d$ [min]", ylabel="minimum total delay [min]", title=title)
    ax.legend(fontsize=7, ncol=2)
    return save(fig, path)


def d0max_heatmap(nf: Sequence[int], nc: Sequence[int], d0: Sequence[int], path: Path, *, title: str) -> Path:
    """Fig. 8 (bottom): d0_max per instance over (N_f, N_c); marker colour d0_max, size the count."""
    fig, ax = plt.subplots(figsize=(6, 4))
    pts: dict[tuple[int, int, int], int] = {}
    for a, b, c in zip(nf, nc, d0):
        pts[(a, b, c)] = pts.get((a, b, c), 0) + 1
    if pts:
        xs, ys, cs = zip(*pts)
        sc = ax.scatter(xs, ys, c=cs, s=[25 * n for n in pts.values()], cmap="viridis")
        fig.colorbar(sc, ax=ax, label="$d^0_{max}$ [min]")
    ax.set(xlabel="$N_f$", ylabel="$N_c$", title=title)
    return save(fig, path)


def delay_counts_vs_step(points: Sequence[tuple[int, int]], path: Path, *, title: str, xlabel: str) -> Path:
    """Figs. 9–10: total delay against x (Δ_d or N_f); colour = number of instances at that point."""
    fig, ax = plt.subplots(figsize=(6, 4))
    counts: dict[tuple[int, int], int] = {}
    for p in points:
        counts[p] = counts.get(p, 0) + 1
    if counts:
        xs, ys = zip(*counts)
        sc = ax.scatter(xs, ys, c=list(counts.values()), cmap="plasma", s=30)
        fig.colorbar(sc, ax=ax, label="instances")
    ax.set(xlabel=xlabel, ylabel="optimal total delay [min]", title=title)
    return save(fig, path)
