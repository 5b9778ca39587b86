"""The ``embedding`` config group: embedding strategies, one module each, and the embedding cache.

Every strategy maps the QUBO's interaction graph to chains of qubits on a hardware target and
returns an :class:`~atmexp.embedding.minor.Embedding`, failures included (a recorded outcome, not
an error). With a cache, the result is keyed by the fingerprint of (QUBO structure, target,
strategy, the strategy's own settings), so a sweep over solver settings embeds once; entries are
written atomically (see ``atmexp.cache``).

Adding a strategy is one module in this package (a :class:`Strategy` subclass registered with
``@EMBEDDING_STRATEGIES.register``) and one YAML file ``conf/embedding/<name>.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import networkx as nx

from atmexp.cache import DiskCache
from atmexp.embedding.chain_breaks import CHAIN_BREAKS
from atmexp.embedding.chains import CHAIN_STRENGTH_MODES
from atmexp.embedding.minor import Embedding
from atmexp.embedding.targets import TARGET_NAMES, Target
from atmexp.errors import UserError, check_choice
from atmexp.fingerprint import fingerprint
from atmexp.registry import Registry

EMBEDDING_STRATEGIES = Registry(
    "embedding strategy", key="embedding.strategy", packages=("atmexp.embedding.strategies",)
)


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
    is that method's prefactor (dwave-system's default 1.414). ``chain_break`` resolves broken
    chains (:mod:`atmexp.embedding.chain_breaks`).

    ``measure``: embed for a solver that samples the logical QUBO too, for the embedding's sizes
    alone (``physical_qubits``, chain lengths, the embedded C_max). A solver that samples the
    embedded problem always embeds; a logical one skips the stage unless this is true
    (docs/configuration.md, "Embedding sizes of a logical run").
    """

    strategy: str = "minorminer"
    target: str = "chimera_c16"
    tries: int = 5
    timeout_s: float = 60.0
    seed: int = 0
    path: str | None = None
    target_yield: float | None = None
    faulty_qubits: list[int] = field(default_factory=list)
    target_seed: int = 0
    properties_file: str | None = None
    chain_strength: float = 1.0
    chain_strength_mode: str = "absolute"
    chain_break: str = "minimize_energy"
    cache: bool = True
    measure: bool = False


class Strategy:
    """One embedding strategy. Subclasses set :meth:`find` and, where it has any, :meth:`settings`."""

    name: ClassVar[str]
    Config: ClassVar[type] = EmbeddingConfig
    #: Whether results are cached (a loaded file is not).
    cached: ClassVar[bool] = True

    @classmethod
    def check(cls, cfg, root) -> None:
        """Rules shared by every strategy; subclasses add their own."""
        check_choice("embedding.target", cfg.target, TARGET_NAMES)
        CHAIN_STRENGTH_MODES.check(cfg.chain_strength_mode)
        CHAIN_BREAKS.check(cfg.chain_break)
        if cfg.tries < 1:
            raise UserError(f"embedding.tries={cfg.tries} must be >= 1")
        if not cfg.timeout_s > 0:
            raise UserError(f"embedding.timeout_s={cfg.timeout_s} must be > 0")
        if cfg.chain_strength <= 0:
            raise UserError(
                f"embedding.chain_strength={cfg.chain_strength} must be > 0: it is the magnitude of the "
                "chain coupling, J_F = -chain_strength"
            )
        if cfg.target_yield is not None and not 0.0 < cfg.target_yield <= 1.0:
            raise UserError(f"embedding.target_yield={cfg.target_yield} must be in (0, 1]")
        if cfg.target == "solver_properties" and not cfg.properties_file:
            raise UserError("embedding.target=solver_properties needs embedding.properties_file=/path/props.json")

    @classmethod
    def settings(cls, cfg) -> dict:
        """The config values the result depends on besides the structure and the target."""
        return {}

    @classmethod
    def find(cls, source: nx.Graph, target: Target, *, cfg, progress: bool) -> Embedding:
        raise NotImplementedError


def embed(
    source: nx.Graph, target: Target, cfg, *, cache: DiskCache | None = None, progress: bool = False
) -> tuple[Embedding, bool]:
    """(embedding, cache hit) of ``source`` on ``target`` with the strategy ``cfg.strategy``."""
    strategy = EMBEDDING_STRATEGIES.get(cfg.strategy)
    if cache is None or not strategy.cached:
        return strategy.find(source, target, cfg=cfg, progress=progress), False
    structure = fingerprint(
        {"nodes": sorted(map(str, source.nodes)), "edges": sorted(sorted(map(str, e)) for e in source.edges)}
    )
    key = {"structure": structure, "target": target.fingerprint, "strategy": cfg.strategy, **strategy.settings(cfg)}
    return cache.get_or_compute("embedding", key, lambda: strategy.find(source, target, cfg=cfg, progress=progress))
