"""The numbers of the instance figures (the study's Section III, Figs. 2–7): counts per d_max beside
the study's, component-size histograms, degree and treewidth fits, treewidth points.

Per-component tables are the children's ``components.csv`` rows (``d_max``, ``flights``,
``treewidth``, ``treewidth_exact``), as read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from atmexp.metrics.tables.rows import suffixed


def study_series(study: dict, key: str) -> dict[int, float]:
    """The study's ``key`` by d_max."""
    return dict(zip(study["d_max"], study[key]))


def compare(ours: dict[int, float], theirs: dict[int, float], statistic: str) -> list[dict]:
    """Rows of ``comparison_with_study.csv`` for the d_max both report."""
    rows = []
    for d, v in ours.items():
        if d in theirs:
            ref = theirs[d]
            rows.append(
                {
                    "statistic": statistic,
                    "d_max": d,
                    "ours": v,
                    "study": ref,
                    "relative_error": (v - ref) / ref if ref else np.nan,
                }
            )
    return rows


@dataclass(frozen=True)
class ComponentCounts:
    """Fig. 2: components and isolated flights by d_max, ours and the study's, and every count the
    study reported beside ours."""

    components: dict[int, float]
    isolated: dict[int, float]
    study_components: dict[int, float]
    study_isolated: dict[int, float]
    comparison: list[dict]


def component_counts(rows, study) -> ComponentCounts:
    comps, iso = suffixed(rows, "components"), suffixed(rows, "isolated_flights")
    s_comp = study_series(study, "connected_components_excluding_isolated")
    s_iso = study_series(study, "isolated_flights")
    comparison = compare(comps, s_comp, "components") + compare(iso, s_iso, "isolated_flights")
    for stem, key in (
        ("raw_conflicts", "raw_point_conflicts"),
        ("clustered_conflicts", "clustered_conflicts"),
        ("flights_in_graph", "flights_in_conflict_graph"),
    ):
        comparison += compare(suffixed(rows, stem), study_series(study, key), stem)
    return ComponentCounts(comps, iso, s_comp, s_iso, comparison)


@dataclass(frozen=True)
class SizeHistograms:
    """Fig. 3: per d_max the component-size histogram on log2 bins (counts, edges), the share of
    components of at most 10 flights, and that share at d_max = 60 beside the study's 75 %."""

    histograms: dict[int, tuple[np.ndarray, np.ndarray]]
    metrics: dict[str, float]
    comparison: list[dict]


def size_histograms(components: list[dict]) -> SizeHistograms:
    by_d: dict[int, list[int]] = {}
    for r in components:
        by_d.setdefault(int(r["d_max"]), []).append(int(r["flights"]))
    largest = max((max(v) for v in by_d.values()), default=2)
    bins = 2.0 ** np.arange(0, int(np.ceil(np.log2(max(largest, 2)))) + 2)
    histograms = {d: np.histogram(sizes, bins=bins) for d, sizes in sorted(by_d.items())}
    share = {d: float(np.mean(np.array(s) <= 10)) for d, s in by_d.items()}
    metrics = {f"share_components_le10_dmax{d}": v for d, v in share.items()}
    comparison = (
        [
            {
                "statistic": "share of components with <= 10 flights",
                "d_max": 60,
                "ours": share.get(60, np.nan),
                "study": 0.75,
                "relative_error": (share.get(60, np.nan) - 0.75) / 0.75,
            }
        ]
        if 60 in share
        else []
    )
    return SizeHistograms(histograms, metrics, comparison)


def degree_exponents(rows) -> dict[str, float]:
    """Fig. 4: each child's degree-fit slope per d_max, named by its clustering rule."""
    metrics = {}
    for row in rows:
        for d, a in suffixed([row], "alpha").items():
            metrics[f"alpha_dmax{d}_{row.get('dataset.cluster_rule', 'run')}"] = a
    return metrics


@dataclass(frozen=True)
class FitSeries:
    """Figs. 5 and 7: a fitted slope and its standard error by d_max."""

    d_max: list[int]
    slope: list[float]
    stderr: list[float]


def fit_series(rows, stem: str) -> FitSeries:
    """The children's ``<stem>_dmax<d>`` and ``<stem>_stderr_dmax<d>`` (0 where no error was logged)."""
    slope, err = suffixed(rows, stem), suffixed(rows, f"{stem}_stderr")
    return FitSeries(list(slope), list(slope.values()), [err.get(d, 0.0) for d in slope])


def treewidth_points(components: list[dict]) -> dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Fig. 6: per d_max (ascending) the components' sizes, treewidths and whether each is exact."""
    out = {}
    for d in sorted({int(r["d_max"]) for r in components}):
        sel = [r for r in components if int(r["d_max"]) == d]
        out[d] = (
            np.array([int(r["flights"]) for r in sel]),
            np.array([int(r["treewidth"]) for r in sel]),
            np.array([r["treewidth_exact"] == "True" for r in sel]),
        )
    return out
