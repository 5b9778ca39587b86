"""The study's TrajDataV2 trajectory format: reader and writer.

One row per trajectory point, tab-separated, no header, 9 fields (docs/model.md §1)::

    flight  date  wind  time  speed  altitude  latitude  longitude  <empty>

i.e. every line ends with a tab. ``time`` is an integer minute on one clock for the file (one
point per minute of cruise), ``latitude`` / ``longitude`` are degrees and ``altitude`` is feet;
``date``, ``wind`` and ``speed`` are not used by the model and are not checked. Files may be
gzipped (recognised by the gzip magic bytes, whatever the suffix).

Reading checks, each reported as a :class:`~atmexp.errors.UserError` naming file, line and field:

- row level: a wrong field count (or a non-empty last field), a non-numeric or non-finite
  ``time``/``altitude``/``latitude``/``longitude``, a non-integer ``time``, latitude outside
  [−90, 90] or longitude outside [−180, 180];
- flight level: minutes of a flight (in file order) that are not strictly increasing, or that
  skip a minute;
- an empty file (or, with ``on_error="skip"``, nothing left after skipping).

With ``on_error="skip"`` bad rows are dropped first, then flights that fail a flight-level check
are dropped whole; :class:`ReadReport` counts both and keeps the first messages.

Flights are numbered 0..N−1 in order of first appearance (of the flights kept); the table is
sorted by (flight, minute). The writer formats latitude and longitude with a fixed number of
decimals (5 by default, about 1 m), so one write/read cycle reaches a fixed point: writing what
was read gives the same bytes. Gzip output (path ending ``.gz``) has mtime 0 and no file name,
so equal tables give equal files. Writes are atomic (temporary file, then ``os.replace``).

Time: about 1–2 s to read a 500k-row day, mostly Python's string split.
"""

from __future__ import annotations

import gzip
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from atmexp.atomic import atomic_path
from atmexp.data.trajectories import Trajectories
from atmexp.errors import UserError

log = logging.getLogger(__name__)

FIELDS = ("flight", "date", "wind", "time", "speed", "altitude", "latitude", "longitude", "")
_NFIELDS = len(FIELDS)
_TIME, _ALT, _LAT, _LON = 3, 5, 6, 7
_GZIP_MAGIC = b"\x1f\x8b"
_MAX_MESSAGES = 10
ON_ERROR = ("raise", "skip")


@dataclass(frozen=True)
class ReadReport:
    """What a read kept and dropped. ``rows_read`` counts the data lines of the file;
    ``rows_skipped`` the lines dropped for row-level problems; ``flights_skipped`` the flights
    dropped for flight-level problems (their rows are not in ``rows_skipped``)."""

    path: str
    rows_read: int
    rows_kept: int
    rows_skipped: int
    flights_kept: int
    flights_skipped: int
    messages: tuple[str, ...] = ()


