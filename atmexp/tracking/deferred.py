"""A run recorder that writes behind: the job goes on while MLflow loads and opens its run.

Loading MLflow and opening a SQLite store take about 2 s on 2 cores, longer than a cached run's
first stage needs to begin. :class:`DeferredRecorder` has :class:`~atmexp.tracking.run.RunRecorder`'s
methods; each call is queued and carried out in order by one background thread, which first opens
the run (``open_run``, a callable returning a ``RunRecorder``). Files handed to ``log_file`` and
``log_dir`` are copied to a private staging folder at once, so a caller may delete them as soon as
the call returns. ``finish`` and ``fail`` wait until everything queued is written; the first error
of any write is raised there (``finish``) or logged (``fail``), so no failed write goes unseen.
``run_id`` waits for the run to exist.
"""

from __future__ import annotations

import logging
import queue
import shutil
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)


class DeferredRecorder:
    """Queues a run's writes for one background thread (module docstring)."""

    def __init__(self, open_run: Callable[[], Any]):
        self._queue: queue.Queue = queue.Queue()
        self._rec = None
        self._error: BaseException | None = None
        self._opened = threading.Event()
        self._closed = False
        self._staging = Path(tempfile.mkdtemp(prefix="atmexp-staging-"))
        self._thread = threading.Thread(target=self._work, args=(open_run,), name="atmexp-tracking", daemon=True)
        self._thread.start()

    def _work(self, open_run: Callable[[], Any]) -> None:
        from atmexp.tracking.store import import_mlflow

        try:
            import_mlflow()
            self._rec = open_run()
        except BaseException as exc:  # reported by run_id / finish / fail
            self._error = exc
        finally:
            self._opened.set()
        while True:
            item = self._queue.get()
            if item is None:
                return
            method, args, kwargs = item
            if self._error is None:
                try:
                    getattr(self._rec, method)(*args, **kwargs)
                except BaseException as exc:
                    self._error = exc

    def _put(self, _method: str, *args, **kwargs) -> None:
        if self._closed:
            raise RuntimeError(f"{_method} after the run was closed")
        self._queue.put((_method, args, kwargs))

    def _stage(self, path: str | Path) -> Path:
        target = Path(tempfile.mkdtemp(dir=self._staging)) / Path(path).name
        if Path(path).is_dir():
            shutil.copytree(path, target)
        else:
            shutil.copy2(path, target)
        return target

    def _close(self, _method: str, *args, **kwargs) -> None:
        if not self._closed:
            self._put(_method, *args, **kwargs)
            self._closed = True
            self._queue.put(None)
        self._thread.join()
        shutil.rmtree(self._staging, ignore_errors=True)

    @property
    def run_id(self) -> str:
        self._opened.wait()
        if self._rec is None:
            raise RuntimeError("the run could not be opened") from self._error
        return self._rec.run_id

    def set_tags(self, tags) -> None:
        self._put("set_tags", dict(tags))

    def log_params(self, params) -> None:
        self._put("log_params", dict(params))

    def log_metrics(self, metrics, *, step: int = 0) -> None:
        self._put("log_metrics", dict(metrics), step=step)

    def log_file(self, path, artifact_path: str | None = None) -> None:
        self._put("log_file", self._stage(path), artifact_path)

    def log_dir(self, path, artifact_path: str | None = None) -> None:
        self._put("log_dir", self._stage(path), artifact_path)

    def log_bytes(self, data: bytes, name: str, artifact_path: str | None = None) -> None:
        self._put("log_bytes", bytes(data), name, artifact_path)

    def log_text(self, text: str, name: str, artifact_path: str | None = None) -> None:
        self._put("log_text", text, name, artifact_path)

    def log_json(self, obj, name: str, artifact_path: str | None = None, *, compress: bool = False) -> None:
        from atmexp.tracking.run import json_bytes

        # serialised now: the caller may change obj after the call
        self._put("log_bytes", json_bytes(obj, compress=compress), name, artifact_path)

    def log_dataset(self, **kwargs) -> None:
        self._put("log_dataset", **kwargs)

    def finish(self) -> None:
        """End the run FINISHED once every queued write is done; raise the first write's error."""
        self._close("finish")
        if self._error is not None:
            raise self._error

    def fail(self, error: BaseException, *, status: str = "FAILED") -> None:
        """End the run FAILED (or KILLED) with ``error``; a write that failed before is logged."""
        if self._closed and self._rec is not None and self._error is not None:
            # finish() raised this run's own write error: mark it as failed directly
            try:
                self._rec.fail(error, status=status)
            except Exception:  # the store is what failed; its error is already raised
                log.exception("could not mark run %s %s", self._rec.run_id, status)
            return
        self._close("fail", error, status=status)
        if self._error is not None and self._error is not error:
            log.error("recording run failed too: %s", self._error)
