"""The pipeline's stages built from a run's config: encoding, grid, model problem, QUBO, exact
reference, hardware target, embedding, and a reverse anneal's initial state.

Every task builds them here, so that a config means the same problem, QUBO, reference and target
in every task.
"""

from __future__ import annotations

from atmexp.cache import DiskCache
from atmexp.embedding.targets import Target, make_target
from atmexp.exact.reference import Reference, resolve_reference
from atmexp.instances.instance import Instance
from atmexp.qubo.encodings import ENCODINGS, Encoding
from atmexp.qubo.model import DelayGrid, Qubo, build_qubo
from atmexp.registry import Registry

#: Where a reverse anneal's initial state comes from (``schedule.initial_state``): each a function
#: ``(qubo, reference, cfg) → {variable: 0/1}``, the best read of its source on the logical QUBO.
INITIAL_STATES = Registry("initial-state source", key="schedule.initial_state")
#: Reads of ``sa`` and ``steepest_descent`` whose best is the initial state.
SOURCE_READS = 100


def make_encoding(cfg) -> Encoding:
    """The encoding a config names (one-hot when it names none)."""
    node = getattr(cfg, "encoding", None)
    return ENCODINGS.get(getattr(node, "name", None) or "one_hot", key="encoding.name")()


def make_grid(cfg) -> DelayGrid:
    return DelayGrid(delay_step=cfg.discretization.delay_step, max_delay=cfg.discretization.max_delay)


def make_problem(instance: Instance, cfg, grid: DelayGrid | None = None, cache: DiskCache | None = None):
    """The configured model's problem on ``instance`` (the instance itself for departure delays)."""
    from atmexp.models import model_of

    model, model_cfg = model_of(cfg)
    return model.build(instance, grid or make_grid(cfg), model_cfg, dataset=getattr(cfg, "dataset", None), cache=cache)


def make_qubo(instance: Instance, cfg, cache: DiskCache | None = None) -> tuple[Qubo, dict]:
    """(QUBO, notes): the QUBO of the configured model in the configured encoding, grid and penalty
    strategy (the weights used are ``qubo.weights``), and tags saying what chose them.
    ``qubo.instance`` is the model's problem; ``instance`` stays the flights' instance."""
    from atmexp.penalties import resolve_weights

    grid, encoding = make_grid(cfg), make_encoding(cfg)
    problem = make_problem(instance, cfg, grid, cache)
    weights, notes = resolve_weights(problem, grid=grid, encoding=encoding, cfg=cfg.penalty, cache=cache)
    return build_qubo(problem, grid=grid, weights=weights, encoding=encoding), notes


def make_reference(qubo: Qubo, task, cache: DiskCache) -> Reference:
    """The reference of ``qubo`` from the exact delay optimum by ``task.exact_solver`` (rc2, the
    default, or cpsat with ``task.cpsat_num_workers`` and ``task.cpsat_seed``; docs/model.md §7)."""
    from atmexp.exact.cpsat_model import exact_delays

    exact_solver = task.exact_solver
    key = {
        "instance": qubo.instance.fingerprint,
        "grid": [qubo.grid.delay_step, qubo.grid.max_delay],
        "delta_t": qubo.delta_t,
        "timeout_s": task.exact_timeout_s,
    }
    options = {}
    if exact_solver != "rc2":  # RC2's key stays as it was, so its cached optima are reused
        options = {"num_workers": task.cpsat_num_workers, "seed": task.cpsat_seed}
        key |= {"exact_solver": exact_solver} | options
    solution, _ = cache.get_or_compute(
        "delay_optimum",
        key,
        lambda: exact_delays(
            qubo.instance, grid=qubo.grid, exact_solver=exact_solver, timeout_s=task.exact_timeout_s, **options
        ),
    )
    return resolve_reference(
        qubo, solution, max_qubo_variables=task.qubo_exact_max_variables, timeout_s=task.exact_timeout_s, cache=cache
    )


