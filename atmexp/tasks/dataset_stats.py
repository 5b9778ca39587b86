"""task=dataset_stats: the study's Section III for any trajectory file, logged to MLflow.

Per d_max: raw, clustered, point and parallel conflicts; flights in the conflict graph; isolated
flights; components; the largest component; the degree-fit slope α and the treewidth–size slope γ
with standard errors. Artifacts: ``components.csv`` (one row per component and d_max, with its
treewidth and whether it is exact), ``dataset_stats.csv`` (one row per d_max),
``comparison_with_study.csv``, ``calibration_targets.csv`` (every target of
:mod:`atmexp.instances.calibration` with its band and whether it is met; also logged, and counted in
the metrics ``calibration_targets_met`` of ``calibration_targets``) and the PNGs of Figs. 1–7.
"""

from __future__ import annotations

import csv
import io
import logging
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from atmexp.data.datasets import load_dataset, require_file
from atmexp.data.study import study_statistics
from atmexp.data.trajectories import Trajectories
from atmexp.errors import UserError
from atmexp.instances import calibration
from atmexp.instances.graph import components, conflict_graph
from atmexp.instances.summary import conflicts_by_max_delay, summarize_conflicts
from atmexp.progress import progress
from atmexp.tasks import TASKS
from atmexp.tasks.inputs import log_inputs

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

log = logging.getLogger(__name__)


@dataclass
class DatasetStatsConfig:
    """The study's Section III statistics at each d_max in ``max_delays``."""

    name: str = "dataset_stats"
    max_delays: list[int] = field(default_factory=lambda: [6, 9, 12, 15, 18, 24, 36, 48, 60])
    treewidth_exact_limit: int = 16
    workers: int | None = None


def check(cfg, root) -> None:
    if not cfg.max_delays:
        raise UserError("task.max_delays must list at least one d_max")
    for d in cfg.max_delays:
        if d < 0:
            raise UserError(f"task.max_delays[]={d} must be >= 0")
    require_file(root.dataset)


def _csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    if rows:
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return buf.getvalue()


def _pair_for_map(traj: Trajectories, raw) -> tuple[tuple[int, int] | None, dict[int, np.ndarray]]:
    """The pair with the most raw conflict rows, and the indices of its conflicting points."""
    if raw.num_rows == 0:
        return None, {}
    pairs, counts = np.unique(np.column_stack((raw.i, raw.j)), axis=0, return_counts=True)
    i, j = (int(v) for v in pairs[int(np.argmax(counts))])
    sel = (raw.i == i) & (raw.j == j)
    first = {f: int(traj.minute[traj.flight == f].min()) for f in (i, j)}
    return (i, j), {i: np.unique(raw.s[sel]) - first[i], j: np.unique(raw.t[sel]) - first[j]}


