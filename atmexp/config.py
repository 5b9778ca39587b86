"""Structured configs (Hydra's ConfigStore) and the semantic validation that runs before any work.

Each config group in ``conf/`` has a dataclass schema here, stored as ``<group>/<option>_schema``;
the group's YAML files extend it (``defaults: [<option>_schema]``). A wrong type or an unknown key
therefore fails while Hydra composes the config. :func:`validate` then checks what types cannot
say (``delay_step`` divides ``max_delay``, names are among those listed, ...) and raises
:class:`~atmexp.errors.UserError` with a one-line message naming the key and the allowed values.

Only this module and ``cli.py`` / ``callbacks.py`` know about Hydra; stages take plain arguments.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from atmexp.errors import UserError

TASKS: tuple[str, ...] = (
    "pipeline", "embed", "validity_map", "discretization", "dataset_stats", "generate_day", "report",
)
DISCRETIZATION_PARTS: tuple[str, ...] = ("grid", "d0max", "i60")
INSTANCE_KINDS: tuple[str, ...] = ("random", "file", "component")
ON_ERROR: tuple[str, ...] = ("raise", "skip")
CLUSTER_RULES: tuple[str, ...] = ("study", "strict")
DELAY_SCALES: tuple[str, ...] = ("normalized", "minutes")
PENALTY_STRATEGIES: tuple[str, ...] = ("unit", "certified", "from_map")
EMBEDDING_STRATEGIES: tuple[str, ...] = ("minorminer", "clique", "fixed")
TARGETS: tuple[str, ...] = ("chimera_c12", "chimera_c16", "pegasus_p16", "zephyr_z15", "solver_properties")
CHAIN_STRENGTH_MODES: tuple[str, ...] = ("absolute", "relative", "uniform_torque_compensation")
CHAIN_BREAKS: tuple[str, ...] = ("minimize_energy", "majority_vote", "discard")
SOLVERS: tuple[str, ...] = (
    "sa", "tabu", "steepest_descent", "embedded_sa", "qpu_emulator", "dwave_qpu", "replay",
)
NOISE_REFRESH: tuple[str, ...] = ("programming", "read", "call")
INSTANCE_FILE_FORMATS: tuple[str, ...] = ("auto", "hdf5", "json")


def project_root() -> Path:
    """The checkout that holds ``conf/`` (``ATMEXP_HOME`` overrides); outputs live under it."""
    env = os.environ.get("ATMEXP_HOME")
    if env:
        return Path(env).resolve()
    here = Path(__file__).resolve().parents[1]
    if (here / "conf").is_dir():
        return here
    return Path.cwd().resolve()


def config_dir() -> Path:
    return project_root() / "conf"


# ----------------------------------------------------------------------------- schemas


@dataclass
class TaskConfig:
    """One experiment end to end. The exact stages stop after ``exact_timeout_s`` (then the run
    records the bound reached); the QUBO minimum is computed exactly up to
    ``qubo_exact_max_variables`` when the penalty weights are not certified."""

    name: str = "pipeline"
    exact_timeout_s: float = 600.0
    qubo_exact_max_variables: int = 60


@dataclass
class EmbedTaskConfig:
    """Instance → QUBO → embedding only; logs qubit counts over every embedding try."""

    name: str = "embed"


@dataclass
class ValidityMapTaskConfig:
    """Validity of (λ_encoding, λ_conflict) over ``penalty.map_lambdas`` per Δ_d in ``delay_steps``
    (empty: ``discretization.delay_step``), in parallel over ``workers`` processes."""

    name: str = "validity_map"
    delay_steps: list[int] = field(default_factory=list)
    workers: int = 2
    timeout_s: Optional[float] = 600.0


@dataclass
class DiscretizationTaskConfig:
    """The study's discretisation study (Figs. 8–10) with exact optima; ``parts`` ⊆ grid, d0max, i60.

    grid: minimum total delay of the configured instance for every Δ_d in ``delay_steps`` that
    divides a d_max in ``max_delays``; d0max: tdc_min and d0_max of every non-trivial component at
    d_max = ``d0max_instances_max_delay``; i60: every component at d_max = ``i60_max_delay`` for
    Δ_d in ``i60_delay_steps``. Exact solves run over ``workers`` processes, ``timeout_s`` each.
    """

    name: str = "discretization"
    parts: list[str] = field(default_factory=lambda: ["grid", "d0max", "i60"])
    delay_steps: list[int] = field(default_factory=lambda: [1, 2, 3, 6, 9, 18])
    max_delays: list[int] = field(default_factory=lambda: [3, 6, 9, 12, 18, 24, 36])
    d0max_instances_max_delay: int = 18
    i60_max_delay: int = 60
    i60_delay_steps: list[int] = field(default_factory=lambda: [1, 4, 12, 20, 30, 60])
    workers: int = 2
    timeout_s: float = 600.0


@dataclass
class ReportTaskConfig:
    """One HTML page from the latest parent run of each experiment (all of conf/experiment/ when
    ``experiments`` is empty), written to ``output`` and logged as an artifact."""

    name: str = "report"
    experiments: list[str] = field(default_factory=list)
    output: str = MISSING


@dataclass
class DatasetStatsTaskConfig:
    """The study's Section III statistics at each d_max in ``max_delays``."""

    name: str = "dataset_stats"
    max_delays: list[int] = field(default_factory=lambda: [6, 9, 12, 15, 18, 24, 36, 48, 60])
    treewidth_exact_limit: int = 16
    workers: Optional[int] = None


