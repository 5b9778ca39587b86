"""Minor embedding with minorminer: seeded tries, keep the one with the fewest physical qubits.

An embedding maps each logical variable to a *chain* of physical qubits; physical qubits = Σ chain
lengths. Try t uses its own seed (drawn from ``SeedSequence(seed)``) and its own ``timeout_s``, so
a call takes at most about ``tries · timeout_s``. A try that finds nothing is recorded as failed;
if all fail, the result has ``status="failed"`` and no chains: a recorded outcome, not an error.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import minorminer
import networkx as nx
import numpy as np
from dwave.embedding import is_valid_embedding

from atmexp.fingerprint import fingerprint
from atmexp.progress import progress as progress_of


@dataclass(frozen=True)
class EmbeddingTry:
    seed: int
    ok: bool
    physical_qubits: int
    max_chain_length: int
    time_s: float


@dataclass(frozen=True, eq=False)
class Embedding:
    """``chains`` maps logical labels to physical qubits; empty when ``status`` is failed."""

    status: str
    target: str
    strategy: str
    chains: dict[str, tuple[int, ...]]
    tries: tuple[EmbeddingTry, ...]

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def physical_qubits(self) -> int:
        return sum(len(c) for c in self.chains.values())

    @property
    def max_chain_length(self) -> int:
        return max((len(c) for c in self.chains.values()), default=0)

    @property
    def mean_chain_length(self) -> float:
        return self.physical_qubits / len(self.chains) if self.chains else float("nan")

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "target": self.target,
            "strategy": self.strategy,
            "physical_qubits": self.physical_qubits,
            "max_chain_length": self.max_chain_length,
            "chains": {k: list(v) for k, v in sorted(self.chains.items())},
            "tries": [t.__dict__ for t in self.tries],
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

    @property
    def fingerprint(self) -> str:
        return fingerprint({k: list(v) for k, v in sorted(self.chains.items())})


def source_graph(edges, nodes) -> nx.Graph:
    g = nx.Graph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    return g


def find_embedding(
    source: nx.Graph,
    target: nx.Graph,
    *,
    target_name: str,
    tries: int,
    timeout_s: float,
    seed: int,
    progress: bool = False,
) -> Embedding:
    """Best of ``tries`` minorminer embeddings of ``source`` into ``target`` (with ``progress``,
    a bar or log lines per try: :func:`atmexp.progress.progress`)."""
    seeds = np.random.SeedSequence(seed).generate_state(tries, dtype=np.uint32)
    records: list[EmbeddingTry] = []
    best: dict | None = None
    for s in progress_of(seeds, desc=f"embedding on {target_name}", unit="try") if progress else seeds:
        t0 = time.perf_counter()
        emb = minorminer.find_embedding(source, target, random_seed=int(s), timeout=timeout_s)
        elapsed = time.perf_counter() - t0
        ok = bool(emb) and is_valid_embedding(emb, source, target)
        size = sum(len(c) for c in emb.values()) if ok else 0
        records.append(
            EmbeddingTry(int(s), ok, size, max((len(c) for c in emb.values()), default=0) if ok else 0, elapsed)
        )
        if ok and (best is None or size < sum(len(c) for c in best.values())):
            best = emb
    if best is None:
        return Embedding("failed", target_name, "minorminer", {}, tuple(records))
    chains = {str(k): tuple(int(q) for q in v) for k, v in best.items()}
    return Embedding("ok", target_name, "minorminer", chains, tuple(records))