@TASKS.register("dataset_stats", schema=DatasetStatsConfig, check=check)
def run(cfg, rec: RunRecorder) -> dict[str, float]:
    from atmexp.instances.stats import Treewidth, component_treewidths, degree_fit, treewidth_slope

    task = cfg.task
    traj, report = load_dataset(cfg.dataset)
    rec.set_tags({"dataset_path": cfg.dataset.path, "dataset_fingerprint": traj.fingerprint})
    log_inputs(rec, cfg)
    values: dict[str, float] = {
        "dataset_flights": traj.num_flights,
        "dataset_points": traj.num_points,
        "dataset_rows_skipped": report.rows_skipped,
        "dataset_flights_skipped": report.flights_skipped,
    }
    max_delays = sorted(set(task.max_delays))
    per_dmax, component_rows = [], []
    sizes_by_dmax, tw_points, gamma_fits, alpha_fits = {}, {}, {}, {}
    tw_cache: dict[tuple, Treewidth] = {}
    degrees_at_largest = np.empty(0, dtype=int)
    map_pair, map_points = None, {}
    counts: dict[int, dict] = {}

    for raw, conf in conflicts_by_max_delay(
        traj, max_delays=max_delays, rule=cfg.dataset.cluster_rule, workers=task.workers
    ):
        d = conf.max_delay
        summary = summarize_conflicts(conf, raw_conflicts=raw.num_rows, num_flights=traj.num_flights)
        graph = conflict_graph(conf)
        degrees = np.array([deg for _, deg in graph.degree()], dtype=int)
        alpha = degree_fit(degrees)
        comps = components(conf, num_flights=traj.num_flights)
        sizes, widths, exact = [], [], []
        tws = component_treewidths(
            graph,
            comps,
            exact_limit=task.treewidth_exact_limit,
            cache=tw_cache,
            progress=lambda c, d=d: progress(c, desc=f"treewidth d_max={d}", unit="component"),
        )
        for comp, tw in zip(comps, tws):
            sizes.append(comp.num_flights)
            widths.append(tw.value)
            exact.append(tw.exact)
            component_rows.append(
                {
                    "d_max": d,
                    "index": comp.index,
                    "flights": comp.num_flights,
                    "conflicts": comp.num_conflicts,
                    "trivial": comp.trivial,
                    "treewidth": tw.value,
                    "treewidth_lower": tw.lower,
                    "treewidth_upper": tw.upper,
                    "treewidth_exact": tw.exact,
                }
            )
        sizes_a, widths_a, exact_a = np.array(sizes), np.array(widths), np.array(exact, dtype=bool)
        gamma = treewidth_slope(sizes_a, widths_a)
        sizes_by_dmax[d], tw_points[d], gamma_fits[d], alpha_fits[d] = (
            sizes_a,
            (sizes_a, widths_a, exact_a),
            gamma,
            alpha,
        )
        counts[d] = asdict(summary)
        row = {
            **summary.metrics(),
            f"alpha_dmax{d}": alpha.slope,
            f"alpha_stderr_dmax{d}": alpha.stderr,
            f"gamma_dmax{d}": gamma.slope,
            f"gamma_stderr_dmax{d}": gamma.stderr,
            f"treewidth_exact_fraction_dmax{d}": float(exact_a.mean()) if len(exact_a) else 1.0,
            f"nontrivial_components_dmax{d}": sum(1 for c in comps if not c.trivial),
        }
        values.update(row)
        per_dmax.append({"d_max": d, **{k.rsplit("_dmax", 1)[0]: v for k, v in row.items()}})
        log.info(
            "d_max=%d: %d raw, %d clustered, %d components, largest %d flights; α=%.4f γ=%.3f",
            d,
            summary.raw_conflicts,
            summary.clustered_conflicts,
            summary.components,
            summary.largest_component_flights,
            alpha.slope,
            gamma.slope,
        )
        if d == max_delays[0]:
            map_pair, map_points = _pair_for_map(traj, raw)
        degrees_at_largest = degrees

    rec.log_metrics(values)
    rec.log_text(_csv(per_dmax), "dataset_stats.csv")
    rec.log_text(_csv(component_rows), "components.csv")
    study = study_statistics()
    rec.log_text(_csv(_comparison(per_dmax, study)), "comparison_with_study.csv")
    checks = calibration.targets(
        counts, {d: f.slope for d, f in gamma_fits.items()}, study=study, baseline=calibration.baseline_gamma()
    )
    if checks:
        rec.log_text(_csv([t.row() for t in checks]), "calibration_targets.csv")
        met = sum(t.met for t in checks)
        rec.log_metrics({"calibration_targets_met": met, "calibration_targets": len(checks)})
        for t in checks:
            band = f"> {t.low:.4g}" if t.strict else f"in [{t.low:.4g}, {t.high:.4g}]"
            log.info(
                "target %s at d_max=%d: %.4g %s: %s", t.name, t.d_max, t.value, band, "met" if t.met else "NOT MET"
            )
        log.info("calibration targets met: %d of %d (docs/calibration.md)", met, len(checks))

    with tempfile.TemporaryDirectory(prefix="atmexp-figures-") as tmp:
        figures = _figures(
            Path(tmp),
            traj,
            per_dmax,
            study,
            map_pair,
            map_points,
            sizes_by_dmax,
            degrees_at_largest,
            alpha_fits,
            tw_points,
            gamma_fits,
        )
        for fig in figures:
            rec.log_file(fig, "figures")
    rec.log_json({"per_d_max": per_dmax}, "dataset_stats.json")
    return values


def _figures(
    out, traj, per_dmax, study, map_pair, map_points, sizes_by_dmax, degrees, alpha_fits, tw_points, gamma_fits
) -> list[Path]:
    from atmexp.plots import dataset as plots

    dm = [r["d_max"] for r in per_dmax]
    study_series = {
        "d_max": study["d_max"],
        "components": study["connected_components_excluding_isolated"],
        "isolated": study["isolated_flights"],
    }
    return [
        plots.fig1_map(
            traj.latitude,
            traj.longitude,
            traj.flight,
            map_pair,
            map_points,
            out / "fig01_map.png",
            title=f"{traj.num_flights} trajectories; one conflicting pair highlighted (Fig. 1)",
        ),
        plots.fig2_components(
            dm,
            [r["components"] for r in per_dmax],
            [r["isolated_flights"] for r in per_dmax],
            out / "fig02_components.png",
            study=study_series,
        ),
        plots.fig3_size_histograms(sizes_by_dmax, out / "fig03_size_histograms.png"),
        plots.fig4_degree(degrees, alpha_fits[dm[-1]], out / "fig04_degree.png", max_delay=dm[-1]),
        plots.fit_vs_dmax(
            dm,
            [alpha_fits[d] for d in dm],
            out / "fig05_alpha.png",
            symbol="α",
            title="Degree-fit slope α vs $d_{max}$ (Fig. 5)",
        ),
        plots.fig6_treewidth(tw_points, gamma_fits, out / "fig06_treewidth.png"),
        plots.fit_vs_dmax(
            dm,
            [gamma_fits[d] for d in dm],
            out / "fig07_gamma.png",
            symbol="γ",
            title="Treewidth–size slope γ vs $d_{max}$ (Fig. 7)",
        ),
    ]


def _comparison(per_dmax: list[dict], study: dict) -> list[dict]:
    keys = {ours: theirs for theirs, ours in calibration.CELLS.items()}
    rows = []
    for r in per_dmax:
        if r["d_max"] not in study["d_max"]:
            continue
        k = study["d_max"].index(r["d_max"])
        for ours, theirs in keys.items():
            ref = study[theirs][k]
            rows.append(
                {
                    "d_max": r["d_max"],
                    "statistic": ours,
                    "ours": r[ours],
                    "study": ref,
                    "relative_error": (r[ours] - ref) / ref if ref else float("nan"),
                }
            )
    return rows