@dataclass
class GenerateDayTaskConfig:
    """Regenerate the synthetic day (``dataset.generator``) and write it to ``output``."""

    name: str = "generate_day"
    output: str = MISSING


@dataclass
class GeneratorConfig:
    seed: int = 0
    num_flights: int = 984


@dataclass
class DatasetConfig:
    """A day of trajectories in TrajDataV2 format (plain or .gz).

    ``on_error``: raise (stop at the first bad row, naming file, line and field) or skip (drop bad
    rows and flights, log and record how many). ``cluster_rule``: study | strict (MODEL.md §2).
    """

    name: str = "trajdata"
    path: str = MISSING
    on_error: str = "raise"
    cluster_rule: str = "study"


@dataclass
class SyntheticDatasetConfig(DatasetConfig):
    """The shipped synthetic North Atlantic day and the generator settings that made it."""

    name: str = "synthetic_nat"
    generator: GeneratorConfig = field(default_factory=GeneratorConfig)


@dataclass
class RandomInstanceConfig:
    """A seeded random instance: N_f flights, N_c conflicts between random pairs.

    Each conflict gets Δ_min uniform in [−time_window, time_window]; a parallel conflict (with
    probability ``parallel_fraction``) spans Δ_max − Δ_min uniform in [1, max_spread].
    """

    kind: str = "random"
    num_flights: int = 8
    num_conflicts: int = 12
    time_window: int = 12
    max_spread: int = 6
    parallel_fraction: float = 0.3
    connected: bool = True
    seed: int = 0


@dataclass
class FileInstanceConfig:
    """An instance file: the study's HDF5 layout (``Instance`` or ``atm-instance``) or JSON."""

    kind: str = "file"
    path: str = MISSING
    format: str = "auto"


@dataclass
class ComponentInstanceConfig:
    """A connected component of the dataset's conflict graph at d_max = ``max_delay``.

    Chosen by ``index`` (components numbered by ascending (size, sorted flights)); or by ``rank``,
    the rank-th non-trivial component with at most ``max_flights`` flights and ``max_conflicts``
    conflicts (what a sweep over "the instances of I_18" uses); or, when both are null, as the
    non-trivial component nearest to (``num_flights``, ``num_conflicts``).
    """

    kind: str = "component"
    max_delay: int = 18
    index: Optional[int] = None
    rank: Optional[int] = None
    max_flights: Optional[int] = None
    max_conflicts: Optional[int] = None
    num_flights: Optional[int] = None
    num_conflicts: Optional[int] = None


@dataclass
class DiscretizationConfig:
    """Departure delays d_i ∈ {0, Δ_d, …, d_max}: ``delay_step`` = Δ_d, ``max_delay`` = d_max."""

    delay_step: int = 6
    max_delay: int = 18


