"""task=embed: instance → QUBO → embedding only (the study's Fig. 12 and Tables I–II).

Logs logical and physical qubits of the kept embedding, its chain lengths, and over all
successful tries the mean and spread of their physical-qubit counts (the tables report an
average over the embeddings found), plus every try's size, time and outcome in ``embedding.json``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from atmexp.cache import DiskCache
from atmexp.instances.sources import make_instance
from atmexp.models import problem_model_name
from atmexp.tasks import TASKS
from atmexp.tasks.inputs import log_instance
from atmexp.tasks.stages import make_embedding, make_qubo, make_target_for

if TYPE_CHECKING:
    from atmexp.tracking.run import RunRecorder

log = logging.getLogger(__name__)


@dataclass
class EmbedConfig:
    """Instance → QUBO → embedding only; logs qubit counts over every embedding try."""

    name: str = "embed"


@TASKS.register("embed", schema=EmbedConfig)
def run(cfg, rec: RunRecorder) -> dict[str, float]:
    from atmexp.tasks.pipeline import qubo_size

    cache = DiskCache(cfg.cache_dir)
    emb_cfg = cfg.embedding
    instance = make_instance(cfg.instance, cfg.dataset, cache)
    qubo, _ = make_qubo(instance, cfg, cache)
    target = make_target_for(emb_cfg)
    embedding, hit = make_embedding(qubo, emb_cfg, target, cache)
    log_instance(rec, cfg, instance)
    rec.log_json(embedding.to_dict(), "embedding.json")
    sizes = np.array([t.physical_qubits for t in embedding.tries if t.ok], dtype=float)
    values = {
        "num_flights": instance.num_flights,
        "num_conflicts": instance.num_conflicts,
        "instance_trivial": float(instance.is_trivial),
        **qubo_size(qubo),
        "embedding_tries": len(embedding.tries),
        "embedding_tries_failed": int(len(embedding.tries) - len(sizes)),
        "embedded": float(embedding.ok),
    }
    if embedding.ok:
        values.update(
            physical_qubits=embedding.physical_qubits,
            max_chain_length=embedding.max_chain_length,
            mean_chain_length=embedding.mean_chain_length,
            physical_qubits_mean=float(sizes.mean()),
            physical_qubits_std=float(sizes.std()),
        )
    rec.set_tags(
        {
            "embedding_status": embedding.status,
            "embedding_cache": "hit" if hit else "miss",
            "target": target.name,
            "instance_name": instance.name,
            "encoding": qubo.encoding.name,
            "model": problem_model_name(qubo.instance),
        }
    )
    rec.log_metrics(values)
    log.info(
        "%s on %s: %s, %d logical → %s physical qubits",
        instance.name,
        target.name,
        embedding.status,
        qubo.num_logical_qubits,
        embedding.physical_qubits if embedding.ok else "n/a",
    )
    return values
