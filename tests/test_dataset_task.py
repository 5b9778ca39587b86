"""task=dataset_stats and instance=component end to end, checked against brute force."""

from __future__ import annotations

import networkx as nx
import pytest
from conftest import FAST
from test_conflicts import brute_force, random_day

from atmexp.data.trajdata import read_trajdata, write_trajdata


@pytest.fixture
def day_file(tmp_path):
    path = tmp_path / "day.trajdata.gz"
    write_trajdata(random_day(11, d_max=18), path)
    return path


def graph_of(rows) -> nx.Graph:
    g = nx.Graph()
    g.add_edges_from((i, j) for i, j, _, _ in rows)
    return g


def test_dataset_stats_matches_brute_force(cli, day_file):
    res = cli("task=dataset_stats", "dataset=trajdata", f"dataset.path={day_file}", "task.max_delays=[6,18]")
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    assert run.info.status == "FINISHED"
    m = run.data.metrics
    traj, _ = read_trajdata(day_file)
    for d in (6, 18):
        rows = brute_force(traj, d)
        g = graph_of(rows)
        assert m[f"raw_conflicts_dmax{d}"] == len(rows)
        assert m[f"flights_in_graph_dmax{d}"] == g.number_of_nodes()
        assert m[f"isolated_flights_dmax{d}"] == traj.num_flights - g.number_of_nodes()
        assert m[f"components_dmax{d}"] == nx.number_connected_components(g)
        assert m[f"largest_component_flights_dmax{d}"] == max(len(c) for c in nx.connected_components(g))
        assert m[f"point_conflicts_dmax{d}"] + m[f"parallel_conflicts_dmax{d}"] == m[f"clustered_conflicts_dmax{d}"]
        for key in ("alpha", "alpha_stderr", "gamma", "gamma_stderr"):
            assert f"{key}_dmax{d}" in m
    client = cli.client()
    figures = {a.path for a in client.list_artifacts(run.info.run_id, "figures")}
    assert {
        f"figures/fig0{k}_{n}.png"
        for k, n in [
            (1, "map"),
            (2, "components"),
            (3, "size_histograms"),
            (4, "degree"),
            (5, "alpha"),
            (6, "treewidth"),
            (7, "gamma"),
        ]
    } <= figures
    top = {a.path for a in client.list_artifacts(run.info.run_id)}
    assert {"components.csv", "dataset_stats.csv", "comparison_with_study.csv"} <= top


def test_component_instance_runs(cli, day_file):
    traj, _ = read_trajdata(day_file)
    comps = sorted(nx.connected_components(graph_of(brute_force(traj, 18))), key=lambda c: (len(c), sorted(c)))
    k = len(comps) - 1
    res = cli(
        "dataset=trajdata",
        f"dataset.path={day_file}",
        "instance=component",
        "instance.max_delay=18",
        f"instance.index={k}",
        "discretization.delay_step=6",
        *FAST,
    )
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    assert run.info.status == "FINISHED"
    assert run.data.metrics["num_flights"] == len(comps[k])
    assert run.data.params["discretization.max_delay"] == "18"


def test_bad_trajectory_file_is_a_one_line_error(cli, tmp_path):
    bad = tmp_path / "bad.txt"
    good = "F1\t2012-07-29\t0\t{t}\t450\t35000\t50.0\t-30.0\t\n"
    bad.write_text(good.format(t=1) + good.format(t=2) + "F1\t2012-07-29\t0\t3\t450\t35000\t95.0\t-30.0\t\n")
    res = cli("task=dataset_stats", "dataset=trajdata", f"dataset.path={bad}")
    assert res.returncode == 2
    lines = [line for line in res.stderr.splitlines() if line.startswith("atmexp: error")]
    assert len(lines) == 1 and f"{bad}:3:" in lines[0] and "latitude" in lines[0]
    assert "Traceback" not in res.stderr
