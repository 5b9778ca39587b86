"""Sampling with any configured solver: logical BINARY samples plus how they were obtained.

T99 needs a time per read. For the QPU and its emulator (``annealer``) it is the anneal time (the
study's basis, ``t99_basis=anneal_time``) as the device reports it, ``qpu_anneal_time_per_sample``
of the answer's timing (the emulator reports it from its timing model, a QPU from the hardware),
so both compute T99 the same way; for classical heuristics, which anneal for no physical time, it
is the measured wall-clock time per read (``wall_time_per_read``). Wall-clock time to solution is
kept apart in every case (``tts99_wall_s``).

An embedded annealer's sample set may come from several device calls (gauges, or reads split over
calls); ``info["calls"]`` keeps each call's report (:meth:`~atmexp.solvers.embedded.CallRecorder.calls`),
``info["timing"]`` their sum (per-read fields: the reads-weighted mean) and ``info["scaling"]`` the
first call's auto-scaling.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import dimod

from atmexp.solvers.base import Solver


@dataclass(frozen=True, eq=False)
class Samples:
    """A solver's output. ``raw`` is the device's physical sample set and ``chains`` the embedding
    it was sampled through (logical variable → physical qubits), both for embedded solvers only."""

    sampleset: dimod.SampleSet
    solver: str
    device_kind: str
    total_reads: int
    wall_s: float
    time_per_read_us: float
    t99_basis: str
    chain_strength: float | None = None
    raw: dimod.SampleSet | None = None
    info: dict = field(default_factory=dict)
    chains: dict | None = None
    sweeps_per_read: float | None = None


def sample(
    solver: Solver,
    bqm: dimod.BinaryQuadraticModel,
    *,
    target=None,
    chains: dict | None = None,
    chain_strength: float | None = None,
    chain_break: str | None = None,
    qubo=None,
) -> Samples:
    """Sample ``bqm`` with ``solver``: directly, or through ``chains`` on ``target`` when the solver
    samples the embedded problem (see :func:`atmexp.solvers.embedded.sample_embedded`), or, for a
    solver that reads the problem itself (``samples_problem``), ``qubo`` (the
    :class:`~atmexp.qubo.model.Qubo` whose ``bqm`` this is). A device's failure the user can act on
    is raised as :class:`~atmexp.errors.UserError` (``solver.user_error``)."""
    from atmexp.solvers.embedded import sample_embedded

    cfg = solver.cfg
    sampler = solver.sampler(target if solver.embedded else None)
    if solver.embedded:
        import dwave.system  # noqa: F401  (its import takes seconds: not part of the sampling time)
    t0 = time.perf_counter()
    if solver.embedded:
        params = solver.parameters()
        if cfg.num_gauges and "chains" in (getattr(sampler, "parameters", None) or {}):
            # A gauge flips the sign of some chain couplings, which hides the chains from a device
            # that finds them from the couplings (the emulator): give them instead.
            params["chains"] = [list(c) for c in chains.values()]
        try:
            out = sample_embedded(
                bqm,
                sampler,
                chains=chains,
                chain_strength=chain_strength,
                chain_break=chain_break,
                num_reads=cfg.num_reads,
                num_gauges=cfg.num_gauges,
                gauge_seed=cfg.seed,
                max_reads_per_call=solver.max_reads_per_call,
                device_parameters=params,
                initial_state=solver.initial_state if solver.reverse() else None,
            )
        except Exception as exc:
            err = solver.user_error(exc)
            if err is None:
                raise
            raise err from None
        logical, raw = out.logical, out.raw
        info = call_info(out.calls, emulator=out.emulator) if solver.annealer else {}
    elif solver.samples_problem:
        if qubo is None:
            raise ValueError(f"solver {solver.name} samples the problem: pass its qubo")
        logical = sampler.sample_qubo(qubo, num_reads=cfg.num_reads, seed=cfg.seed, **solver.parameters())
        raw, info = None, {}
    else:
        logical = sampler.sample(bqm, num_reads=cfg.num_reads, seed=cfg.seed, **solver.parameters())
        raw, info = None, {}
    wall = time.perf_counter() - t0
    if solver.annealer:
        if "qpu_anneal_time_per_sample" not in info.get("timing", {}):
            raise RuntimeError(f"solver {solver.name} reported no qpu_anneal_time_per_sample: T99 needs it")
        per_read = float(info["timing"]["qpu_anneal_time_per_sample"])
    else:
        per_read = wall * 1e6 / cfg.num_reads
    return Samples(
        sampleset=logical,
        solver=solver.name,
        device_kind=solver.device_kind,
        total_reads=cfg.num_reads,
        wall_s=wall,
        time_per_read_us=per_read,
        t99_basis="anneal_time" if solver.annealer else "wall_time_per_read",
        chain_strength=chain_strength if solver.embedded else None,
        raw=raw,
        info=info,
        chains=dict(chains) if solver.embedded and chains else None,
        sweeps_per_read=solver.sweeps_per_read(info if info else raw.info if raw is not None else logical.info),
    )


#: Timing fields of one read; the others are a call's totals.
PER_READ_TIMING = ("qpu_anneal_time_per_sample", "qpu_readout_time_per_sample", "qpu_delay_time_per_sample")


def call_info(calls, *, emulator: dict | None = None) -> dict:
    """``Samples.info`` of an embedded annealer from its device calls (module docstring).

    >>> info = call_info([{"num_reads": 3, "problem_id": "a", "timing": {"qpu_access_time": 10.0,
    ...                     "qpu_anneal_time_per_sample": 20.0}},
    ...                   {"num_reads": 1, "problem_id": "b", "timing": {"qpu_access_time": 5.0,
    ...                     "qpu_anneal_time_per_sample": 40.0}}])
    >>> info["timing"], info["problem_ids"]
    ({'qpu_access_time': 15.0, 'qpu_anneal_time_per_sample': 25.0}, ['a', 'b'])
    """
    calls = [dict(c) for c in calls]
    info: dict = {"calls": calls, "problem_ids": [c["problem_id"] for c in calls if "problem_id" in c]}
    timed = [c for c in calls if isinstance(c.get("timing"), dict)]
    if timed:
        reads = sum(c["num_reads"] for c in timed)
        keys = [k for k in timed[0]["timing"] if all(isinstance(c["timing"].get(k), (int, float)) for c in timed)]
        info["timing"] = {
            k: (
                sum(c["timing"][k] * c["num_reads"] for c in timed) / reads
                if k in PER_READ_TIMING
                else float(sum(c["timing"][k] for c in timed))
            )
            for k in keys
        }
    labels = sorted({c["problem_label"] for c in calls if c.get("problem_label")})
    if labels:
        info["problem_label"] = labels[0] if len(labels) == 1 else labels
    scaled = [c for c in calls if "auto_scale_factor" in c]
    if scaled:
        info["scaling"] = {k: scaled[0][k] for k in ("auto_scale_factor", "c_max_programmed")}
    if emulator:
        info["emulator"] = emulator
    return info