def _read_text(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise UserError(f"{path}: cannot read trajectory file ({exc.strerror})") from None
    if raw[:2] == _GZIP_MAGIC:
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as exc:
            raise UserError(f"{path}: corrupt gzip data ({exc})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise UserError(f"{path}:{line}: not UTF-8 text (byte {exc.start})") from None


class _Problems:
    """Collects problems by line; :meth:`settle` raises the earliest unless skipping."""

    def __init__(self, path: Path, skip: bool) -> None:
        self.path, self.skip = path, skip
        self.found: list[tuple[int, str]] = []
        self.messages: list[str] = []

    def report(self, line: int, field: str, problem: str) -> None:
        where = f"field '{field}'" if field else "last field"
        self.found.append((line, f"{self.path}:{line}: {where}: {problem}"))

    def settle(self) -> None:
        """End of a checking phase: raise the first problem by line, or keep the first few."""
        if not self.found:
            return
        self.found.sort()
        if not self.skip:
            raise UserError(self.found[0][1])
        room = _MAX_MESSAGES - len(self.messages)
        self.messages.extend(m for _, m in self.found[:room])
        self.found = []


def _parse_column(
    strs: list[str], lines: np.ndarray, k: int, integer: bool, problems: _Problems
) -> tuple[np.ndarray, np.ndarray]:
    """(values, ok) for one numeric column; the slow per-value path runs only on failure."""
    dtype = np.int64 if integer else np.float64
    try:
        vals = np.array(strs, dtype=dtype)
        ok = np.ones(len(strs), dtype=bool)
        if not integer:
            ok = np.isfinite(vals)
        if ok.all():
            return vals, ok
    except (ValueError, OverflowError):
        pass
    vals = np.zeros(len(strs), dtype=dtype)
    ok = np.ones(len(strs), dtype=bool)
    for r, text in enumerate(strs):
        try:
            v = float(text)
            if not np.isfinite(v):
                raise ValueError
        except ValueError:
            ok[r] = False
            problems.report(int(lines[r]), FIELDS[k], f"not a finite number: {text!r}")
            continue
        if integer:
            if not v.is_integer():
                ok[r] = False
                problems.report(int(lines[r]), FIELDS[k], f"not an integer minute: {text!r}")
                continue
            vals[r] = int(v)
        else:
            vals[r] = v
    return vals, ok


def read_trajdata(path: str | Path, *, on_error: str = "raise") -> tuple[Trajectories, ReadReport]:
    """Read a TrajDataV2 file (plain or gzip) into a :class:`Trajectories` table.

    ``on_error="raise"`` stops at the first problem with a one-line :class:`UserError`
    (file:line: field: problem); ``"skip"`` drops bad rows and bad flights and reports them.
    Raises ``ValueError`` for any other ``on_error``.
    """
    if on_error not in ON_ERROR:
        raise ValueError(f"on_error must be one of {ON_ERROR}, got {on_error!r}")
    path = Path(path)
    skip = on_error == "skip"
    problems = _Problems(path, skip)
    text = _read_text(path)
    if "\r" in text:
        text = text.replace("\r\n", "\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the file's final newline ends the last line; it does not start a new one
    if not any(line.strip() for line in lines):
        raise UserError(f"{path}:1: empty file: no trajectory rows")
    rows_read = len(lines)

    tabs = np.fromiter((line.count("\t") for line in lines), dtype=np.int64, count=rows_read)
    good = tabs == _NFIELDS - 1
    for r in np.flatnonzero(~good).tolist():
        problems.report(
            r + 1, "field count", f"{tabs[r] + 1} tab-separated fields, expected {_NFIELDS} (a trailing tab)"
        )
    line_no = np.flatnonzero(good) + 1
    kept_lines = [lines[r] for r in (line_no - 1).tolist()] if not good.all() else lines
    flat = "\t".join(kept_lines).split("\t")
    ok = np.ones(len(kept_lines), dtype=bool)

    last = flat[_NFIELDS - 1 :: _NFIELDS]
    if any(last):
        for r, v in enumerate(last):
            if v.strip():
                ok[r] = False
                problems.report(int(line_no[r]), "", f"must be empty, got {v!r}")

    minute, ok_t = _parse_column(flat[_TIME::_NFIELDS], line_no, _TIME, True, problems)
    alt, ok_a = _parse_column(flat[_ALT::_NFIELDS], line_no, _ALT, False, problems)
    lat, ok_la = _parse_column(flat[_LAT::_NFIELDS], line_no, _LAT, False, problems)
    lon, ok_lo = _parse_column(flat[_LON::_NFIELDS], line_no, _LON, False, problems)
    ok &= ok_t & ok_a & ok_la & ok_lo
    for col, vals, valid, bound in ((_LAT, lat, ok_la, 90.0), (_LON, lon, ok_lo, 180.0)):
        out = valid & (np.abs(vals) > bound)
        for r in np.flatnonzero(out).tolist():
            problems.report(int(line_no[r]), FIELDS[col], f"{float(vals[r])!r} is outside [-{bound:g}, {bound:g}]")
        ok &= ~out
    problems.settle()

    names_all = flat[0::_NFIELDS]
    keep = np.flatnonzero(ok)
    rows_skipped = rows_read - len(keep)
    names = [names_all[r] for r in keep.tolist()] if len(keep) < len(names_all) else names_all
    minute, alt, lat, lon, line_no = minute[keep], alt[keep], lat[keep], lon[keep], line_no[keep]

    # Flight-level checks, in file order within each flight.
    index: dict[str, int] = {}
    code = np.fromiter((index.setdefault(n, len(index)) for n in names), dtype=np.int64, count=len(names))
    order = np.argsort(code, kind="stable")
    fc, mc = code[order], minute[order]
    same = fc[1:] == fc[:-1]
    step = mc[1:] - mc[:-1]
    bad_step = np.flatnonzero(same & (step != 1)) + 1
    bad_flights: set[int] = set()
    for b in sorted(bad_step.tolist(), key=lambda b: int(line_no[order[b]])):
        f = int(fc[b])
        if f in bad_flights:
            continue
        bad_flights.add(f)
        prev = int(mc[b - 1])
        kind = "not strictly increasing" if step[b - 1] <= 0 else "a gap"
        problems.report(
            int(line_no[order[b]]),
            "time",
            f"flight {names[order[b]]!r}: minute {int(mc[b])} after minute {prev} "
            f"(line {int(line_no[order[b - 1]])}) is {kind}",
        )
    problems.settle()
    if bad_flights:
        drop = np.isin(code, np.fromiter(bad_flights, dtype=np.int64))
        keep = np.flatnonzero(~drop)
        names = [names[r] for r in keep.tolist()]
        minute, alt, lat, lon = minute[keep], alt[keep], lat[keep], lon[keep]
        index = {}
        code = np.fromiter((index.setdefault(n, len(index)) for n in names), dtype=np.int64, count=len(names))
        order = np.argsort(code, kind="stable")
    if len(code) == 0:
        raise UserError(f"{path}:1: empty file: no valid trajectory rows ({rows_read} rows, all skipped)")

    traj = Trajectories(
        flight=code[order],
        minute=minute[order],
        latitude=lat[order],
        longitude=lon[order],
        altitude=alt[order],
        names=tuple(index),
    )
    report = ReadReport(
        path=str(path),
        rows_read=rows_read,
        rows_kept=traj.num_points,
        rows_skipped=rows_skipped,
        flights_kept=traj.num_flights,
        flights_skipped=len(bad_flights),
        messages=tuple(problems.messages),
    )
    if rows_skipped or bad_flights:
        log.warning(
            "%s: skipped %d bad rows and %d bad flights (%d rows kept)",
            path, rows_skipped, len(bad_flights), traj.num_points,
        )
    return traj, report


def _column(values: np.ndarray | float, n: int, name: str) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(values, dtype=np.float64), (n,))
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} has non-finite values")
    return arr


def format_trajdata(
    traj: Trajectories,
    *,
    date: str = "2012-07-29",
    wind: np.ndarray | float = 0.0,
    speed: np.ndarray | float = 0.0,
    decimals: int = 5,
    altitude_decimals: int = 1,
) -> str:
    """The TrajDataV2 text of ``traj`` (rows in table order); see :func:`write_trajdata`."""
    n = traj.num_points
    for label, text in [("date", date), *(("flight name", nm) for nm in traj.names)]:
        if "\t" in text or "\n" in text or "\r" in text:
            raise ValueError(f"{label} {text!r} contains a tab or a line break")
    lat = _column(traj.latitude, n, "latitude")
    lon = _column(traj.longitude, n, "longitude")
    alt = _column(traj.altitude, n, "altitude")
    wind_c = _column(wind, n, "wind")
    speed_c = _column(speed, n, "speed")
    names = [traj.names[f] for f in np.asarray(traj.flight).tolist()]
    minutes = [str(m) for m in np.asarray(traj.minute, dtype=np.int64).tolist()]
    fmt = f"{{:.{decimals}f}}".format
    afmt = f"{{:.{altitude_decimals}f}}".format
    cols = (
        names,
        [date] * n,
        ["{:.2f}".format(v) for v in wind_c.tolist()],
        minutes,
        ["{:.1f}".format(v) for v in speed_c.tolist()],
        [afmt(v) for v in alt.tolist()],
        [fmt(v) for v in lat.tolist()],
        [fmt(v) for v in lon.tolist()],
        [""] * n,
    )
    return "".join("\t".join(row) + "\n" for row in zip(*cols))


def write_trajdata(
    traj: Trajectories,
    path: str | Path,
    *,
    date: str = "2012-07-29",
    wind: np.ndarray | float = 0.0,
    speed: np.ndarray | float = 0.0,
    decimals: int = 5,
    altitude_decimals: int = 1,
    compresslevel: int = 9,
) -> Path:
    """Write ``traj`` as TrajDataV2, gzip when ``path`` ends in ``.gz``; returns the path.

    ``wind`` and ``speed`` are per point or scalar (the model ignores them). Deterministic bytes;
    atomic (a crash leaves the old file or none, never a partial one). Raises ``ValueError`` for
    names or a date containing tabs or line breaks, or non-finite values; ``UserError`` when the
    directory cannot be written.
    """
    path = Path(path)
    data = format_trajdata(
        traj, date=date, wind=wind, speed=speed, decimals=decimals, altitude_decimals=altitude_decimals
    ).encode("utf-8")
    if path.name.endswith(".gz"):
        data = gzip.compress(data, compresslevel=compresslevel, mtime=0)
    with atomic_path(path, what="trajectory file") as tmp, open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    return path
