"""An on-disk cache of stage results, keyed by fingerprint and shared across runs and processes.

Entries live at ``<root>/<kind>/<key[:2]>/<key>.pkl``. A writer pickles into a private temporary
file in the same folder and renames it into place (atomic on POSIX), so a reader sees either no
entry or a complete one: a killed job never leaves an entry that looks complete, and concurrent
writers of one key (which compute the same value) simply replace each other.

Keys are fingerprints (sha256 of canonical JSON) of everything that defines the result, including
``CACHE_VERSION``, so a change in how a stage computes its result can invalidate old entries.
"""

from __future__ import annotations

import logging
import os
import pickle
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from atmexp.fingerprint import fingerprint

log = logging.getLogger(__name__)

T = TypeVar("T")
CACHE_VERSION = 1


class DiskCache:
    """``get_or_compute(kind, key_data, compute)``: the cached value, or ``compute()`` stored."""

    def __init__(self, root: str | Path | None):
        self.root = Path(root) if root else None

    @property
    def enabled(self) -> bool:
        return self.root is not None

    def key(self, kind: str, key_data: Any) -> str:
        return fingerprint({"kind": kind, "version": CACHE_VERSION, "key": key_data})

    def path(self, kind: str, key: str) -> Path:
        assert self.root is not None
        return self.root / kind / key[:2] / f"{key}.pkl"

    def get(self, kind: str, key: str) -> Any | None:
        if not self.enabled:
            return None
        try:
            with open(self.path(kind, key), "rb") as fh:
                return pickle.load(fh)
        except FileNotFoundError:
            return None
        except (pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
            # An entry from an incompatible version: recompute rather than fail.
            log.warning("ignoring unreadable cache entry %s (%s)", self.path(kind, key), exc)
            return None

    def put(self, kind: str, key: str, value: Any) -> None:
        if not self.enabled:
            return
        target = self.path(kind, key)
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=".tmp-", suffix=".pkl")
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise

    def get_or_compute(self, kind: str, key_data: Any, compute: Callable[[], T]) -> tuple[T, bool]:
        """(value, hit): the cached value when present, else ``compute()`` (then stored)."""
        key = self.key(kind, key_data)
        value = self.get(kind, key)
        if value is not None:
            log.debug("cache hit: %s %s", kind, key[:12])
            return value, True
        value = compute()
        self.put(kind, key, value)
        return value, False