@dataclass
class PenaltyConfig:
    """f = λ_delay·f_delay + λ_encoding·f_encoding + λ_conflict·f_conflict (MODEL.md §4).

    ``strategy``: unit (``encoding``/``conflict`` as given) | certified (smallest weights the
    sufficient bound proves valid, plus ``margin`` of one delay step's energy) | from_map (smallest
    valid weights of the instance's validity map over ``map_lambdas`` on both axes).
    """

    strategy: str = "unit"
    encoding: float = 1.0
    conflict: float = 1.0
    delay: float = 1.0
    delay_scale: str = "normalized"
    margin: float = 0.01
    map_lambdas: list[float] = field(default_factory=lambda: [round(0.125 * k, 3) for k in range(1, 21)])
    map_refine_steps: int = 6


@dataclass
class EmbeddingConfig:
    """Minor embedding onto a D-Wave hardware graph.

    ``strategy``: minorminer (``tries`` seeded tries of ``timeout_s`` each, fewest physical qubits
    kept) | clique (busclique) | fixed (load ``path``). The target may lose qubits: ``target_yield``
    keeps that share (drawn with ``target_seed``), ``faulty_qubits`` lists dead ones, and
    ``target=solver_properties`` reads a saved solver-properties JSON (``properties_file``).

    ``chain_strength`` is the magnitude of the chain coupling, J_F = −chain_strength: in
    ``absolute`` mode in Ising units, in ``relative`` mode in units of the largest |coefficient| of
    the embedded Ising model (the study's units), and in ``uniform_torque_compensation`` mode it
    is that method's prefactor (dwave-system's default 1.414).
    """

    strategy: str = "minorminer"
    target: str = "chimera_c16"
    tries: int = 5
    timeout_s: float = 60.0
    seed: int = 0
    path: Optional[str] = None
    target_yield: Optional[float] = None
    faulty_qubits: list[int] = field(default_factory=list)
    target_seed: int = 0
    properties_file: Optional[str] = None
    chain_strength: float = 1.0
    chain_strength_mode: str = "absolute"
    chain_break: str = "minimize_energy"
    cache: bool = True


@dataclass
class SolverConfig:
    """A sampler on the logical QUBO or, for embedded solvers, on the embedded problem.

    ``anneal_time_us`` is the per-read anneal time T_anneal behind T99 (annealers only).
    """

    name: str = "sa"
    num_reads: int = 1000
    anneal_time_us: float = 20.0
    seed: int = 0


@dataclass
class SASolverConfig(SolverConfig):
    name: str = "sa"
    num_sweeps: int = 1000


@dataclass
class TabuSolverConfig(SolverConfig):
    name: str = "tabu"
    num_reads: int = 100
    timeout_ms: int = 20


@dataclass
class SteepestDescentSolverConfig(SolverConfig):
    name: str = "steepest_descent"


@dataclass
class EmbeddedSASolverConfig(SolverConfig):
    name: str = "embedded_sa"
    num_sweeps: int = 1000
    num_gauges: int = 0


@dataclass
class EmulatorSolverConfig(SolverConfig):
    """The offline QPU emulator (atmexp.solvers.emulator): auto-scaling, control noise σ in
    hardware units, a finite-temperature anneal with chain-aware cluster moves, a timing model."""

    name: str = "qpu_emulator"
    num_reads: int = 10000
    num_gauges: int = 0
    noise_h_sigma: float = 1.0 / 30.0
    noise_j_sigma: float = 1.0 / 30.0
    noise_refresh: str = "programming"
    reads_per_programming: int = 100
    sweeps_per_us: float = 10.0
    beta_start: float = 0.1
    beta_end: float = 8.0
    cluster_moves: bool = True
    batch_size: int = 256


@dataclass
class QpuSolverConfig(SolverConfig):
    """A real D-Wave QPU (credentials from dwave-cloud-client's config or DWAVE_API_TOKEN)."""

    name: str = "dwave_qpu"
    num_reads: int = 10000
    num_gauges: int = 0
    qpu_solver: Optional[str] = None
    profile: Optional[str] = None


@dataclass
class ReplaySolverConfig:
    """Re-analyse the samples saved by an earlier run (offline), e.g. with another chain break."""

    name: str = "replay"
    run_id: str = MISSING
    tracking_uri: Optional[str] = None


@dataclass
class MetricsConfig:
    """Bootstrap intervals over reads: percentile, at ``ci_level``."""

    ci_level: float = 0.95
    bootstrap_resamples: int = 2000
    seed: int = 0


