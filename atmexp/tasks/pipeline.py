"""task=pipeline: one experiment end to end.

instance → QUBO (in the configured encoding) → embedding → exact reference → samples → metrics,
each a plain stage function; this task only wires them together, caches what is expensive and
hands the results to the run recorder. The embedding stage runs where it is used (:func:`embeds`):
for a solver that samples the embedded problem, and for a logical one only with
``embedding.measure=true`` (its sizes alone); skipped, the run has the tag ``embedding_status``
``skipped`` and no embedding metrics or ``embedding.json`` (docs/configuration.md, "Embedding
sizes of a logical run"). ``task.compare_targets`` embeds the same QUBO on further
hardware graphs and logs their sizes beside the sampled target's (``physical_qubits_<target>``).
The run records its anneal schedule (``schedule.json``, the param ``schedule_points``, the metric
``schedule_duration_us`` and the tag ``schedule``); a reverse anneal starts from the initial state
of ``schedule.initial_state``'s source (:func:`~atmexp.tasks.stages.make_initial_state`, metric
``initial_state_energy``; docs/qpu.md, "Anneal schedules").
"""

from __future__ import annotations

import json
import logging
import math
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from atmexp.cache import DiskCache
from atmexp.embedding.chains import embedded_ising, resolve_chain_strength
from atmexp.embedding.minor import Embedding
from atmexp.embedding.targets import TARGETS, Target
from atmexp.errors import UserError, check_choice
from atmexp.exact.reference import Reference
from atmexp.instances.instance import Instance
from atmexp.instances.sources import make_instance
from atmexp.metrics.evaluate import Bootstrap, evaluate
from atmexp.models import MODELS, problem_model_name
from atmexp.qubo import c_max
from atmexp.qubo.model import Qubo
from atmexp.schedules import build, is_linear, is_reverse, kind_of
from atmexp.solvers.base import SOLVERS
from atmexp.solvers.sampling import Samples, sample
from atmexp.tasks import TASKS
from atmexp.tasks.inputs import log_instance
from atmexp.tasks.stages import (
    INITIAL_STATES,
    make_embedding,
    make_initial_state,
    make_qubo,
    make_reference,
    make_target_for,
)

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

log = logging.getLogger(__name__)


@dataclass
class ExactTaskConfig:
    """A task that scores samples against an exact reference. The exact stages stop after
    ``exact_timeout_s`` (then the run records the bound reached); the QUBO minimum is computed
    exactly up to ``qubo_exact_max_variables`` when the penalty weights are not certified. The
    delay optimum is RC2's (``exact_solver=rc2``) or CP-SAT's (``cpsat``, on ``cpsat_num_workers``
    workers, seeded by ``cpsat_seed``; docs/model.md §7)."""

    name: str = "pipeline"
    exact_timeout_s: float = 600.0
    qubo_exact_max_variables: int = 60
    exact_solver: str = "rc2"
    cpsat_num_workers: int = 1
    cpsat_seed: int = 0


def check_exact(cfg) -> None:
    """The rules of :class:`ExactTaskConfig`'s keys."""
    from atmexp.exact.cpsat_model import EXACT_SOLVERS

    check_choice("task.exact_solver", cfg.exact_solver, EXACT_SOLVERS)
    if cfg.cpsat_num_workers < 1:
        raise UserError(f"task.cpsat_num_workers={cfg.cpsat_num_workers} must be >= 1")


@dataclass
class PipelineConfig(ExactTaskConfig):
    """One experiment end to end (:class:`ExactTaskConfig`). ``compare_targets``: further hardware
    graphs to embed on (sizes only; sampling stays on ``embedding.target``)."""

    compare_targets: list[str] = field(default_factory=list)


def embeds(solver, emb_cfg) -> bool:
    """Whether a run of ``solver`` (a solver or its class) embeds the QUBO: always when it samples
    the embedded problem or opens a device, and for a solver on the logical QUBO only when
    ``embedding.measure`` asks for the embedding's sizes."""
    return bool(solver.embedded or solver.opens_device or emb_cfg.measure)


