"""Stable fingerprints: sha256 of canonical JSON (sorted keys, no whitespace).

Never Python's ``hash()``, which is salted per process.

>>> fingerprint({"b": 1, "a": [1, 2]}) == fingerprint({"a": [1, 2], "b": 1})
True
>>> len(fingerprint("x"))
64
"""

from __future__ import annotations

import hashlib
import json
from typing import Any


def canonical_json(obj: Any) -> str:
    """JSON with sorted keys and fixed separators; tuples become lists."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


def fingerprint(obj: Any) -> str:
    """sha256 hex digest of :func:`canonical_json` of ``obj``."""
    return hashlib.sha256(canonical_json(obj).encode("ascii")).hexdigest()


# Keys of a job's config that say where and how it is recorded, not what it computes.
NON_RESULT_KEYS: tuple[str, ...] = ("tracking", "force", "aggregate", "hydra")


def job_fingerprint(config: dict) -> str:
    """sha256 of a job's resolved config minus the keys in :data:`NON_RESULT_KEYS`."""
    return fingerprint({k: v for k, v in config.items() if k not in NON_RESULT_KEYS})
