"""What the MLflow runs table shows: names from overrides, datasets, parent metrics."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_sweeps import sweep_runs

from atmexp.aggregation import parent_metrics
from atmexp.tracking.names import job_run_name, short_overrides, sweep_run_name, swept_keys

# The default instance (a component of the shipped day), small and quick to sample.
SMALL = ["solver=sa", "solver.num_sweeps=50", "embedding.tries=1", "metrics.bootstrap_resamples=50"]


def test_short_names_keep_keys_apart():
    assert short_overrides(["a.x.seed=1", "b.x.seed=2", "c.num_reads=5"]) == "a.x.seed=1 b.x.seed=2 num_reads=5"
    assert short_overrides(["x.seed=1", "seed=2"]) == "x.seed=1 seed=2"
    assert job_run_name([], fallback="job 3") == "job 3"
    # only the swept keys name a job of a sweep; a job with none of them keeps all its overrides
    assert job_run_name(["+experiment=e", "solver.seed=4"], swept=["solver.seed"]) == "seed=4"
    assert job_run_name(["instance.index=2"], swept=["solver.seed"]) == "index=2"
    assert swept_keys(["a=1,2", "b=[1,2]", "c='x,y'", "d=range(3)", "e=[1],[2]"], None) == ["a", "d", "e"]


def test_parent_names():
    name = sweep_run_name(["+experiment=fig14_jf_sweep"], swept=[], experiment="fig14_jf_sweep")
    assert name.startswith("fig14_jf_sweep · ")
    name = sweep_run_name(
        ["solver.num_reads=100,200", "embedding.tries=1"], swept=["solver.num_reads"], experiment=None
    )
    assert name.startswith("num_reads=100,200 · ")


class _Run:
    def __init__(self, status, **metrics):
        self.info = type("I", (), {"status": status})()
        self.data = type("D", (), {"metrics": metrics})()


def test_parent_metrics_are_percentiles_of_the_finished_children():
    ps = [0.1, 0.4, 0.2, 0.9]
    runs = [_Run("FINISHED", success_probability=p, t99_us=t) for p, t in zip(ps, [5.0, 1.0, float("inf"), 2.0])]
    runs.append(_Run("FAILED"))
    m = parent_metrics(runs)
    assert m["children_finished"] == 4 and m["children_failed"] == 1
    lo, med, hi = np.percentile(ps, [35, 50, 65])
    assert (
        m["success_probability_p35"],
        m["success_probability_median"],
        m["success_probability_p65"],
    ) == pytest.approx((lo, med, hi))
    # T99 over 1, 2, 5, inf (sorted, positions 0..3): the median halfway from 2 to 5, the 65 % at
    # position 1.95, i.e. 2 + 0.95 · 3; the infinite T99 counts, it is not dropped
    assert m["t99_us_median"] == pytest.approx(3.5) and m["t99_us_p65"] == pytest.approx(4.85)
    assert m["t99_us_n"] == 4
    # a percentile that lands between infinite T99s is not a number MLflow can hold: NaN
    m = parent_metrics([_Run("FINISHED", t99_us=t) for t in (1.0, float("inf"), float("inf"))])
    assert np.isnan(m["t99_us_p35"]) and np.isnan(m["t99_us_median"]) and m["t99_us_n"] == 3


def test_a_sweep_reads_in_the_runs_table(cli):
    res = cli(*SMALL, "solver.num_reads=100,200", "discretization.delay_step=3,6", multirun=True)
    assert res.returncode == 0, res.stderr[-3000:]
    parents, kids = sweep_runs(cli)
    assert len(parents) == 1 and len(kids) == 4
    names = [k.info.run_name for k in kids]
    assert len(set(names)) == 4
    for k in kids:
        p = k.data.params
        assert f"num_reads={p['solver.num_reads']}" in k.info.run_name
        assert f"delay_step={p['discretization.delay_step']}" in k.info.run_name
        inputs = {d.tags[0].value: d.dataset for d in k.inputs.dataset_inputs}
        assert set(inputs) == {"trajectories", "instance"}
        day = inputs["trajectories"]
        source = json.loads(day.source)
        assert day.name == "synthetic_nat_day.trajdata.gz" and source["sha256"].startswith(day.digest)
        assert len(source["sha256"]) == 64
        assert inputs["instance"].digest == k.data.tags["instance_fingerprint"][:16]
    parent = parents[0]
    assert parent.info.run_name.startswith("num_reads=100,200 delay_step=3,6 · ")
    m = parent.data.metrics
    assert m["children_finished"] == 4 and m["children_failed"] == 0
    ps = [k.data.metrics["success_probability"] for k in kids]
    assert m["success_probability_median"] == pytest.approx(float(np.median(ps)))


@pytest.mark.slow
def test_make_ui_prints_runs_urls_that_answer(cli):
    import os
    import re
    import signal
    import subprocess
    import sys
    import time
    import urllib.request

    from test_distributed import free_port

    assert cli(*SMALL, "solver.num_reads=50").returncode == 0
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "atmexp.tracking.ui", "--backend-store-uri", cli.uri, "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        start_new_session=True,
    )
    try:
        lines = [proc.stdout.readline() for _ in range(2)]
        url = re.search(r"atmexp: (http://\S+/#/experiments/(\d+)/runs)", lines[1])
        assert url, lines
        exp = cli.client().get_experiment_by_name("atmexp")
        assert url.group(2) == exp.experiment_id
        deadline = time.time() + 90
        while True:
            try:
                with urllib.request.urlopen(url.group(1), timeout=2) as r:
                    assert r.status == 200
                    break
            except OSError:
                assert time.time() < deadline, "the MLflow UI did not answer within 90 s"
                time.sleep(0.5)
    finally:
        os.killpg(proc.pid, signal.SIGTERM)  # the UI's server workers too
        proc.wait(timeout=30)


def test_deferred_recorder_writes_behind_in_order(tmp_path):
    from atmexp.tracking.deferred import DeferredRecorder
    from atmexp.tracking.run import RunRecorder
    from atmexp.tracking.store import open_experiment

    uri = f"sqlite:///{tmp_path / 'm.db'}"

    def open_run():
        client, exp = open_experiment(uri, "deferred")
        return RunRecorder.start(client, exp, run_name="behind")

    rec = DeferredRecorder(open_run)
    png = tmp_path / "gone.txt"
    png.write_text("kept")
    rec.log_file(png, "files")
    png.unlink()  # the caller may delete a file as soon as the call returns
    for k in range(3):
        rec.log_metrics({"m": float(k)}, step=k)
    rec.set_tags({"t": "1"})
    rec.finish()
    client, _ = open_experiment(uri, "deferred")
    run = client.get_run(rec.run_id)
    assert run.info.status == "FINISHED" and run.info.run_name == "behind" and run.data.tags["t"] == "1"
    assert [m.value for m in client.get_metric_history(rec.run_id, "m")] == [0.0, 1.0, 2.0]
    assert [a.path for a in client.list_artifacts(rec.run_id, "files")] == ["files/gone.txt"]

    # a write that fails is raised by finish; marking the run FAILED afterwards still works
    rec = DeferredRecorder(open_run)
    rec.log_metrics({"bad": "not a number"})  # RunRecorder.log_metrics raises, on the writer thread
    rec.log_metrics({"after": 1.0})
    with pytest.raises(ValueError):
        rec.finish()
    rec.fail(RuntimeError("recording failed"))
    run = client.get_run(rec.run_id)
    assert run.info.status == "FAILED" and "after" not in run.data.metrics


def test_progress_logs_every_tenth_and_on_a_timer_without_a_tty(caplog):
    import logging
    import time

    from atmexp.progress import heartbeat, progress

    log = logging.getLogger("atmexp.test.progress")
    with caplog.at_level(logging.INFO, logger="atmexp.test.progress"):
        assert list(progress(range(20), desc="items", log=log, tty=False, every_s=3600)) == list(range(20))
    lines = [r.getMessage() for r in caplog.records]
    # one line per further 10 % (2, 4, …, 18 of 20), then the final one
    assert [line.split(" ")[1] for line in lines] == [f"{k}/20" for k in range(2, 21, 2)]
    assert lines[-1].startswith("items: 20/20 (100 %) after ")

    caplog.clear()
    with caplog.at_level(logging.INFO, logger="atmexp.test.progress"):
        for _ in progress(range(2), desc="slow", log=log, tty=False, every_s=0.05):
            time.sleep(0.3)  # no 10 % step for a while: the timer speaks meanwhile
        with heartbeat("one call", every_s=0.05, tty=False, log=log):
            time.sleep(0.3)
    messages = [r.getMessage() for r in caplog.records]
    assert any(m.startswith("slow: 0/2 (0 %) after") for m in messages)
    assert any(m.startswith("one call: still running after") for m in messages)
