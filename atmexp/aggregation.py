"""What a sweep's parent run gets when the sweep ends: the aggregate of its children.

- ``summary.csv``: one row per job (the newest run per job fingerprint), params and metrics;
- ``aggregate.csv``: per value of the grouping keys, the median with the 35 % and 65 %
  percentiles of each metric (the study's convention);
- the experiment's figure, redrawn from the children, with the study's numbers beside ours where it
  reported any (``comparison_with_study.csv``).

The grouping keys and metrics come from the experiment's ``aggregate`` node; without one, the keys
are the swept parameters and the metrics every metric the children share.
"""

from __future__ import annotations

import logging
import tempfile
from pathlib import Path

from atmexp.metrics.aggregate import grouped, to_csv
from atmexp.plots.aggregate import FIGURES
from atmexp.tracking.names import swept_keys
from atmexp.tracking.run import RunRecorder
from atmexp.tracking.store import client_for
from atmexp.tracking.sweep import ParentRef, fetch_artifact, latest_children, run_row

log = logging.getLogger(__name__)


def check_aggregate(aggregate) -> None:
    """Raise the one-line :class:`~atmexp.errors.UserError` (the key and the allowed values) if the
    ``aggregate`` node names a figure that is not registered. A sweep checks this as it starts
    (:mod:`atmexp.callbacks`), because the figure is drawn only after every job has run."""
    figure = aggregate.get("figure") if aggregate is not None else None
    if figure is not None:
        FIGURES.check(figure)


def aggregate_sweep(
    ref: ParentRef, *, aggregate: dict | None, overrides: list[str], sweeper_params: dict | None
) -> dict:
    """Compute and log the aggregate on the parent run; returns counts for the log line."""
    runs = latest_children(ref)
    rows = [run_row(r) for r in runs]
    # The study's instance sets exclude trivial components (conflict-free without delays).
    finished = [r for r in rows if r["status"] == "FINISHED" and float(r.get("instance_trivial", 0.0)) == 0.0]
    agg = dict(aggregate or {})
    by = list(agg.get("group_by") or swept_keys(overrides, sweeper_params))
    metric_names = list(agg.get("metrics") or _shared_metrics(runs))
    rec = RunRecorder(client_for(ref.tracking_uri), ref.run_id)
    rec.log_text(to_csv(rows), "summary.csv")
    groups = grouped(finished, by=by, metrics=metric_names) if finished else []
    if groups:
        rec.log_text(to_csv(groups), "aggregate.csv")
    figure = agg.get("figure")
    if figure and finished:
        from atmexp.data.study import study_statistics

        with tempfile.TemporaryDirectory(prefix="atmexp-aggregate-") as tmp:
            fetch = lambda run_id, path: fetch_artifact(ref, run_id, path, tmp)  # noqa: E731
            out = FIGURES.get(figure)(
                finished,
                study=study_statistics(),
                options=dict(agg.get("options") or {}),
                fetch=fetch,
                out=Path(tmp) / f"{figure}.png",
            )
            rec.log_file(out.png, "figures")
            if out.comparison:
                rec.log_text(to_csv(out.comparison), "comparison_with_study.csv")
            if out.metrics:
                rec.log_metrics(out.metrics)
            for name, table in out.tables.items():
                rec.log_text(to_csv(table), f"{name}.csv")
    rec.set_tags({"aggregate_group_by": ",".join(by) or "(none)", "aggregate_figure": figure or "(none)"})
    return {"jobs": len(rows), "finished": len(finished)}


#: The metrics every sweep's parent summarises over its FINISHED children, whatever the experiment.
PARENT_METRICS = ("success_probability", "t99_us")


def parent_metrics(runs) -> dict[str, float]:
    """The sweep at a glance, as metrics of its parent so that sweeps compare in the runs table:
    ``children_<status>`` counts (``children_finished`` and ``children_failed`` always), and the
    median, 35 % and 65 % (``_median``, ``_p35``, ``_p65``) of each of :data:`PARENT_METRICS` over
    the FINISHED children that logged it, and ``qpu_access_time_s_total``, the device time of all
    children that report one. An infinite T99 (no success) counts as the largest value;
    a percentile that lands on it is logged as NaN, which every store can hold."""
    import numpy as np

    from atmexp.tracking.run import finite_or_nan

    out: dict[str, float] = {"children_finished": 0.0, "children_failed": 0.0}
    for run in runs:
        key = f"children_{run.info.status.lower()}"
        out[key] = out.get(key, 0.0) + 1.0
    finished = [r for r in runs if r.info.status == "FINISHED"]
    for name in PARENT_METRICS:
        values = np.array([r.data.metrics[name] for r in finished if name in r.data.metrics], dtype=float)
        values = values[~np.isnan(values)]
        if len(values):
            with np.errstate(invalid="ignore"):  # inf − inf between two infinite T99s: NaN, as meant
                lo, med, hi = np.percentile(values, [35.0, 50.0, 65.0])
            out.update(
                {
                    f"{name}_median": finite_or_nan(float(med)),
                    f"{name}_p35": finite_or_nan(float(lo)),
                    f"{name}_p65": finite_or_nan(float(hi)),
                }
            )
        out[f"{name}_n"] = float(len(values))
    access = [r.data.metrics["qpu_access_time_us"] for r in runs if "qpu_access_time_us" in r.data.metrics]
    if access:  # what the sweep cost on the device (emulated: what it would cost on the QPU it emulates)
        out["qpu_access_time_s_total"] = float(sum(access)) / 1e6
    return out


def _shared_metrics(runs) -> list[str]:
    names = None
    for r in runs:
        if r.info.status == "FINISHED":
            keys = set(r.data.metrics)
            names = keys if names is None else names & keys
    return sorted(n for n in (names or ()) if not n.startswith("time_"))