def check(cfg, root) -> None:
    check_exact(cfg)
    for name in cfg.compare_targets:
        check_choice("task.compare_targets[]", name, TARGETS)
    solver = SOLVERS.get(root.solver.name)
    if cfg.compare_targets and not embeds(solver, root.embedding):
        raise UserError(
            f"task.compare_targets embeds the QUBO on further targets, but solver={root.solver.name} "
            "samples the logical QUBO and embeds nothing: set embedding.measure=true for the sizes"
        )
    schedule = getattr(root, "schedule", None)
    if not is_linear(schedule):
        kind_of(schedule).check(schedule, root)  # its own rules first (they run again with its group)
        if is_reverse(build(schedule, anneal_time_us=root.solver.anneal_time_us)):
            INITIAL_STATES.check(schedule.initial_state)
    solver.preflight(root.solver)  # no credentials, no run


class StageTimer:
    """Seconds per stage (``time_<stage>_s``); off a terminal a stage running past 30 s says so
    every 30 s (:func:`atmexp.progress.heartbeat`)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    @contextmanager
    def __call__(self, stage: str) -> Iterator[None]:
        from atmexp.progress import heartbeat

        t0 = time.perf_counter()
        log.debug("stage %s started", stage)  # bench/bench_startup.py times the first of these
        try:
            with heartbeat(stage):
                yield
        finally:
            self.seconds[f"time_{stage}_s"] = self.seconds.get(f"time_{stage}_s", 0.0) + time.perf_counter() - t0


# ----------------------------------------------------------------------------- recording


def samples_blob(ss) -> dict:
    return ss.to_serializable()


def _embedding_metrics(embedding: Embedding) -> dict[str, float]:
    return {
        "embedding_tries": len(embedding.tries),
        "embedding_tries_failed": sum(1 for t in embedding.tries if not t.ok),
    }


@dataclass
class Record:
    values: dict
    tags: dict


def common_record(instance: Instance, qubo: Qubo, reference: Reference, notes: dict) -> Record:
    """What every run that builds a QUBO logs: the instance, the model's size and the reference."""
    values = {
        "lambda_encoding": qubo.weights.encoding,
        "lambda_conflict": qubo.weights.conflict,
        "lambda_delay": qubo.weights.delay,
        "num_flights": instance.num_flights,
        "num_conflicts": instance.num_conflicts,
        "instance_trivial": float(instance.is_trivial),
        **qubo_size(qubo),
        "optimal_total_delay": reference.total_delay if reference.total_delay is not None else math.nan,
        "exact_time_s": reference.solution.time_s,
    }
    if reference.energy is not None:
        values["reference_energy"] = reference.energy
    tags = {
        "reference": reference.label,
        "reference_status": reference.status,
        "penalty_valid": reference.penalty_valid,
        "instance_name": instance.name,
        "instance_source": instance.source or "config",
        "instance_fingerprint": instance.fingerprint,
        "qubo_fingerprint": qubo.fingerprint,
        "encoding": qubo.encoding.name,
        "model": problem_model_name(qubo.instance),
        **notes,
    }
    return Record(values, tags)


def model_outcome(instance: Instance, qubo: Qubo, reference: Reference, samples: Samples | None, model_cfg) -> Record:
    """What the model's resolutions say: ``manoeuvres_used`` by the best feasible read (and by the
    exact optimum), and whether each is conflict-free by the model's independent check against the
    flights' own conflicts (``best_conflict_free``, tag ``optimum_conflict_free``); NaN, with the
    tag ``best_check``, when no read is feasible."""
    from atmexp.metrics.evaluate import sample_matrix

    model = MODELS.get(problem_model_name(qubo.instance))()
    values: dict[str, float] = {}
    tags: dict[str, str] = {}

    def judge(delays: dict[int, int]):
        res = model.resolution(qubo.instance, delays)
        return res, model.check_resolution(
            instance, qubo.grid, res, model_cfg, delta_t=qubo.delta_t, problem=qubo.instance
        )

    if reference.delays is not None:
        res, wrong = judge(reference.delays)
        values["optimal_manoeuvres"] = float(res.manoeuvres)
        tags["optimum_conflict_free"] = "true" if not wrong else f"false: {wrong[0]}"
    if samples is not None:
        # NaN (and a tag) when no read is feasible: the metrics exist on every sampled run.
        values["manoeuvres_used"] = values["best_conflict_free"] = math.nan
        tags["best_check"] = "no feasible read"
    if samples is not None and len(samples.sampleset):
        decoded = qubo.decode(sample_matrix(qubo, samples.sampleset))
        rows = np.flatnonzero(decoded.feasible)
        if len(rows):
            del tags["best_check"]
            best = rows[np.argmin(decoded.total_delay[rows])]
            res, wrong = judge(dict(zip(qubo.instance.flights, decoded.delays[best].tolist())))
            values["manoeuvres_used"] = float(res.manoeuvres)
            values["best_conflict_free"] = float(not wrong)
            if wrong:
                tags["best_check"] = wrong[0]
    return Record(values, tags)


