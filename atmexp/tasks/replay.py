"""task=replay: re-analyse the samples an earlier run saved, offline, with this run's settings.

``atmexp task=replay task.run_id=<run id>``. The instance, QUBO (its encoding, grid and penalty
weights) and embedding are the original run's; the chain-break method (``embedding.chain_break``)
and the metrics settings are this run's. Raw embedded samples, when the run kept them, are
re-unembedded (and scored without repair too, ``success_probability_unrepaired``); otherwise the
logical samples are re-scored as recorded. Nothing is sampled again.
"""

from __future__ import annotations

import gzip
import json
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from omegaconf import MISSING, OmegaConf

from atmexp.cache import DiskCache
from atmexp.errors import UserError
from atmexp.instances.instance import Instance
from atmexp.metrics.evaluate import evaluate
from atmexp.solvers.base import SOLVERS
from atmexp.solvers.sampling import Samples
from atmexp.tasks import TASKS
from atmexp.tasks.inputs import log_instance
from atmexp.tasks.pipeline import (
    ExactTaskConfig,
    StageTimer,
    bootstrap_of,
    check_exact,
    common_record,
    finish,
    model_outcome,
    samples_blob,
)
from atmexp.tasks.stages import make_qubo, make_reference

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

NEEDED = ("config.yaml", "instance.json", "samples.json.gz")


@dataclass
class ReplayConfig(ExactTaskConfig):
    """``run_id``: the MLflow run whose samples to re-analyse, in the store ``tracking_uri``
    (null: ``tracking.uri``); the exact settings of :class:`~atmexp.tasks.pipeline.ExactTaskConfig`."""

    name: str = "replay"
    run_id: str = MISSING
    tracking_uri: str | None = None


def check(cfg, root) -> None:
    check_exact(cfg)
    if OmegaConf.is_missing(cfg, "run_id"):
        raise UserError("task.run_id is required: give task.run_id=<the MLflow run id whose samples to re-analyse>")


def _load_samples(path):
    import dimod

    if path is None:
        return None
    return dimod.SampleSet.from_serializable(json.loads(gzip.decompress(path.read_bytes())))


@TASKS.register("replay", schema=ReplayConfig, check=check)
def run(cfg, rec: RunRecorder) -> dict[str, float]:
    from atmexp.solvers.embedded import reunembed
    from atmexp.tracking.artifacts import fetch_run

    timer = StageTimer()
    cache = DiskCache(cfg.cache_dir)
    uri = cfg.task.tracking_uri or cfg.tracking.uri
    with timer("instance"):
        snap = fetch_run(uri, cfg.task.run_id, [*NEEDED, "embedding.json", "raw_samples.json.gz"])
    for needed in NEEDED:
        if needed not in snap.files:
            raise UserError(f"task.run_id={cfg.task.run_id}: that run has no {needed} artifact to replay")
    original = OmegaConf.load(snap.files["config.yaml"])
    instance = Instance.from_json(snap.files["instance.json"].read_text(), where=str(snap.files["instance.json"]))
    solver = original.solver.name
    device_kind = snap.tags.get("device_kind", SOLVERS.get(solver).device_kind if solver in SOLVERS else "?")
    rec.set_tags({"replay_of": snap.run_id, "device_kind": device_kind, "solver": f"replay of {solver}"})
    log_instance(rec, original, instance)
    with timer("qubo"):
        qubo, qubo_notes = make_qubo(instance, original, cache)
    with timer("exact"):
        reference = make_reference(qubo, cfg.task, cache)
    record = common_record(instance, qubo, reference, qubo_notes)
    record.tags.update(device_kind=device_kind)
    for key in ("physical_qubits", "max_chain_length", "mean_chain_length", "chain_strength", "c_max"):
        if key in snap.metrics:
            record.values[key] = snap.metrics[key]

    with timer("sampling"):
        raw = _load_samples(snap.files.get("raw_samples.json.gz"))
        chain_break = cfg.embedding.chain_break
        chains = None
        if raw is not None and "embedding.json" in snap.files:
            chains = {k: tuple(v) for k, v in json.loads(snap.files["embedding.json"].read_text())["chains"].items()}
            logical = reunembed(raw, qubo.bqm, chains, chain_break=chain_break)
            record.tags["replay_chain_break"] = chain_break
        else:
            logical = _load_samples(snap.files["samples.json.gz"])
            record.tags["replay_chain_break"] = "as recorded (no raw samples)"
        total_reads = int(float(snap.params.get("solver.num_reads", logical.record.num_occurrences.sum())))
        per_read = snap.metrics.get("time_per_read_us", float(original.solver.get("anneal_time_us", 20.0)))
        samples = Samples(
            logical,
            solver,
            device_kind,
            total_reads,
            wall_s=snap.metrics.get("time_sampling_s", math.nan),
            time_per_read_us=per_read,
            t99_basis=snap.tags.get("t99_basis", "anneal_time"),
            raw=raw,
            chains=chains,
            sweeps_per_read=snap.metrics.get("sweeps_per_read"),
        )
    rec.log_json(samples_blob(logical), "samples.json.gz", compress=True)
    with timer("metrics"):
        metrics = evaluate(qubo, reference.energy, samples, bootstrap=bootstrap_of(cfg))
    record.values.update(metrics.values)
    record.tags.update(metrics.tags)
    outcome = model_outcome(instance, qubo, reference, samples, original.get("model"))
    record.values.update(outcome.values)
    record.tags.update(outcome.tags)
    return finish(rec, record, timer)