@dataclass
class TrackingConfig:
    """MLflow tracking store. ``uri`` defaults to SQLite under ``<project root>/outputs``."""

    uri: str = MISSING
    experiment: str = "atmexp"
    artifact_location: Optional[str] = None
    run_name: Optional[str] = None


@dataclass
class AggregateConfig:
    """How a sweep's parent run aggregates its children (see ``atmexp.aggregation``)."""

    group_by: list[str] = field(default_factory=list)
    metrics: list[str] = field(default_factory=list)
    figure: Optional[str] = None
    options: dict[str, Any] = field(default_factory=dict)


@dataclass
class Config:
    task: Any = MISSING
    dataset: Any = MISSING
    instance: Any = MISSING
    discretization: Any = MISSING
    penalty: Any = MISSING
    embedding: Any = MISSING
    solver: Any = MISSING
    metrics: Any = MISSING
    tracking: Any = MISSING
    cache_dir: Optional[str] = None
    aggregate: Optional[AggregateConfig] = None


_SCHEMAS: dict[str, dict[str, type]] = {
    "task": {"pipeline": TaskConfig, "embed": EmbedTaskConfig, "validity_map": ValidityMapTaskConfig,
             "discretization": DiscretizationTaskConfig, "report": ReportTaskConfig, "dataset_stats": DatasetStatsTaskConfig, "generate_day": GenerateDayTaskConfig},
    "dataset": {"synthetic_nat": SyntheticDatasetConfig, "trajdata": DatasetConfig},
    "instance": {"random": RandomInstanceConfig, "file": FileInstanceConfig, "component": ComponentInstanceConfig},
    "discretization": {"default": DiscretizationConfig},
    "penalty": {"unit": PenaltyConfig, "certified": PenaltyConfig, "from_map": PenaltyConfig},
    "embedding": {"minorminer": EmbeddingConfig, "clique": EmbeddingConfig, "fixed": EmbeddingConfig},
    "solver": {
        "sa": SASolverConfig,
        "tabu": TabuSolverConfig,
        "steepest_descent": SteepestDescentSolverConfig,
        "embedded_sa": EmbeddedSASolverConfig,
        "qpu_emulator": EmulatorSolverConfig,
        "dwave_qpu": QpuSolverConfig,
        "replay": ReplaySolverConfig,
    },
    "metrics": {"default": MetricsConfig},
    "tracking": {"local": TrackingConfig, "server": TrackingConfig},
}


def register_configs() -> None:
    """Store every schema in Hydra's ConfigStore (idempotent)."""
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    for group, options in _SCHEMAS.items():
        for option, node in options.items():
            cs.store(group=group, name=f"{option}_schema", node=node)


def register_resolvers() -> None:
    if not OmegaConf.has_resolver("project_root"):
        OmegaConf.register_new_resolver("project_root", lambda: str(project_root()))


# ----------------------------------------------------------------------------- fingerprints

# Keys that say where and how a job is recorded, not what it computes.
NON_RESULT_KEYS: tuple[str, ...] = ("tracking", "force", "aggregate", "hydra")


def job_fingerprint(config: dict) -> str:
    """sha256 of the canonical resolved config minus the keys in :data:`NON_RESULT_KEYS`."""
    from atmexp.fingerprint import fingerprint

    return fingerprint({k: v for k, v in config.items() if k not in NON_RESULT_KEYS})


# ----------------------------------------------------------------------------- validation


