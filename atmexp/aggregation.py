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
from atmexp.tracking.run import RunRecorder
from atmexp.tracking.sweep import ParentRef, fetch_artifact, latest_children, run_row

log = logging.getLogger(__name__)


def swept_keys(overrides: list[str], sweeper_params: dict | None) -> list[str]:
    """Keys whose override lists several values (``a=1,2``, ``range(…)``, ``choice(…)``)."""
    keys = []
    for o in overrides:
        key, _, value = o.lstrip("+~").partition("=")
        if "," in value or value.startswith(("range(", "choice(", "glob(")):
            keys.append(key)
    keys.extend(k for k in (sweeper_params or {}) if k not in keys)
    return keys


def aggregate_sweep(ref: ParentRef, *, aggregate: dict | None, overrides: list[str], sweeper_params: dict | None) -> dict:
    """Compute and log the aggregate on the parent run; returns counts for the log line."""
    from mlflow.tracking import MlflowClient

    runs = latest_children(ref)
    rows = [run_row(r) for r in runs]
    # The study's instance sets exclude trivial components (conflict-free without delays).
    finished = [r for r in rows if r["status"] == "FINISHED" and float(r.get("instance_trivial", 0.0)) == 0.0]
    agg = dict(aggregate or {})
    by = list(agg.get("group_by") or swept_keys(overrides, sweeper_params))
    metric_names = list(agg.get("metrics") or _shared_metrics(runs))
    rec = RunRecorder(MlflowClient(ref.tracking_uri), ref.run_id)
    rec.log_text(to_csv(rows), "summary.csv")
    groups = grouped(finished, by=by, metrics=metric_names) if finished else []
    if groups:
        rec.log_text(to_csv(groups), "aggregate.csv")
    figure = agg.get("figure")
    if figure and finished:
        from atmexp.plots.aggregate import FIGURES
        from atmexp.tasks.common import study_statistics

        with tempfile.TemporaryDirectory(prefix="atmexp-aggregate-") as tmp:
            fetch = lambda run_id, path: fetch_artifact(ref, run_id, path, tmp)  # noqa: E731
            out = FIGURES[figure](finished, groups, study=study_statistics(), options=dict(agg.get("options") or {}),
                                  fetch=fetch, out=Path(tmp) / f"{figure}.png")
            rec.log_file(out.png, "figures")
            if out.comparison:
                rec.log_text(to_csv(out.comparison), "comparison_with_study.csv")
            if out.metrics:
                rec.log_metrics(out.metrics)
            for name, table in out.tables.items():
                rec.log_text(to_csv(table), f"{name}.csv")
    rec.set_tags({"aggregate_group_by": ",".join(by) or "(none)", "aggregate_figure": figure or "(none)"})
    return {"jobs": len(rows), "finished": len(finished)}


def _shared_metrics(runs) -> list[str]:
    names = None
    for r in runs:
        if r.info.status == "FINISHED":
            keys = set(r.data.metrics)
            names = keys if names is None else names & keys
    return sorted(n for n in (names or ()) if not n.startswith("time_"))
