"""Conflict graph, component numbering, isolated flights, trivial flag, HDF5 import/export."""

from __future__ import annotations

import h5py
import networkx as nx
import numpy as np
import pytest

from atmexp.conflicts import Conflicts, RawConflicts, cluster_conflicts, detect_raw_conflicts
from atmexp.data.trajectories import Trajectories
from atmexp.errors import UserError
from atmexp.instances import (
    Instance,
    component_labels,
    components,
    conflict_graph,
    isolated_flights,
)
from atmexp.instances.hdf5 import read_instance_hdf5, write_instance_hdf5


def _conflicts(rows, d_max=18):
    """Conflicts straight from (i, j, Δ_min, Δ_max) rows."""
    a = np.array(rows, dtype=np.int64).reshape(-1, 4)
    n = len(a)
    one = np.ones(n, dtype=np.int64)
    return Conflicts(
        i=a[:, 0],
        j=a[:, 1],
        delta_min=a[:, 2],
        delta_max=a[:, 3],
        rows=one,
        parallel=np.zeros(n, dtype=bool),
        s_min=one * 0,
        s_max=one * 0,
        t_min=one * 0,
        t_max=one * 0,
        max_delay=d_max,
    )


ROWS = [
    (5, 9, 0, 0),
    (1, 7, 4, 6),  # |Δ| >= 3: zero delays are already fine
    (2, 3, -1, 2),
    (0, 3, 5, 5),
    (0, 2, -9, -3),
    (2, 3, -20, -10),
    (1, 7, -3, 8),
]


def test_numbering_by_size_then_flight_list():
    comps = components(_conflicts(ROWS), num_flights=12)
    assert [c.flights for c in comps] == [(1, 7), (5, 9), (0, 2, 3)]
    assert [c.index for c in comps] == [0, 1, 2]
    assert [c.num_conflicts for c in comps] == [2, 1, 4]
    # conflicts inside an instance are ordered by (i, j, Δ_min, Δ_max)
    assert comps[2].instance.conflicts == ((0, 2), (0, 3), (2, 3), (2, 3))
    assert comps[2].instance.time_limits == ((-9, -3), (5, 5), (-20, -10), (-1, 2))
    assert comps[0].instance.time_limits == ((-3, 8), (4, 6))
    assert comps[1].instance.name == "d18_c1"


def _trivial_by_hand(limits):
    # zero delays are conflict-free iff no conflict has −3 − Δ_max < 0 < 3 − Δ_min
    return all(not (-3 - hi < 0 < 3 - lo) for lo, hi in limits)


def test_trivial_flag():
    rows = [(0, 1, 3, 5), (1, 2, -7, -3), (3, 4, 2, 2), (5, 6, -3, 4)]
    comps = components(_conflicts(rows), num_flights=7)
    for c in comps:
        assert c.trivial == _trivial_by_hand(c.instance.time_limits) == c.instance.is_trivial
    assert [(c.flights, c.trivial) for c in comps] == [((3, 4), False), ((5, 6), False), ((0, 1, 2), True)]


def test_isolated_flights_and_include_isolated():
    conf = _conflicts(ROWS)
    assert isolated_flights(conf, num_flights=12).tolist() == [4, 6, 8, 10, 11]
    comps = components(conf, num_flights=12, include_isolated=True)
    assert [c.flights for c in comps][:6] == [(4,), (6,), (8,), (10,), (11,), (1, 7)]
    assert all(c.trivial and c.num_conflicts == 0 for c in comps[:5])
    assert len(comps) == 8


def test_conflict_graph_counts_conflicts_per_edge():
    g = conflict_graph(_conflicts(ROWS))
    assert sorted(g.nodes) == [0, 1, 2, 3, 5, 7, 9]
    assert g.edges[2, 3]["conflicts"] == 2 and g.edges[1, 7]["conflicts"] == 2
    assert g.number_of_edges() == 5
    assert conflict_graph(_conflicts([])).number_of_nodes() == 0
    assert components(_conflicts([]), num_flights=3) == []


def test_components_of_a_detected_day_match_networkx():
    rng = np.random.default_rng(5)
    fl, mi, la, lo, al = [], [], [], [], []
    for f in range(60):
        n = int(rng.integers(5, 30))
        t0 = int(rng.integers(0, 300))
        fl += [f] * n
        mi += list(range(t0, t0 + n))
        la += (50 + rng.normal(0, 1.5) + np.cumsum(rng.normal(0, 0.05, n))).tolist()
        lo += (-30 + rng.normal(0, 3) + np.cumsum(rng.normal(0.12, 0.03, n))).tolist()
        al += [float(rng.choice([35000, 36000, 37000]))] * n
    traj = Trajectories(
        np.array(fl), np.array(mi), np.array(la), np.array(lo), np.array(al), tuple(map(str, range(60)))
    )
    conf = cluster_conflicts(detect_raw_conflicts(traj, max_delay=36))
    g = nx.Graph()
    g.add_edges_from(zip(conf.i.tolist(), conf.j.tolist()))
    expected = sorted((len(c), sorted(c)) for c in nx.connected_components(g))
    comps = components(conf, num_flights=60)
    assert [list(c.flights) for c in comps] == [f for _, f in expected]
    assert sum(c.num_conflicts for c in comps) == len(conf)
    labels = component_labels(conf)
    assert labels.sizes.tolist() == [len(f) for _, f in expected]
    assert len(expected) >= 3
    for c in comps:
        members = set(c.flights)
        mine = [
            (i, j, lo, hi)
            for i, j, lo, hi in zip(conf.i.tolist(), conf.j.tolist(), conf.delta_min.tolist(), conf.delta_max.tolist())
            if i in members
        ]
        assert sorted(mine) == [(*p, *t) for p, t in zip(c.instance.conflicts, c.instance.time_limits)]