def _choice(key: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise UserError(f"{key}={value!r} is not allowed; allowed values: {', '.join(allowed)}")


def _at_least(key: str, value: float, low: float) -> None:
    if value < low:
        raise UserError(f"{key}={value} must be >= {low}")


def _positive(key: str, value: float) -> None:
    if not value > 0:
        raise UserError(f"{key}={value} must be > 0")


def _missing(cfg: DictConfig, key: str, hint: str) -> None:
    if OmegaConf.is_missing(cfg, key.split(".")[-1]):
        raise UserError(f"{key} is required: {hint}")


def validate(cfg: DictConfig) -> None:
    """Semantic checks on a composed config; raises :class:`UserError` on the first violation."""
    for group in _SCHEMAS:
        if group not in cfg or OmegaConf.is_missing(cfg, group):
            raise UserError(f"config group {group!r} is missing; options: {', '.join(_SCHEMAS[group])}")

    _choice("task.name", cfg.task.name, TASKS)
    if cfg.task.name == "dataset_stats":
        if not cfg.task.max_delays:
            raise UserError("task.max_delays must list at least one d_max")
        for d in cfg.task.max_delays:
            _at_least("task.max_delays[]", d, 0)
    if cfg.task.name == "validity_map":
        for step in cfg.task.delay_steps:
            if cfg.discretization.max_delay % step:
                raise UserError(f"task.delay_steps: {step} does not divide discretization.max_delay={cfg.discretization.max_delay}")
        _at_least("task.workers", cfg.task.workers, 1)
    if cfg.task.name == "discretization":
        for part in cfg.task.parts:
            _choice("task.parts[]", part, DISCRETIZATION_PARTS)
        for step in cfg.task.i60_delay_steps:
            if cfg.task.i60_max_delay % step:
                raise UserError(f"task.i60_delay_steps: {step} does not divide task.i60_max_delay={cfg.task.i60_max_delay}")
        _at_least("task.workers", cfg.task.workers, 1)
    if cfg.task.name == "generate_day":
        _missing(cfg.task, "task.output", "give task.output=/path/to/day.trajdata.gz")

    ds = cfg.dataset
    _choice("dataset.on_error", ds.on_error, ON_ERROR)
    _choice("dataset.cluster_rule", ds.cluster_rule, CLUSTER_RULES)
    _missing(ds, "dataset.path", "give dataset.path=/path/to/day.trajdata(.gz)")
    needs_dataset = cfg.task.name == "dataset_stats" or cfg.instance.kind == "component" or (
        cfg.task.name == "discretization" and bool({"d0max", "i60"} & set(cfg.task.parts)))
    if needs_dataset and not Path(ds.path).is_file():
        hint = " (regenerate it with: atmexp task=generate_day task.output=...)" if ds.name == "synthetic_nat" else ""
        raise UserError(f"dataset.path={ds.path!r}: no such file{hint}")

    inst = cfg.instance
    _choice("instance.kind", inst.kind, INSTANCE_KINDS)
    if inst.kind == "random":
        _at_least("instance.num_flights", inst.num_flights, 2)
        _at_least("instance.num_conflicts", inst.num_conflicts, 1)
        _at_least("instance.time_window", inst.time_window, 0)
        _at_least("instance.max_spread", inst.max_spread, 1)
        if not 0.0 <= inst.parallel_fraction <= 1.0:
            raise UserError(f"instance.parallel_fraction={inst.parallel_fraction} must be in [0, 1]")
        max_pairs = inst.num_flights * (inst.num_flights - 1) // 2
        if inst.connected and inst.num_conflicts < inst.num_flights - 1:
            raise UserError(
                f"instance.num_conflicts={inst.num_conflicts} is too few for a connected instance of "
                f"instance.num_flights={inst.num_flights}; give at least {inst.num_flights - 1} "
                "or instance.connected=false"
            )
        del max_pairs  # several conflicts may join one pair, so N_c is not bounded by the pairs
    elif inst.kind == "component":
        _at_least("instance.max_delay", inst.max_delay, 0)
        if inst.index is None and inst.rank is None and inst.num_flights is None and inst.num_conflicts is None:
            raise UserError(
                "instance=component needs instance.index, instance.rank, or instance.num_flights and/or "
                "instance.num_conflicts"
            )
        if inst.index is not None:
            _at_least("instance.index", inst.index, 0)
    elif inst.kind == "file":
        _missing(inst, "instance.path", "give instance.path=/path/to/instance.h5 (or .json)")
        _choice("instance.format", inst.format, INSTANCE_FILE_FORMATS)
        if not Path(inst.path).is_file():
            raise UserError(f"instance.path={inst.path!r}: no such file")

    disc = cfg.discretization
    _at_least("discretization.delay_step", disc.delay_step, 1)
    _at_least("discretization.max_delay", disc.max_delay, 1)
    if disc.max_delay % disc.delay_step:
        divisors = [d for d in range(1, disc.max_delay + 1) if disc.max_delay % d == 0]
        raise UserError(
            f"discretization.delay_step={disc.delay_step} must divide discretization.max_delay="
            f"{disc.max_delay}; allowed delay_step values: {', '.join(map(str, divisors))}"
        )

    pen = cfg.penalty
    _choice("penalty.strategy", pen.strategy, PENALTY_STRATEGIES)
    _choice("penalty.delay_scale", pen.delay_scale, DELAY_SCALES)
    _positive("penalty.encoding", pen.encoding)
    _positive("penalty.conflict", pen.conflict)
    _positive("penalty.delay", pen.delay)
    _positive("penalty.margin", pen.margin)
    lams = list(pen.map_lambdas)
    if not lams or any(v <= 0 for v in lams) or lams != sorted(set(lams)):
        raise UserError(f"penalty.map_lambdas={lams} must be positive and strictly increasing")

    emb = cfg.embedding
    _choice("embedding.strategy", emb.strategy, EMBEDDING_STRATEGIES)
    _choice("embedding.target", emb.target, TARGETS)
    _choice("embedding.chain_strength_mode", emb.chain_strength_mode, CHAIN_STRENGTH_MODES)
    _choice("embedding.chain_break", emb.chain_break, CHAIN_BREAKS)
    _at_least("embedding.tries", emb.tries, 1)
    _positive("embedding.timeout_s", emb.timeout_s)
    if emb.chain_strength <= 0:
        raise UserError(
            f"embedding.chain_strength={emb.chain_strength} must be > 0: it is the magnitude of the "
            "chain coupling, J_F = -chain_strength"
        )
    if emb.strategy == "fixed" and not emb.path:
        raise UserError("embedding=fixed needs embedding.path=/path/to/embedding.json")
    if emb.target_yield is not None and not 0.0 < emb.target_yield <= 1.0:
        raise UserError(f"embedding.target_yield={emb.target_yield} must be in (0, 1]")
    if emb.target == "solver_properties" and not emb.properties_file:
        raise UserError("embedding.target=solver_properties needs embedding.properties_file=/path/props.json")

    sol = cfg.solver
    _choice("solver.name", sol.name, SOLVERS)
    if sol.name == "replay":
        _missing(sol, "solver.run_id", "give solver.run_id=<the MLflow run id whose samples to re-analyse>")
    else:
        _at_least("solver.num_reads", sol.num_reads, 1)
        _positive("solver.anneal_time_us", sol.anneal_time_us)
        if "num_sweeps" in sol:
            _at_least("solver.num_sweeps", sol.num_sweeps, 1)
        if "timeout_ms" in sol:
            _at_least("solver.timeout_ms", sol.timeout_ms, 1)
        gauges = sol.get("num_gauges", 0)
        _at_least("solver.num_gauges", gauges, 0)
        if gauges and sol.num_reads % gauges:
            raise UserError(f"solver.num_gauges={gauges} must divide solver.num_reads={sol.num_reads}")
        if sol.name == "qpu_emulator":
            _choice("solver.noise_refresh", sol.noise_refresh, NOISE_REFRESH)
            _at_least("solver.reads_per_programming", sol.reads_per_programming, 1)
            _at_least("solver.noise_h_sigma", sol.noise_h_sigma, 0.0)
            _at_least("solver.noise_j_sigma", sol.noise_j_sigma, 0.0)
            _positive("solver.sweeps_per_us", sol.sweeps_per_us)
            if not 0 < sol.beta_start <= sol.beta_end:
                raise UserError(f"solver.beta_start={sol.beta_start} and solver.beta_end={sol.beta_end} "
                                "must satisfy 0 < beta_start <= beta_end")
            _at_least("solver.batch_size", sol.batch_size, 1)
        if sol.name == "dwave_qpu" and cfg.task.name == "pipeline":
            from atmexp.solvers.qpu import check_credentials

            check_credentials(sol.profile)

    met = cfg.metrics
    if not 0.0 < met.ci_level < 1.0:
        raise UserError(f"metrics.ci_level={met.ci_level} must be in (0, 1)")
    _at_least("metrics.bootstrap_resamples", met.bootstrap_resamples, 1)

    trk = cfg.tracking
    _missing(trk, "tracking.uri", "give tracking.uri=sqlite:////abs/path/mlflow.db or http://host:port")
    if not trk.experiment:
        raise UserError("tracking.experiment must be a non-empty name")
