"""task=generate_day: regenerate the synthetic North Atlantic day, bit for bit.

The generator settings come from ``dataset.generator`` (the shipped day's are the defaults of
``dataset=synthetic_nat``). The task writes ``task.output`` atomically, records its sha256 and
whether it equals the shipped file byte for byte.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from omegaconf import MISSING, OmegaConf

from atmexp.data.datasets import file_sha256
from atmexp.errors import UserError
from atmexp.tasks import TASKS

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

log = logging.getLogger(__name__)


@dataclass
class GenerateDayConfig:
    """Regenerate the synthetic day (``dataset.generator``) and write it to ``output``."""

    name: str = "generate_day"
    output: str = MISSING


def check(cfg, root) -> None:
    if OmegaConf.is_missing(cfg, "output"):
        raise UserError("task.output is required: give task.output=/path/to/day.trajdata.gz")


@TASKS.register("generate_day", schema=GenerateDayConfig, check=check)
def run(cfg, rec: RunRecorder) -> dict[str, float]:
    from atmexp.data.synthetic import SyntheticDayParams, generate_day
    from atmexp.data.trajdata import write_trajdata

    gen = getattr(cfg.dataset, "generator", None)
    if gen is None:
        raise UserError("task=generate_day needs dataset=synthetic_nat (its dataset.generator settings)")
    out = Path(cfg.task.output)
    t0 = time.perf_counter()
    traj = generate_day(replace(SyntheticDayParams(), num_flights=gen.num_flights), seed=gen.seed)
    write_trajdata(traj, out)
    elapsed = time.perf_counter() - t0
    digest = file_sha256(out)
    shipped = Path(cfg.dataset.path)
    same = shipped.is_file() and shipped.resolve() != out.resolve() and file_sha256(shipped) == digest
    rec.set_tags({"output": str(out), "output_sha256": digest, "matches_shipped": str(same).lower()})
    values = {
        "flights": traj.num_flights,
        "points": traj.num_points,
        "time_generate_s": elapsed,
        "output_bytes": out.stat().st_size,
        "matches_shipped": float(same),
    }
    rec.log_metrics(values)
    log.info(
        "wrote %s (%d flights, %d points, sha256 %s); identical to %s: %s",
        out,
        traj.num_flights,
        traj.num_points,
        digest[:12],
        shipped,
        same,
    )
    return values
