"""``embedding=minorminer`` (the default): ``tries`` seeded minorminer embeddings of ``timeout_s``
each, the one with the fewest physical qubits kept (:func:`atmexp.embedding.minor.find_embedding`)."""

from __future__ import annotations

from atmexp.embedding.minor import find_embedding
from atmexp.embedding.strategies import EMBEDDING_STRATEGIES, Strategy


@EMBEDDING_STRATEGIES.register("minorminer")
class Minorminer(Strategy):
    @classmethod
    def settings(cls, cfg):
        return {"tries": cfg.tries, "timeout_s": cfg.timeout_s, "seed": cfg.seed}

    @classmethod
    def find(cls, source, target, *, cfg, progress):
        return find_embedding(
            source,
            target.graph,
            target_name=target.name,
            tries=cfg.tries,
            timeout_s=cfg.timeout_s,
            seed=cfg.seed,
            progress=progress,
        )
