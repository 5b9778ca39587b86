"""task=report: one self-contained HTML page of every experiment's latest sweep.

For each ``conf/experiment/<name>.yaml`` the page shows the latest parent run of MLflow experiment
``<name>``: its figure(s) inline (base64 PNG), the comparison with the study's published numbers
where there is one, the aggregate table, and the command that reruns it. Experiments never run are
listed with that command. The page is logged as ``report.html`` and written to ``task.output``.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import logging
import tempfile
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING

from omegaconf import MISSING

from atmexp.atomic import atomic_path
from atmexp.paths import config_dir
from atmexp.tasks import TASKS

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

log = logging.getLogger(__name__)

STYLE = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2rem auto;max-width:72rem;color:#222}
h1{font-size:1.6rem} h2{font-size:1.25rem;margin-top:2.2rem;border-bottom:1px solid #ddd}
code,pre{background:#f5f5f5;padding:.1rem .3rem;border-radius:3px}
table{border-collapse:collapse;margin:.6rem 0;font-size:.85rem} td,th{border:1px solid #ccc;padding:.2rem .5rem}
th{background:#f0f0f0} img{max-width:100%;border:1px solid #eee;margin:.4rem 0}
.missing{color:#a00} .meta{color:#666;font-size:.85rem}
"""


def _table(text: str, limit: int = 60) -> str:
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return ""
    head, body = rows[0], rows[1 : limit + 1]
    out = ["<table><tr>", *(f"<th>{html.escape(h)}</th>" for h in head), "</tr>"]
    for r in body:
        out.append("<tr>" + "".join(f"<td>{html.escape(_short(c))}</td>" for c in r) + "</tr>")
    out.append("</table>")
    if len(rows) - 1 > limit:
        out.append(f"<p class=meta>… {len(rows) - 1 - limit} more rows in the run's CSV.</p>")
    return "".join(out)


def _short(cell: str) -> str:
    try:
        v = float(cell)
        return f"{v:.4g}"
    except ValueError:
        return cell


def experiment_names() -> list[str]:
    return sorted(p.stem for p in (config_dir() / "experiment").glob("*.yaml"))


def build_report(uri: str, names: list[str], *, workdir: Path) -> str:
    from atmexp.tracking.sweep import latest_parent_runs

    parents = latest_parent_runs(uri, names)
    parts = [
        f"<!doctype html><html><head><meta charset=utf-8><title>atmexp report</title><style>{STYLE}</style>"
        "</head><body><h1>atmexp: the study, experiment by experiment</h1>",
        f"<p class=meta>Built {datetime.now(UTC):%Y-%m-%d %H:%M UTC} from {html.escape(uri)}. "
        "Results on the shipped synthetic North Atlantic day (not the study's data) unless a run says "
        "otherwise; runs on the QPU emulator are simulations.</p>",
    ]
    for name in names:
        parts.append(f"<h2 id={name}>{html.escape(name)}</h2>")
        parts.append(f"<p>Rerun: <code>atmexp -m experiment={html.escape(name)}</code></p>")
        found = parents.get(name)
        if found is None:
            parts.append("<p class=missing>Not run yet in this store.</p>")
            continue
        run, files = found.run, found.fetch(workdir)
        parts.append(
            f"<p class=meta>Parent run <code>{run.info.run_id}</code>, status {run.info.status}, "
            f"{html.escape(run.data.tags.get('children', '?'))} jobs "
            f"({html.escape(run.data.tags.get('children_finished', '0'))} finished).</p>"
        )
        for png in sorted(p for p in files if p.suffix == ".png"):
            data = base64.b64encode(png.read_bytes()).decode("ascii")
            parts.append(f"<img alt='{html.escape(png.stem)}' src='data:image/png;base64,{data}'>")
        # The comparison first, then any table the experiment's figure function wrote, then the aggregate.
        known = {
            "comparison_with_study.csv": "Ours beside the study",
            "aggregate.csv": "Aggregate (median, 35 %, 65 %)",
        }
        extra = sorted(p.name for p in files if p.suffix == ".csv" and p.name not in known and p.name != "summary.csv")
        for fname in ["comparison_with_study.csv", *extra, "aggregate.csv"]:
            f = next((p for p in files if p.name == fname), None)
            if f is not None:
                label = known.get(fname, fname.removesuffix(".csv").replace("_", " ").capitalize())
                parts.append(f"<h3>{html.escape(label)}</h3>{_table(f.read_text())}")
        metrics = {k: v for k, v in sorted(run.data.metrics.items())}
        if metrics:
            parts.append(
                "<h3>Summary metrics</h3><table>"
                + "".join(f"<tr><td>{html.escape(k)}</td><td>{v:.4g}</td></tr>" for k, v in metrics.items())
                + "</table>"
            )
    parts.append("</body></html>")
    return "\n".join(parts)


@dataclass
class ReportConfig:
    """One HTML page from the latest parent run of each experiment (all of conf/experiment/ when
    ``experiments`` is empty), written to ``output`` and logged as an artifact."""

    name: str = "report"
    experiments: list[str] = field(default_factory=list)
    output: str = MISSING


@TASKS.register("report", schema=ReportConfig)
def run(cfg, rec: RunRecorder) -> dict[str, float]:
    names = list(cfg.task.experiments) or experiment_names()
    with tempfile.TemporaryDirectory(prefix="atmexp-report-") as tmp:
        page = build_report(cfg.tracking.uri, names, workdir=Path(tmp))
    out = Path(cfg.task.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out, what="report") as part:
        part.write_text(page, encoding="utf-8")
    rec.log_text(page, "report.html")
    log.info("report of %d experiments written to %s", len(names), out)
    return {"experiments": len(names)}
