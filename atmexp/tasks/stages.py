"""The pipeline's stages built from a run's config: encoding, grid, model problem, QUBO, exact
reference, hardware target and embedding.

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
    from atmexp.exact import solve_delays

    solution, _ = cache.get_or_compute(
        "delay_optimum",
        {
            "instance": qubo.instance.fingerprint,
            "grid": [qubo.grid.delay_step, qubo.grid.max_delay],
            "delta_t": qubo.delta_t,
            "timeout_s": task.exact_timeout_s,
        },
        lambda: solve_delays(qubo.instance, grid=qubo.grid, timeout_s=task.exact_timeout_s),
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
