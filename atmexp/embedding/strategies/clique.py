"""``embedding=clique``: minorminer's busclique, a clique embedding of all N logical variables. It
applies to Chimera, Pegasus and Zephyr graphs, with missing qubits, and fails (a recorded outcome)
when no clique of N fits."""

from __future__ import annotations

import time

from atmexp.embedding.minor import Embedding, EmbeddingTry
from atmexp.embedding.strategies import EMBEDDING_STRATEGIES, Strategy


@EMBEDDING_STRATEGIES.register("clique")
class Clique(Strategy):
    @classmethod
    def find(cls, source, target, *, cfg, progress):
        from dwave.embedding import is_valid_embedding
        from minorminer.busclique import find_clique_embedding

        t0 = time.perf_counter()
        emb = find_clique_embedding(list(source.nodes), target.graph)
        elapsed = time.perf_counter() - t0
        ok = bool(emb) and is_valid_embedding(emb, source, target.graph)
        size = sum(len(c) for c in emb.values()) if ok else 0
        longest = max((len(c) for c in emb.values()), default=0) if ok else 0
        chains = {str(k): tuple(int(q) for q in v) for k, v in emb.items()} if ok else {}
        return Embedding(
            "ok" if ok else "failed", target.name, "clique", chains, (EmbeddingTry(0, ok, size, longest, elapsed),)
        )
