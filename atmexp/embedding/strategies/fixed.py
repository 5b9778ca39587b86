"""``embedding=fixed``: a saved embedding (``embedding.path``: atmexp's ``embedding.json``, or a plain
``{label: [qubits]}`` map), checked for validity against the problem and the target. Not cached."""

from __future__ import annotations

import json
from pathlib import Path

from atmexp.embedding.minor import Embedding, EmbeddingTry
from atmexp.embedding.strategies import EMBEDDING_STRATEGIES, Strategy
from atmexp.errors import UserError


def load_embedding(path: str | Path, source, target) -> Embedding:
    from dwave.embedding import is_valid_embedding

    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise UserError(f"embedding.path={str(path)!r}: no such file") from None
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: not JSON ({exc.msg}, line {exc.lineno})") from None
    chains_raw = data.get("chains", data) if isinstance(data, dict) else None
    if not isinstance(chains_raw, dict):
        raise UserError(f"{path}: expected an embedding.json or a {{label: [qubits]}} object")
    chains = {str(k): tuple(int(q) for q in v) for k, v in chains_raw.items()}
    missing = set(map(str, source.nodes)) - set(chains)
    if missing:
        raise UserError(f"{path}: no chain for {len(missing)} variables, e.g. {sorted(missing)[0]}")
    if not is_valid_embedding({k: chains[k] for k in source.nodes}, source, target.graph):
        raise UserError(f"{path}: not a valid embedding of this problem on {target.name}")
    size = sum(len(chains[k]) for k in source.nodes)
    tries = (EmbeddingTry(0, True, size, max(len(chains[k]) for k in source.nodes), 0.0),)
    return Embedding("ok", target.name, "fixed", {k: chains[k] for k in source.nodes}, tries)


@EMBEDDING_STRATEGIES.register("fixed")
class Fixed(Strategy):
    cached = False

    @classmethod
    def check(cls, cfg, root):
        super().check(cfg, root)
        if not cfg.path:
            raise UserError("embedding=fixed needs embedding.path=/path/to/embedding.json")

    @classmethod
    def find(cls, source, target, *, cfg, progress):
        return load_embedding(cfg.path, source, target)