def make_target_for(emb_cfg, device_target: Target | None = None, *, name: str | None = None) -> Target:
    """The hardware graph to embed on: a real device's own (when the solver opened one), else
    ``embedding.target`` (or ``name``) with the configured missing qubits."""
    if device_target is not None:
        return device_target
    return make_target(
        name or emb_cfg.target,
        yield_fraction=emb_cfg.target_yield,
        faulty_qubits=emb_cfg.faulty_qubits,
        seed=emb_cfg.target_seed,
        properties_file=emb_cfg.properties_file,
    )


def make_embedding(qubo: Qubo, emb_cfg, target: Target, cache: DiskCache):
    """(embedding, cache hit) of the QUBO's interaction graph on ``target`` with the configured strategy."""
    from atmexp.embedding.minor import source_graph
    from atmexp.embedding.strategies import embed

    return embed(
        source_graph(qubo.bqm.quadratic, qubo.bqm.variables),
        target,
        emb_cfg,
        cache=cache if emb_cfg.cache else None,
        progress=True,
    )


def make_initial_state(qubo: Qubo, reference: Reference, cfg) -> dict:
    """A reverse anneal's logical initial state (BINARY) from ``schedule.initial_state``'s source
    (docs/qpu.md, "Anneal schedules")."""
    source = INITIAL_STATES.get(cfg.schedule.initial_state)
    state = source(qubo, reference, cfg)
    return {v: int(state[v]) for v in qubo.bqm.variables}


@INITIAL_STATES.register("exact")
def _exact(qubo: Qubo, reference: Reference, cfg) -> dict:
    """The exact delay optimum's bits (the certified reference)."""
    from atmexp.errors import UserError

    if reference.delays is None:
        raise UserError(
            f"schedule.initial_state=exact: the exact stage found no optimum ({reference.status}); "
            "use schedule.initial_state=sa or steepest_descent"
        )
    return dict(qubo.assignment(reference.delays))


def _best(sampleset) -> dict:
    return dict(sampleset.first.sample)


@INITIAL_STATES.register("sa")
def _sa(qubo: Qubo, reference: Reference, cfg) -> dict:
    """The lowest-energy of :data:`SOURCE_READS` reads of dwave-samplers' simulated annealing,
    seeded by ``solver.seed``."""
    from dwave.samplers import SimulatedAnnealingSampler

    return _best(SimulatedAnnealingSampler().sample(qubo.bqm, num_reads=SOURCE_READS, seed=cfg.solver.seed))


@INITIAL_STATES.register("steepest_descent")
def _steepest_descent(qubo: Qubo, reference: Reference, cfg) -> dict:
    """The lowest-energy of :data:`SOURCE_READS` steepest descents from random states, seeded by
    ``solver.seed``."""
    from dwave.samplers import SteepestDescentSolver

    return _best(SteepestDescentSolver().sample(qubo.bqm, num_reads=SOURCE_READS, seed=cfg.solver.seed))


@INITIAL_STATES.register("run")
def _run(qubo: Qubo, reference: Reference, cfg) -> dict:
    """The read of run ``schedule.run_id``'s ``samples.json.gz`` lowest in this QUBO's energy (the
    run must have sampled a QUBO over the same variables)."""
    import gzip
    import json

    import dimod

    from atmexp.errors import UserError
    from atmexp.tracking.artifacts import fetch_run

    run_id = cfg.schedule.run_id
    try:
        snap = fetch_run(cfg.tracking.uri, run_id, ["samples.json.gz"])
    except UserError:
        raise UserError(f"schedule.run_id={run_id!r}: no such run in {cfg.tracking.uri}") from None
    if "samples.json.gz" not in snap.files:
        raise UserError(f"schedule.run_id={run_id}: that run has no samples.json.gz to take the initial state from")
    samples = dimod.SampleSet.from_serializable(json.loads(gzip.decompress(snap.files["samples.json.gz"].read_bytes())))
    if set(samples.variables) != set(qubo.bqm.variables):
        raise UserError(
            f"schedule.run_id={run_id}: that run sampled other variables ({len(samples.variables)}) than this "
            f"QUBO's ({qubo.bqm.num_variables}): its state cannot start this anneal"
        )
    best = samples.record.sample[int(qubo.bqm.energies(samples).argmin())]
    return dict(zip(samples.variables, best.tolist()))
