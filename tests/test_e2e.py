"""End-to-end: the real `atmexp` command, a real SQLite MLflow store, real Hydra multirun."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import FAST

METRICS = [
    "success_probability",
    "r99",
    "t99_us",
    "c_max",
    "c_max_logical",
    "logical_qubits",
    "physical_qubits",
    "max_chain_length",
    "chain_break_fraction",
    "optimal_total_delay",
    "best_total_delay",
    "feasible_fraction",
    "num_flights",
    "num_conflicts",
    "time_instance_s",
    "time_qubo_s",
    "time_exact_s",
    "time_embedding_s",
    "time_sampling_s",
    "time_metrics_s",
]


def children(runs, parent_id):
    return [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent_id]


def test_single_run_records_everything(cli):
    res = cli(*FAST)
    assert res.returncode == 0, res.stderr
    runs = cli.runs()
    assert len(runs) == 1
    run = runs[0]
    assert run.info.status == "FINISHED"
    missing = [m for m in METRICS if m not in run.data.metrics]
    assert not missing
    assert run.data.tags["device_kind"] == "simulated"
    assert run.data.tags["reference"] in ("certified", "exact_qubo")  # the default is small enough to prove
    for tag in ("git_commit", "git_dirty", "atmexp_version", "r99_convention"):
        assert tag in run.data.tags
    assert run.data.params["solver.num_reads"] == "200"
    assert run.data.params["discretization.delay_step"] == "6"
    assert run.data.tags["instance_source"].endswith("component " + run.data.tags["instance_name"].rsplit("_c", 1)[1])
    assert 0.0 <= run.data.metrics["success_probability"] <= 1.0
    assert run.data.metrics["physical_qubits"] >= run.data.metrics["logical_qubits"]

    client = cli.client()
    names = {a.path for a in client.list_artifacts(run.info.run_id)}
    assert {"config.yaml", "instance.json", "embedding.json", "samples.json.gz", ".hydra"} <= names
    local = Path(client.download_artifacts(run.info.run_id, "samples.json.gz", str(cli.tmp / "dl")))
    import dimod

    ss = dimod.SampleSet.from_serializable(json.loads(gzip.decompress(local.read_bytes())))
    assert int(ss.record.num_occurrences.sum()) == 200
    emb = json.loads(
        Path(client.download_artifacts(run.info.run_id, "embedding.json", str(cli.tmp / "dl"))).read_text()
    )
    assert emb["physical_qubits"] == run.data.metrics["physical_qubits"]


def test_study_hdf5_instance_runs_with_correct_optimum(cli, tmp_path):
    # Two flights in a point conflict at Δ = 0 and a third in a parallel conflict with flight 1:
    # B(0,1) = [-2, 2], B(1,2) = [-3-5+1, 3-2-1] = [-7, 0]. With delays on {0, 3, ..., 18}:
    # d = (0, 3, 0) is conflict-free (0-3 = -3 ∉ [-2, 2]; 3-0 = 3 ∉ [-7, 0]) so the optimum is 3.
    path = tmp_path / "study.h5"
    with h5py.File(path, "w") as f:
        g = f.create_group("Instance")
        g.create_dataset("flights", data=np.array([10, 11, 12]))
        g.create_dataset("conflicts", data=np.array([[10, 11], [11, 12]]))
        g.create_dataset("timeLimits", data=np.array([[0, 0], [2, 5]]))
        g.create_dataset("delays", data=np.arange(0, 19, 3))
        g.attrs["Number of flights"] = 3
        g.attrs["Number of conflicts"] = 2
    res = cli("instance=file", f"instance.path={path}", "discretization.delay_step=3", *FAST)
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    assert run.data.metrics["optimal_total_delay"] == 3
    assert run.data.metrics["num_flights"] == 3 and run.data.metrics["num_conflicts"] == 2


def test_old_layout_hdf5_instance(cli, tmp_path):
    # atm-instance: timeLimits rows are arrival times (t_i, t_j): Δ = t_i - t_j = 0 here
    path = tmp_path / "old.h5"
    with h5py.File(path, "w") as f:
        g = f.create_group("atm-instance")
        g.create_dataset("flights", data=np.array([0, 1]))
        g.create_dataset("conflicts", data=np.array([[0, 1]]))
        g.create_dataset("timeLimits", data=np.array([[100, 100]]))
        g.create_dataset("delays", data=np.arange(0, 19, 6))
    res = cli("instance=file", f"instance.path={path}", *FAST)
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    assert run.data.metrics["optimal_total_delay"] == 6  # B = [-2, 2]: one flight waits one step


def test_joblib_multirun_2x2_one_parent_four_children(cli):
    res = cli(
        "solver.num_reads=100,200",
        "discretization.delay_step=3,6",
        "hydra/launcher=joblib",
        *[o for o in FAST if not o.startswith("solver.num_reads")],
        multirun=True,
    )
    assert res.returncode == 0, res.stderr
    runs = cli.runs()
    parents = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    assert len(parents) == 1 and parents[0].info.status == "FINISHED"
    kids = children(runs, parents[0].info.run_id)
    assert len(kids) == 4 and len(runs) == 5
    assert all(k.info.status == "FINISHED" for k in kids)
    combos = {(k.data.params["solver.num_reads"], k.data.params["discretization.delay_step"]) for k in kids}
    assert combos == {("100", "3"), ("100", "6"), ("200", "3"), ("200", "6")}
    assert all(set(METRICS) <= set(k.data.metrics) for k in kids)


def test_failing_job_is_failed_while_siblings_finish(cli, tmp_path):
    bad = tmp_path / "broken.h5"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 64)  # HDF5 signature, then garbage
    good = tmp_path / "good.json"
    good.write_text(json.dumps({"flights": [0, 1], "conflicts": [[0, 1]], "time_limits": [[0, 0]]}))
    res = cli("instance=file", f"instance.path={good},{bad}", *FAST, multirun=True)
    assert res.returncode == 1
    assert "FAILED" in res.stderr
    runs = cli.runs()
    (parent,) = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = children(runs, parent.info.run_id)
    status = {k.data.params["instance.path"]: k.info.status for k in kids}
    assert status == {str(good): "FINISHED", str(bad): "FAILED"}
    failed = next(k for k in kids if k.info.status == "FAILED")
    assert str(bad) in failed.data.tags["atmexp.error"]


def _study_hdf5(path, flights, conflicts, limits, delays):
    with h5py.File(path, "w") as f:
        g = f.create_group("Instance")
        g.create_dataset("flights", data=np.array(flights))
        g.create_dataset("conflicts", data=np.array(conflicts))
        g.create_dataset("timeLimits", data=np.array(limits))
        g.create_dataset("delays", data=np.array(delays))
        g.attrs["Number of flights"] = len(flights)
        g.attrs["Number of conflicts"] = len(conflicts)


def test_other_encodings_on_a_study_instance_reach_the_brute_force_optimum(cli, tmp_path):
    """The same instance in each encoding, through the CLI, against enumeration of every delay vector."""
    import itertools

    flights = [20, 21, 22, 23]
    conflicts = [[20, 21], [20, 22], [21, 22], [22, 23], [21, 23]]
    limits = [[0, 0], [-2, 1], [4, 4], [-5, -3], [1, 6]]
    path = tmp_path / "unseen.h5"
    _study_hdf5(path, flights, conflicts, limits, np.arange(0, 19, 3))
    grid = range(0, 19, 3)
    optimum = min(
        sum(d)
        for d in itertools.product(grid, repeat=4)
        if all(
            not (-3 - hi + 1 <= d[flights.index(i)] - d[flights.index(j)] <= 3 - lo - 1)
            for (i, j), (lo, hi) in zip(conflicts, limits)
        )
    )
    for encoding, bits in (("domain_wall", 6), ("binary", 3)):
        res = cli(
            f"encoding={encoding}",
            "solver=sa",
            "solver.num_reads=1000",
            "instance=file",
            f"instance.path={path}",
            "discretization.delay_step=3",
            "metrics.bootstrap_resamples=100",
        )
        assert res.returncode == 0, res.stderr
        (run,) = [r for r in cli.runs() if r.data.tags.get("encoding") == encoding]
        m = run.data.metrics
        assert m["optimal_total_delay"] == optimum and m["best_total_delay"] == optimum
        assert m["logical_qubits"] == 4 * bits + m["ancilla_qubits"]
        assert (m["ancilla_qubits"] > 0) == (encoding == "binary")
        assert m["logical_couplers"] > 0 and run.data.params["encoding.name"] == encoding


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_replay_task_rescores_a_run_offline(cli):
    res = cli(*FAST)
    assert res.returncode == 0, res.stderr
    (original,) = cli.runs()
    res = cli("task=replay", f"task.run_id={original.info.run_id}", "metrics.bootstrap_resamples=200")
    assert res.returncode == 0, res.stderr
    (replay,) = [r for r in cli.runs() if r.info.run_id != original.info.run_id]
    assert replay.info.status == "FINISHED" and replay.data.tags["replay_of"] == original.info.run_id
    assert (
        replay.data.tags["device_kind"] == "simulated" and replay.data.tags["replay_chain_break"] == "minimize_energy"
    )
    for key in ("success_probability", "best_total_delay", "optimal_total_delay", "logical_qubits", "physical_qubits"):
        assert replay.data.metrics[key] == original.data.metrics[key], key
    res = cli("task=replay", f"task.run_id={original.info.run_id}", "embedding.chain_break=discard")
    assert res.returncode == 0, res.stderr
    discard = [r for r in cli.runs() if r.data.tags.get("replay_chain_break") == "discard"][0]
    assert discard.data.metrics["success_probability"] <= original.data.metrics["success_probability"]
    missing = cli("task=replay")
    assert missing.returncode == 2 and "task.run_id" in missing.stderr
