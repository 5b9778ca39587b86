"""One entry point for every solver: logical BINARY samples plus how they were obtained.

``device_kind`` says what produced the samples: ``classical`` (a heuristic on the logical QUBO),
``simulated`` (a classical stand-in for the QPU on the embedded problem: the QPU emulator, or
simulated annealing through ``MockDWaveSampler``) or ``qpu`` (a real D-Wave solver).

T99 needs a time per read. For the QPU and its emulator it is the anneal time (the study's basis,
``t99_basis=anneal_time``); for classical heuristics, which anneal for no physical time, it is the
measured wall-clock time per read (``wall_time_per_read``). Wall-clock time to solution is kept
apart in every case (``tts99_wall_s``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import dimod

from atmexp.embedding.targets import Target
from atmexp.solvers.classical import sample_sa, sample_steepest_descent, sample_tabu
from atmexp.solvers.embedded import mock_sa_qpu, sample_embedded

LOGICAL = ("sa", "tabu", "steepest_descent")
EMBEDDED = ("embedded_sa", "qpu_emulator", "dwave_qpu")
SOLVERS = (*LOGICAL, *EMBEDDED, "replay")
SOLVER_DEVICE = {
    "sa": "classical",
    "tabu": "classical",
    "steepest_descent": "classical",
    "embedded_sa": "simulated",
    "qpu_emulator": "simulated",
    "dwave_qpu": "qpu",
}
EMBEDDED_SOLVERS = frozenset(EMBEDDED)
ANNEALERS = frozenset({"qpu_emulator", "dwave_qpu"})


@dataclass(frozen=True, eq=False)
class Samples:
    """A solver's output. ``raw`` is the device's physical sample set (embedded solvers only)."""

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


def emulator_for(target: Target, cfg, *, seed: int):
    from atmexp.solvers.emulator import QpuEmulatorSampler

    return QpuEmulatorSampler(
        target.graph,
        topology_type=target.family,
        topology_shape=list(target.shape),
        noise_h_sigma=cfg.noise_h_sigma,
        noise_j_sigma=cfg.noise_j_sigma,
        noise_refresh=cfg.noise_refresh,
        reads_per_programming=cfg.reads_per_programming,
        sweeps_per_us=cfg.sweeps_per_us,
        beta_range=(cfg.beta_start, cfg.beta_end),
        cluster_moves=cfg.cluster_moves,
        batch_size=cfg.batch_size,
        seed=seed,
    )


def sample_logical(bqm: dimod.BinaryQuadraticModel, cfg) -> Samples:
    """``cfg`` is the solver config (name, num_reads, seed and the solver's own settings)."""
    t0 = time.perf_counter()
    if cfg.name == "sa":
        ss = sample_sa(bqm, num_reads=cfg.num_reads, num_sweeps=cfg.num_sweeps, seed=cfg.seed)
    elif cfg.name == "tabu":
        ss = sample_tabu(bqm, num_reads=cfg.num_reads, timeout_ms=cfg.timeout_ms, seed=cfg.seed)
    elif cfg.name == "steepest_descent":
        ss = sample_steepest_descent(bqm, num_reads=cfg.num_reads, seed=cfg.seed)
    else:
        raise ValueError(f"{cfg.name!r} is not a logical solver; those are {', '.join(LOGICAL)}")
    wall = time.perf_counter() - t0
    return Samples(ss, cfg.name, SOLVER_DEVICE[cfg.name], cfg.num_reads, wall, wall * 1e6 / cfg.num_reads,
                   "wall_time_per_read")


def sample_on_device(
    bqm: dimod.BinaryQuadraticModel,
    cfg,
    *,
    device: dimod.Sampler | None,
    target: Target,
    chains: dict,
    chain_strength: float,
    chain_break: str,
) -> Samples:
    """Embedded sampling with solver ``cfg.name``; ``device`` is the opened QPU for dwave_qpu."""
    params: dict = {}
    if cfg.name == "embedded_sa":
        child = mock_sa_qpu(target, num_sweeps=cfg.num_sweeps, seed=cfg.seed)
    elif cfg.name == "qpu_emulator":
        child = emulator_for(target, cfg, seed=cfg.seed)
        params["annealing_time"] = cfg.anneal_time_us
    elif cfg.name == "dwave_qpu":
        child = device
        params["annealing_time"] = cfg.anneal_time_us
    else:
        raise ValueError(f"{cfg.name!r} is not an embedded solver; those are {', '.join(EMBEDDED)}")
    t0 = time.perf_counter()
    out = sample_embedded(bqm, child, chains=chains, chain_strength=chain_strength, chain_break=chain_break,
                          num_reads=cfg.num_reads, num_gauges=cfg.num_gauges, gauge_seed=cfg.seed, **params)
    wall = time.perf_counter() - t0
    annealer = cfg.name in ANNEALERS
    return Samples(
        sampleset=out.logical,
        solver=cfg.name,
        device_kind=SOLVER_DEVICE[cfg.name],
        total_reads=cfg.num_reads,
        wall_s=wall,
        time_per_read_us=cfg.anneal_time_us if annealer else wall * 1e6 / cfg.num_reads,
        t99_basis="anneal_time" if annealer else "wall_time_per_read",
        chain_strength=chain_strength,
        raw=out.raw,
        info={k: v for k, v in out.raw.info.items() if k in ("timing", "emulator", "problem_id", "problem_label")},
    )