# ---------------------------------------------------------------- HDF5


def test_hdf5_round_trip(tmp_path):
    comps = components(_conflicts(ROWS), num_flights=12)
    for c in comps:
        p = write_instance_hdf5(c.instance, tmp_path / f"{c.index}.h5", delays=range(0, 19, 3))
        inst, delays = read_instance_hdf5(p)
        assert inst == c.instance
        assert inst.fingerprint == c.instance.fingerprint
        assert delays == (0, 3, 6, 9, 12, 15, 18)
        with h5py.File(p, "r") as fh:
            g = fh["Instance"]
            assert g["flights"].shape == (c.num_flights,)
            assert g["conflicts"].shape == g["timeLimits"].shape == (c.num_conflicts, 2)
            assert g.attrs["Number of flights"] == c.num_flights
            assert g.attrs["Number of conflicts"] == c.num_conflicts
            assert g["timeLimits"].dtype.kind == "i"
    a = write_instance_hdf5(comps[2].instance, tmp_path / "a.h5", delays=[0, 3])
    b = write_instance_hdf5(comps[2].instance, tmp_path / "b.h5", delays=[0, 3])
    assert a.read_bytes() == b.read_bytes()
    assert sorted(x.name for x in tmp_path.iterdir() if x.name.endswith(".tmp")) == []


def test_hdf5_old_layout(tmp_path):
    p = tmp_path / "old.h5"
    with h5py.File(p, "w") as fh:
        g = fh.create_group("atm-instance")
        g["flights"] = np.array([4, 2, 8])
        g["conflicts"] = np.array([[2, 4], [8, 4]])
        g["timeLimits"] = np.array([[100, 97], [50, 60]])  # arrival times (t_i, t_j)
        g.attrs["Number of flights"] = 3
        g.attrs["Number of conflicts"] = 2
    inst, delays = read_instance_hdf5(p)
    assert delays is None
    assert inst.flights == (2, 4, 8)
    # (8, 4) with t_8 − t_4 = −10 is the conflict (4, 8) with Δ = +10
    assert inst.conflicts == ((2, 4), (4, 8))
    assert inst.time_limits == ((3, 3), (10, 10))


def _h5(tmp_path, build, name="bad.h5"):
    p = tmp_path / name
    with h5py.File(p, "w") as fh:
        build(fh)
    return p


def _good(fh, **over):
    g = fh.create_group("Instance")
    data = {
        "flights": np.array([1, 2]),
        "conflicts": np.array([[1, 2]]),
        "timeLimits": np.array([[0, 1]]),
        "delays": np.array([0, 3]),
    }
    data.update(over)
    for k, v in data.items():
        if v is not None:
            g[k] = v
    return g


@pytest.mark.parametrize(
    "build, needle",
    [
        (lambda fh: fh.create_group("other"), "no group 'Instance'"),
        (lambda fh: _good(fh, conflicts=None), "Instance/conflicts"),
        (lambda fh: _good(fh, conflicts=np.array([1, 2])), "Instance/conflicts' has shape"),
        (lambda fh: _good(fh, timeLimits=np.array([[0, 1, 2]])), "Instance/timeLimits' has shape"),
        (lambda fh: _good(fh, timeLimits=np.array([[0, 1], [1, 2]])), "Instance/timeLimits"),
        (lambda fh: _good(fh, timeLimits=np.array([[2, 1]])), "Instance/timeLimits"),
        (lambda fh: _good(fh, flights=np.array([[1, 2]])), "Instance/flights' has shape"),
        (lambda fh: _good(fh, flights=np.array([1.5, 2.0])), "Instance/flights' must hold integers"),
        (lambda fh: _good(fh, conflicts=np.array([[1, 3]])), "Instance/conflicts"),
        (lambda fh: _good(fh).attrs.__setitem__("Number of conflicts", 5), "Number of conflicts"),
    ],
)
def test_hdf5_errors_name_file_and_dataset(tmp_path, build, needle):
    p = _h5(tmp_path, build)
    with pytest.raises(UserError) as err:
        read_instance_hdf5(p)
    msg = str(err.value)
    assert msg.startswith(str(p)) and needle in msg and "\n" not in msg


def test_hdf5_missing_and_not_hdf5(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        read_instance_hdf5(tmp_path / "none.h5")
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    with pytest.raises(UserError, match="not an HDF5 file"):
        read_instance_hdf5(junk)


def test_hdf5_write_rejects_bad_delays(tmp_path):
    inst = Instance(flights=(0, 1), conflicts=((0, 1),), time_limits=((0, 0),))
    with pytest.raises(ValueError):
        write_instance_hdf5(inst, tmp_path / "x.h5", delays=[0, 3, 3])
    with pytest.raises(ValueError):
        write_instance_hdf5(inst, tmp_path / "x.h5", delays=[0, 1.5])


def test_raw_conflicts_feed_components():
    a = lambda *v: np.array(v)  # noqa: E731
    raw = RawConflicts(i=a(0, 0, 3), j=a(1, 1, 4), s=a(10, 11, 50), t=a(10, 12, 40), max_delay=60)
    comps = components(cluster_conflicts(raw), num_flights=5)
    assert [(c.flights, c.instance.time_limits) for c in comps] == [((0, 1), ((-1, 0),)), ((3, 4), ((10, 10),))]
