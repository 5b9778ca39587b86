"""TrajDataV2 reader and writer: round trip, every rejected input, skip mode, gzip."""

from __future__ import annotations

import gzip
import re

import numpy as np
import pytest

from atmexp.data.trajdata import read_trajdata, write_trajdata
from atmexp.data.trajectories import Trajectories
from atmexp.errors import UserError


def _line(
    flight="AAL1",
    date="2012-07-29",
    wind="1.5",
    time="100",
    speed="480.0",
    alt="35000",
    lat="50.0",
    lon="-30.0",
    last="",
):
    return "\t".join((flight, date, wind, time, speed, alt, lat, lon, last)) + "\n"


def _good_lines() -> list[str]:
    rows = []
    for k in range(4):
        rows.append(_line(flight="B2", time=str(200 + k), lat=f"{48 + 0.1 * k:.5f}", alt="36000"))
        rows.append(_line(flight="A1", time=str(100 + k), lon=f"{-30 + 0.2 * k:.5f}"))
    return rows


def _write(tmp_path, lines, name="day.trajdata"):
    p = tmp_path / name
    p.write_text("".join(lines))
    return p


def _table(seed=0, nf=7) -> Trajectories:
    rng = np.random.default_rng(seed)
    fl, mi, la, lo, al = [], [], [], [], []
    for f in range(nf):
        n = int(rng.integers(1, 30))
        t0 = int(rng.integers(-50, 600))
        fl += [f] * n
        mi += list(range(t0, t0 + n))
        la += rng.uniform(-89.9, 89.9, n).tolist()
        lo += rng.uniform(-179.9, 179.9, n).tolist()
        al += [float(rng.integers(290, 411) * 100)] * n
    return Trajectories(
        np.array(fl), np.array(mi), np.array(la), np.array(lo), np.array(al), tuple(f"FLT{f:03d}" for f in range(nf))
    )


def test_reads_numbering_and_order(tmp_path):
    traj, report = read_trajdata(_write(tmp_path, _good_lines()))
    assert traj.names == ("B2", "A1")  # order of first appearance
    assert traj.flight.tolist() == [0] * 4 + [1] * 4
    assert traj.minute.tolist() == [200, 201, 202, 203, 100, 101, 102, 103]
    assert traj.latitude[:4].tolist() == [48.0, 48.1, 48.2, 48.3]
    assert traj.longitude[4:].tolist() == [-30.0, -29.8, -29.6, -29.4]
    assert traj.altitude.tolist() == [36000.0] * 4 + [35000.0] * 4
    assert (report.rows_read, report.rows_skipped, report.flights_skipped) == (8, 0, 0)


@pytest.mark.parametrize("suffix", [".trajdata", ".trajdata.gz"])
def test_round_trip_fixed_point(tmp_path, suffix):
    original = _table()
    p1, p2 = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    write_trajdata(original, p1)
    once, _ = read_trajdata(p1)
    write_trajdata(once, p2)
    twice, _ = read_trajdata(p2)
    assert p1.read_bytes() == p2.read_bytes()
    assert once.fingerprint == twice.fingerprint
    assert once.names == original.names
    assert np.array_equal(once.minute, original.minute) and np.array_equal(once.flight, original.flight)
    assert np.abs(once.latitude - original.latitude).max() <= 5e-6
    assert np.abs(once.longitude - original.longitude).max() <= 5e-6
    assert np.array_equal(once.altitude, original.altitude)


def test_gzip_is_deterministic_and_detected_by_magic(tmp_path):
    traj = _table(3)
    a = write_trajdata(traj, tmp_path / "x.trajdata.gz")
    b = write_trajdata(traj, tmp_path / "y.trajdata.gz")
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes()[:2] == b"\x1f\x8b"
    assert a.read_bytes()[4:8] == b"\x00\x00\x00\x00"  # mtime 0
    misnamed = tmp_path / "plain-looking.txt"
    misnamed.write_bytes(a.read_bytes())
    assert read_trajdata(misnamed)[0].fingerprint == read_trajdata(a)[0].fingerprint
    text = gzip.decompress(a.read_bytes()).decode()
    assert all(line.endswith("\t") and line.count("\t") == 8 for line in text.splitlines())


def test_write_is_atomic_and_leaves_no_temp(tmp_path):
    p = write_trajdata(_table(), tmp_path / "d.trajdata")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["d.trajdata"]
    before = p.read_bytes()

    bad = _table()
    object.__setattr__(bad, "names", ("tab\there",) + bad.names[1:])
    with pytest.raises(ValueError):
        write_trajdata(bad, p)
    assert p.read_bytes() == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["d.trajdata"]


def _bad(lines_before: int, bad_line: str) -> list[str]:
    good = _good_lines()
    return good[:lines_before] + [bad_line] + good[lines_before:]