def qubo_size(qubo: Qubo) -> dict[str, float]:
    """Logical qubits (ancillas included), ancillas, couplers and the logical C_max."""
    return {
        "logical_qubits": qubo.num_logical_qubits,
        "ancilla_qubits": qubo.num_ancillas,
        "logical_couplers": qubo.num_couplers,
        "c_max_logical": c_max(qubo.bqm),
    }


def embedded_values(qubo: Qubo, embedding: Embedding, target: Target, chain_strength: float) -> dict[str, float]:
    embedded = embedded_ising(qubo.bqm, embedding.chains, target.graph, chain_strength=chain_strength)
    return {
        "physical_qubits": embedding.physical_qubits,
        "max_chain_length": embedding.max_chain_length,
        "mean_chain_length": embedding.mean_chain_length,
        "chain_strength": chain_strength,
        "c_max": c_max(embedded),
    }


def _chain_strength(qubo: Qubo, embedding: Embedding, target: Target, emb_cfg) -> float:
    return resolve_chain_strength(
        qubo.bqm, embedding.chains, target.graph, mode=emb_cfg.chain_strength_mode, value=emb_cfg.chain_strength
    )


def _per_target(qubo: Qubo, embedding: Embedding, target: Target, emb_cfg) -> dict[str, float]:
    """``physical_qubits_<target>``, ``max_chain_length_<target>``, ``c_max_<target>`` (NaN: not embedded)."""
    keys = ("physical_qubits", "max_chain_length", "c_max")
    if not embedding.ok:
        return {f"{k}_{target.name}": math.nan for k in keys} | {f"embedded_{target.name}": 0.0}
    values = embedded_values(qubo, embedding, target, _chain_strength(qubo, embedding, target, emb_cfg))
    return {f"{k}_{target.name}": float(values[k]) for k in keys} | {f"embedded_{target.name}": 1.0}


def _device_values(samples: Samples) -> dict[str, float]:
    """Auto-scaling, timing and calls as an annealer's device reported them (emulator or QPU):
    ``auto_scale_factor`` and ``c_max_autoscaled`` (the programmed problem's C_max), each timing
    field as ``<field>_us`` (summed over the calls), and ``qpu_calls``."""
    out: dict[str, float] = {}
    scaling = samples.info.get("scaling") or {}
    if "auto_scale_factor" in scaling:
        out["auto_scale_factor"] = float(scaling["auto_scale_factor"])
    if "c_max_programmed" in scaling:
        out["c_max_autoscaled"] = float(scaling["c_max_programmed"])
    for key, value in (samples.info.get("timing") or {}).items():
        if isinstance(value, (int, float)):
            out[f"{key}_us"] = float(value)
    if "calls" in samples.info:
        out["qpu_calls"] = float(len(samples.info["calls"]))
    return out


#: MLflow keeps a tag value of at most this many characters.
TAG_LIMIT = 5000


def _problem_tags(samples: Samples) -> dict[str, str]:
    """``problem_ids`` (as many as fit a tag; all of them are in ``calls.json``) and ``problem_label``."""
    ids = list(samples.info.get("problem_ids") or ())
    tags: dict[str, str] = {}
    if ids:
        text = ",".join(ids)
        if len(text) > TAG_LIMIT:
            kept = text[: TAG_LIMIT - 40].rsplit(",", 1)[0]
            text = f"{kept},… (+{len(ids) - kept.count(',') - 1} more in calls.json)"
        tags["problem_ids"] = text
    label = samples.info.get("problem_label")
    if label:
        tags["problem_label"] = label if isinstance(label, str) else ",".join(label)
    return tags


