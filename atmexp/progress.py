"""Progress a person can follow: tqdm bars on a terminal, log lines everywhere else.

Sweeps run in launchers, batch jobs and CI, where stderr is no terminal and tqdm stays silent. There
:func:`progress` logs ``<desc>: k/N (p %) after t, about t' left`` whenever another 10 % of the
items is done, and in any case every ``every_s`` seconds (30 s by default) while the stage runs, so a
slow item cannot make the stage look hung. :func:`heartbeat` does the same for a stage that is one
long call (an exact solve, an embedding, a sampling call).

>>> import logging
>>> list(progress(range(3), desc="demo", log=logging.getLogger("quiet"), tty=False))
[0, 1, 2]
"""

from __future__ import annotations

import logging
import sys
import threading
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from typing import TypeVar

T = TypeVar("T")
EVERY_S = 30.0
_log = logging.getLogger("atmexp.progress")


def on_tty() -> bool:
    """tqdm bars only on an interactive terminal."""
    return sys.stderr.isatty()


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 60}m{seconds % 60:02d}s" if seconds >= 60 else f"{seconds}s"


class _Reporter:
    """Logs k/N lines: at every further 10 % of N, and from a timer thread every ``every_s``."""

    def __init__(self, desc: str, total: int | None, every_s: float, log: logging.Logger):
        self.desc, self.total, self.every_s, self.log = desc, total, every_s, log
        self.done = 0
        self.t0 = time.monotonic()
        self._next_tenth = 1
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._timer = threading.Thread(target=self._tick, name=f"progress {desc}", daemon=True)

    def __enter__(self) -> _Reporter:
        self._timer.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._timer.join()
        if exc[0] is None and self.done:
            self.line("")

    def _tick(self) -> None:
        while not self._stop.wait(self.every_s):
            self.line("")

    def step(self, n: int = 1) -> None:
        with self._lock:
            self.done += n
            if self.total and self.done * 10 >= self._next_tenth * self.total and self.done < self.total:
                self._next_tenth = self.done * 10 // self.total + 1
                self.line("")

    def line(self, state: str) -> None:
        elapsed = _duration(time.monotonic() - self.t0)
        if not self.total:
            self.log.info("%s: %s after %s", self.desc, f"{self.done} done" if self.done else "still running", elapsed)
            return
        eta = ""
        if 0 < self.done < self.total:
            left = (time.monotonic() - self.t0) * (self.total - self.done) / self.done
            eta = f", about {_duration(left)} left"
        self.log.info(
            "%s: %d/%d (%d %%) after %s%s",
            self.desc,
            self.done,
            self.total,
            100 * self.done // self.total,
            elapsed,
            eta,
        )


def progress(
    items: Iterable[T],
    *,
    desc: str,
    total: int | None = None,
    unit: str = "it",
    every_s: float = EVERY_S,
    tty: bool | None = None,
    log: logging.Logger | None = None,
) -> Iterator[T]:
    """Iterate ``items`` with a tqdm bar on a terminal, else with progress log lines (module doc)."""
    if total is None and hasattr(items, "__len__"):
        total = len(items)  # type: ignore[arg-type]
    if on_tty() if tty is None else tty:
        from tqdm import tqdm

        yield from tqdm(items, desc=desc, total=total, unit=unit, leave=False)
        return
    with _Reporter(desc, total, every_s, log or _log) as rep:
        for item in items:
            yield item
            rep.step()


@contextmanager
def heartbeat(
    desc: str, *, every_s: float = EVERY_S, tty: bool | None = None, log: logging.Logger | None = None
) -> Iterator[None]:
    """Log ``<desc>: still running after t`` every ``every_s`` while the block runs (off a
    terminal only; on one, the stage's own output shows it is alive)."""
    if on_tty() if tty is None else tty:
        yield
        return
    with _Reporter(desc, None, every_s, log or _log):  # nothing is counted: no closing line
        yield