BAD_CASES = [
    ("fields", _line().replace("\t\n", "\n"), "field count"),  # no trailing tab: 8 fields
    ("fields", "AAL9\t2012\t0\t5\t1\t35000\t50\n", "field count"),  # 7 fields
    ("fields", _line().replace("\t\n", "\t\t\n"), "field count"),  # 10 fields
    ("fields", "\n", "field count"),  # a blank line inside the file
    ("time", _line(time="ten"), "time"),
    ("time", _line(time="100.5"), "time"),
    ("altitude", _line(alt=""), "altitude"),
    ("latitude", _line(lat="nan"), "latitude"),
    ("latitude", _line(lat="90.5"), "latitude"),
    ("latitude", _line(lat="-91"), "latitude"),
    ("longitude", _line(lon="180.01"), "longitude"),
    ("longitude", _line(lon="east"), "longitude"),
    ("last", _line(last="x"), "last field"),
]


@pytest.mark.parametrize("kind, bad_line, field", BAD_CASES)
def test_row_problems_name_file_line_field(tmp_path, kind, bad_line, field):
    p = _write(tmp_path, _bad(3, bad_line))
    with pytest.raises(UserError) as err:
        read_trajdata(p)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"{p}:4: ")
    assert field in msg
    # skip mode drops that one row and keeps the rest
    traj, report = read_trajdata(p, on_error="skip")
    assert (report.rows_read, report.rows_skipped, report.flights_skipped) == (9, 1, 0)
    assert traj.num_points == 8 and traj.names == ("B2", "A1")
    assert report.messages[0] == msg


@pytest.mark.parametrize(
    "minutes, problem",
    [
        ([100, 101, 101, 102], "not strictly increasing"),
        ([100, 102, 103], "a gap"),
        ([103, 102, 104], "not strictly increasing"),
    ],
)
def test_flight_problems(tmp_path, minutes, problem):
    lines = _good_lines() + [_line(flight="C3", time=str(m)) for m in minutes]
    p = _write(tmp_path, lines)
    with pytest.raises(UserError) as err:
        read_trajdata(p)
    msg = str(err.value)
    bad_at = 8 + next(k for k in range(1, len(minutes)) if minutes[k] - minutes[k - 1] != 1) + 1
    assert msg.startswith(f"{p}:{bad_at}: field 'time'")
    assert problem in msg and "'C3'" in msg
    traj, report = read_trajdata(p, on_error="skip")
    assert (report.rows_skipped, report.flights_skipped) == (0, 1)
    assert traj.names == ("B2", "A1") and traj.num_points == 8


def test_skip_bad_row_that_makes_a_gap_drops_the_flight(tmp_path):
    lines = _good_lines() + [
        _line(flight="C3", time="1"),
        _line(flight="C3", time="2", lat="x"),
        _line(flight="C3", time="3"),
        _line(flight="D4", time="9"),
    ]
    traj, report = read_trajdata(_write(tmp_path, lines), on_error="skip")
    assert (report.rows_read, report.rows_skipped, report.flights_skipped) == (12, 1, 1)
    assert traj.names == ("B2", "A1", "D4")
    assert traj.flight.tolist()[-1] == 2
    assert len(report.messages) == 2


def test_first_problem_by_line_is_reported(tmp_path):
    lines = _good_lines()
    lines[6] = _line(lat="100")
    lines[2] = _line(lon="200")
    with pytest.raises(UserError, match=r":3: field 'longitude'"):
        read_trajdata(_write(tmp_path, lines))


@pytest.mark.parametrize("content", [b"", b"\n", b"\n\n  \n"])
def test_empty_file(tmp_path, content):
    p = tmp_path / "empty.trajdata"
    p.write_bytes(content)
    with pytest.raises(UserError, match=re.escape(f"{p}:1: empty file")):
        read_trajdata(p)
    gz = tmp_path / "empty.trajdata.gz"
    gz.write_bytes(gzip.compress(content))
    with pytest.raises(UserError, match="empty file"):
        read_trajdata(gz)


def test_all_rows_bad_in_skip_mode(tmp_path):
    p = _write(tmp_path, [_line(lat="x"), _line(lat="y")])
    with pytest.raises(UserError, match="empty file"):
        read_trajdata(p, on_error="skip")


def test_missing_file_and_bad_option(tmp_path):
    with pytest.raises(UserError, match="cannot read"):
        read_trajdata(tmp_path / "nope.trajdata")
    with pytest.raises(ValueError):
        read_trajdata(tmp_path / "nope.trajdata", on_error="ignore")


def test_crlf_and_interleaved_flights(tmp_path):
    lines = [_line(flight="A", time="1"), _line(flight="B", time="5"), _line(flight="A", time="2")]
    p = tmp_path / "crlf.trajdata"
    p.write_bytes("".join(lines).replace("\n", "\r\n").encode())
    traj, _ = read_trajdata(p)
    assert traj.names == ("A", "B")
    assert traj.minute.tolist() == [1, 2, 5]