def bootstrap_of(cfg) -> Bootstrap:
    return Bootstrap(level=cfg.metrics.ci_level, resamples=cfg.metrics.bootstrap_resamples, seed=cfg.metrics.seed)


def finish(rec: RunRecorder, record: Record, timer: StageTimer) -> dict[str, float]:
    values = {**record.values, **timer.seconds}
    rec.set_tags(record.tags)
    rec.log_metrics(values)
    log.info(
        "result: p=%s  T99=%s us  best delay %s / optimum %s  (device %s, reference %s)",
        _fmt(values.get("success_probability")),
        _fmt(values.get("t99_us")),
        _fmt(values.get("best_total_delay")),
        _fmt(values.get("optimal_total_delay")),
        record.tags.get("device_kind", "?"),
        record.tags.get("reference"),
    )
    return values


def _fmt(v: float | None) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    return f"{v:.4g}"


# ----------------------------------------------------------------------------- the task


@TASKS.register("pipeline", schema=PipelineConfig, check=check, samples=True)
def run(cfg, rec: RunRecorder, *, solver=None) -> dict[str, float]:
    """The task; ``solver``: the job's solver, already opened (the CLI opens it before the run, so
    that a device that refuses the job leaves no run behind); opened and closed here when not given."""
    if solver is not None:
        return _run(cfg, rec, solver)
    solver = SOLVERS.get(cfg.solver.name)(cfg.solver, schedule=getattr(cfg, "schedule", None))
    try:
        solver.open(embedding=cfg.embedding)
        return _run(cfg, rec, solver)
    finally:
        solver.close()


def _run(cfg, rec: RunRecorder, solver) -> dict[str, float]:
    timer = StageTimer()
    cache = DiskCache(cfg.cache_dir)
    emb_cfg = cfg.embedding
    rec.set_tags({"device_kind": solver.device_kind, "solver": solver.name, **solver.tags()})
    schedule = solver.schedule_record() if solver.annealer else None
    if schedule is not None:
        rec.log_params({"schedule_points": json.dumps(schedule["points"])})
        rec.log_json(schedule, "schedule.json")
        log.info(
            "schedule %s: %s, %.6g us in all",
            schedule["kind"],
            " ".join(f"({t:g}, {s:g})" for t, s in schedule["points"]),
            schedule["duration_us"],
        )

    with timer("instance"):
        instance = make_instance(cfg.instance, cfg.dataset, cache)
    log_instance(rec, cfg, instance)
    log.info("instance %s: %d flights, %d conflicts", instance.name, instance.num_flights, instance.num_conflicts)

    with timer("qubo"):
        qubo, qubo_notes = make_qubo(instance, cfg, cache)
    log.info(
        "QUBO (%s): %d logical qubits (%d ancillas), %d couplers",
        qubo.encoding.name,
        qubo.num_logical_qubits,
        qubo.num_ancillas,
        qubo.num_couplers,
    )

    # Before the exact stage: on a device, a problem that does not fit stops the job at once.
    embedding: Embedding | None = None
    target: Target | None = None
    hit = False
    if embeds(solver, emb_cfg):
        with timer("embedding"):
            target = make_target_for(emb_cfg, solver.target)
            embedding, hit = make_embedding(qubo, emb_cfg, target, cache)
        log.info(
            "embedding on %s (%s): %s, %d physical qubits%s",
            target.name,
            emb_cfg.strategy,
            embedding.status,
            embedding.physical_qubits,
            " (cached)" if hit else "",
        )
        if solver.opens_device and not embedding.ok:
            tries = (
                f"{emb_cfg.tries} tries of {emb_cfg.timeout_s:g} s"
                if emb_cfg.strategy == "minorminer"
                else "its one try"
            )
            raise UserError(
                f"the problem ({qubo.num_logical_qubits} logical qubits, {qubo.num_couplers} couplers) does "
                f"not fit {target.name}'s working graph ({target.graph.number_of_nodes()} qubits): "
                f"embedding={emb_cfg.strategy} found no embedding in {tries}"
            )
        rec.log_json(embedding.to_dict(), "embedding.json")
    else:
        log.info(
            "embedding skipped: solver=%s samples the logical QUBO (embedding.measure=true embeds it for its sizes)",
            solver.name,
        )

    with timer("exact"):
        reference = make_reference(qubo, cfg.task, cache)
    log.info("exact: %s, total delay %s, reference %s", reference.status, reference.total_delay, reference.label)
    record = common_record(instance, qubo, reference, qubo_notes)
    record.tags.update(device_kind=solver.device_kind, solver=solver.name)
    if embedding is None:
        record.tags["embedding_status"] = "skipped"
    else:
        record.tags.update(
            embedding_status=embedding.status,
            embedding_cache="hit" if hit else "miss",
            target=target.name,
            target_removed_qubits=str(len(target.removed)),
        )
        record.values.update(_embedding_metrics(embedding))
    if schedule is not None:
        record.tags["schedule"] = schedule["kind"]
        record.values["schedule_duration_us"] = schedule["duration_us"]
    if solver.reverse():
        with timer("initial_state"):
            solver.initial_state = make_initial_state(qubo, reference, cfg)
        record.tags["initial_state"] = cfg.schedule.initial_state
        record.values["initial_state_energy"] = float(qubo.bqm.energy(solver.initial_state))
        log.info(
            "reverse anneal from the %s state, energy %.6g",
            cfg.schedule.initial_state,
            record.values["initial_state_energy"],
        )

    chain_strength = None
    if embedding is not None and embedding.ok:
        chain_strength = _chain_strength(qubo, embedding, target, emb_cfg)
        record.values.update(embedded_values(qubo, embedding, target, chain_strength))
    if cfg.task.compare_targets and embedding is not None:  # check() refused them without one
        record.values.update(_per_target(qubo, embedding, target, emb_cfg))
        for name in cfg.task.compare_targets:
            if name == target.name:
                continue
            with timer("embedding"):
                other = make_target_for(emb_cfg, name=name)
                emb_other, _ = make_embedding(qubo, emb_cfg, other, cache)
            record.values.update(_per_target(qubo, emb_other, other, emb_cfg))
            log.info("also on %s: %s, %d physical qubits", name, emb_other.status, emb_other.physical_qubits)

    samples: Samples | None = None
    if solver.embedded and not embedding.ok:
        record.tags["sampling"] = "skipped: no embedding"
        log.warning("no embedding found on %s; sampling skipped", target.name)
    else:
        estimate = solver.estimate_access_time_us(embedding.physical_qubits) if solver.embedded else None
        if estimate is not None:
            record.values["qpu_access_time_estimate_us"] = estimate
            log.info(
                "%s: %d call(s), estimated QPU access time %.3f s", target.name, len(solver.calls()), estimate / 1e6
            )
        solver.label = getattr(cfg.solver, "label", None) or f"atmexp run {rec.run_id} ({instance.name})"
        with timer("sampling"):
            samples = sample(
                solver,
                qubo.bqm,
                target=target,
                chains=embedding.chains if embedding is not None else None,
                chain_strength=chain_strength,
                chain_break=emb_cfg.chain_break,
                qubo=qubo,
            )
        rec.log_json(samples_blob(samples.sampleset), "samples.json.gz", compress=True)
        if samples.raw is not None:
            rec.log_json(samples_blob(samples.raw), "raw_samples.json.gz", compress=True)
        if samples.info.get("emulator"):
            rec.log_json(samples.info["emulator"], "emulator.json")
        if samples.info.get("problem_ids"):
            rec.log_json(samples.info["calls"], "calls.json")
        with timer("metrics"):
            metrics = evaluate(qubo, reference.energy, samples, bootstrap=bootstrap_of(cfg))
        record.values.update(metrics.values, **_device_values(samples))
        record.tags.update(metrics.tags, **_problem_tags(samples))
    outcome = model_outcome(instance, qubo, reference, samples, getattr(cfg, "model", None))
    record.values.update(outcome.values)
    record.tags.update(outcome.tags)
    return finish(rec, record, timer)
