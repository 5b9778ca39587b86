"""The QPU path (``solver=dwave_qpu``) end to end through the real Ocean client, against the local
Solver API service (``python -m atmexp.sapi``) backed by the emulator: the same code a Leap user
runs, with the endpoint and token given the usual Ocean ways (environment, configuration file and
profile). Values are checked against what is worked out independently: the 2000Q timing model by
hand, the in-process emulator on the same embedded problem, the reads requested.
"""

from __future__ import annotations

import gzip
import json
import socket
import threading
import time
from pathlib import Path

import dimod
import networkx as nx
import pytest
import requests
from conftest import FAST, Cli, SapiService, one_line_error

from atmexp.sapi.solvers import make_solvers

# DW_2000Q_6's timing data (dwave-cloud-client's mocks): µs
PROGRAMMING = 10536.81 + 1000.0
PER_READ = 10**2.2975416678181597 + 20.54


@pytest.fixture(scope="module")
def qcli(module_cli, sapi, tmp_path_factory):
    module_cli.env = sapi.env(tmp_path_factory.mktemp("dwave-cache"))
    return module_cli


def _run(cli: Cli, name: str):
    (run,) = [r for r in cli.runs() if r.info.run_name == name]
    return run


def _artifact(cli: Cli, run, path: str):
    local = Path(cli.client().download_artifacts(run.info.run_id, path, str(cli.tmp / "dl" / run.info.run_id)))
    data = local.read_bytes()
    return json.loads(gzip.decompress(data) if path.endswith(".gz") else data)


def _ok(res):
    assert res.returncode == 0, res.stderr[-3000:]


# ------------------------------------------------------------------------------------ end to end


def test_qpu_run_through_the_service_agrees_with_the_in_process_emulator(qcli, sapi):
    """One embedding (from the in-process run, embedding=fixed), 2000 reads each: the service run is
    tagged simulated with its solver, problem id and label (which the service finds), its timing is
    the 2000Q model's, T99 = R99 · the answer's qpu_anneal_time_per_sample, the auto-scaling is the
    in-process emulator's own report, and p agrees within the bootstrap intervals."""
    common = ["solver.num_reads=2000", "metrics.bootstrap_resamples=500", "embedding.tries=2"]
    _ok(qcli(*common, "tracking.run_name=in_process"))
    ref = _run(qcli, "in_process")
    emb = qcli.client().download_artifacts(ref.info.run_id, "embedding.json", str(qcli.tmp / "emb"))
    _ok(qcli(*common, "solver=dwave_qpu", "embedding=fixed", f"embedding.path={emb}", "tracking.run_name=service"))
    run = _run(qcli, "service")
    tags, m = run.data.tags, run.data.metrics
    assert run.info.status == "FINISHED"
    assert tags["device_kind"] == "simulated" and tags["solver"] == "dwave_qpu"
    assert tags["qpu_solver_id"] == tags["target"] == "emulated_DW_2000Q_C16"
    assert tags["target_topology"] == "chimera [16, 16, 4]" and tags["qpu_endpoint"] == sapi.endpoint
    assert tags["problem_label"] == f"atmexp run {run.info.run_id} ({tags['instance_name']})"
    (pid,) = tags["problem_ids"].split(",")
    listed = requests.get(
        sapi.endpoint + "problems/",
        params={"label": tags["problem_label"]},
        headers={"X-Auth-Token": sapi.token},
        timeout=10,
    ).json()
    assert [p["id"] for p in listed] == [pid]
    assert m["qpu_calls"] == 1
    assert m["qpu_access_time_us"] == pytest.approx(PROGRAMMING + 2000 * (20.0 + PER_READ))
    assert m["qpu_access_time_estimate_us"] == pytest.approx(m["qpu_access_time_us"])
    assert m["t99_us"] == pytest.approx(m["r99"] * m["qpu_anneal_time_per_sample_us"]) and m["time_per_read_us"] == 20.0
    for key in ("auto_scale_factor", "c_max_autoscaled", "physical_qubits", "c_max"):
        assert m[key] == pytest.approx(ref.data.metrics[key]), key
    lo, hi = m["success_probability_ci_low"], m["success_probability_ci_high"]
    rlo, rhi = ref.data.metrics["success_probability_ci_low"], ref.data.metrics["success_probability_ci_high"]
    assert lo <= rhi and rlo <= hi, (m["success_probability"], ref.data.metrics["success_probability"])
    assert m["success_probability"] > 0.05
    calls = _artifact(qcli, run, "calls.json")
    assert [c["problem_id"] for c in calls] == [pid] and calls[0]["num_reads"] == 2000
    raw = dimod.SampleSet.from_serializable(_artifact(qcli, run, "raw_samples.json.gz"))
    assert raw.record.num_occurrences.sum() == 2000 and set(raw.variables) <= set(range(2048))


def test_gauges_keep_every_call_and_replay_rescores_them(qcli):
    """Two gauges: two problems, each with its timing and id; the totals are their sums; replay of
    the recorded answer gives the same p with the same chain-break method."""
    _ok(qcli(*FAST, "solver=dwave_qpu", "solver.num_reads=400", "solver.num_gauges=2", "tracking.run_name=gauges"))
    run = _run(qcli, "gauges")
    ids = run.data.tags["problem_ids"].split(",")
    calls = _artifact(qcli, run, "calls.json")
    assert len(set(ids)) == 2 and [c["problem_id"] for c in calls] == ids
    assert [c["num_reads"] for c in calls] == [200, 200]
    m = run.data.metrics
    assert m["qpu_calls"] == 2
    assert m["qpu_access_time_us"] == pytest.approx(sum(c["timing"]["qpu_access_time"] for c in calls))
    assert m["qpu_access_time_us"] == pytest.approx(2 * (PROGRAMMING + 200 * (20.0 + PER_READ)))
    assert m["qpu_access_time_estimate_us"] == pytest.approx(m["qpu_access_time_us"])
    _ok(qcli("task=replay", f"task.run_id={run.info.run_id}", "tracking.run_name=replay"))
    replay = _run(qcli, "replay")
    assert replay.data.tags["device_kind"] == "simulated" and replay.data.tags["replay_of"] == run.info.run_id
    assert replay.data.metrics["success_probability"] == pytest.approx(m["success_probability"])
    assert replay.data.metrics["t99_us"] == pytest.approx(m["t99_us"])


def _problem_info(sapi, problem_id: str) -> dict:
    url = f"{sapi.endpoint}problems/{problem_id}/info"
    return requests.get(url, headers={"X-Auth-Token": sapi.token}, timeout=30).json()


def test_pause_and_reverse_schedules_on_the_device(qcli, sapi):
    """schedule=pause through DWaveSampler: the service got anneal_schedule and no annealing_time,
    and the answer charges T + t_p per read. schedule=reverse from the exact optimum, without
    reinitialize_state: the initial state sent has one spin per chain on every qubit of the chain
    (3 elsewhere), and the timing carries the 2000Q's reverse-annealing deltas (+359.58 µs
    programming, −5 µs per read)."""
    _ok(qcli(*FAST, "solver=dwave_qpu", "schedule=pause", "schedule.s_p=0.4", "tracking.run_name=pause"))
    run = _run(qcli, "pause")
    (pid,) = run.data.tags["problem_ids"].split(",")
    params = _problem_info(sapi, pid)["params"]
    assert params["anneal_schedule"] == [[0, 0], [8, 0.4], [18, 0.4], [30, 1]] and "annealing_time" not in params
    m = run.data.metrics
    assert m["schedule_duration_us"] == 30.0 and m["qpu_anneal_time_per_sample_us"] == 30.0
    assert m["qpu_access_time_us"] == pytest.approx(PROGRAMMING + 200 * (30.0 + PER_READ))
    assert m["qpu_access_time_estimate_us"] == pytest.approx(m["qpu_access_time_us"])

    _ok(
        qcli(
            *FAST,
            "solver=dwave_qpu",
            "schedule=reverse",
            "schedule.s_star=0.6",
            "schedule.reinitialize_state=false",
            "tracking.run_name=reverse",
        )
    )
    run = _run(qcli, "reverse")
    (pid,) = run.data.tags["problem_ids"].split(",")
    params = _problem_info(sapi, pid)["params"]
    # 1 → 0.6 in 8 µs, held 10, back in 8
    assert params["anneal_schedule"] == [[0, 1], [8, 0.6], [18, 0.6], [26, 1]] and params["reinitialize_state"] is False
    chains = _artifact(qcli, run, "embedding.json")["chains"]
    sent = params["initial_state"]
    for chain in chains.values():
        assert len({sent[q] for q in chain}) == 1 and sent[chain[0]] in (-1, 1)
    m = run.data.metrics
    assert len(sent) - sent.count(3) == m["physical_qubits"]
    assert m["initial_state_energy"] == pytest.approx(m["reference_energy"])
    assert m["qpu_anneal_time_per_sample_us"] == 26.0
    assert m["qpu_access_time_us"] == pytest.approx(PROGRAMMING + 359.58 + 200 * (26.0 + PER_READ - 5.0))
    assert m["qpu_access_time_estimate_us"] == pytest.approx(m["qpu_access_time_us"])


def test_clique_embedding_on_the_device_with_a_config_file_profile(qcli, sapi, tmp_path):
    """embedding=clique on the device's working graph (busclique needs dwave_networkx's metadata),
    the endpoint and token from a configuration file's profile instead of the environment; reads
    beyond one call's limit are split over calls of at most 10000."""
    conf = tmp_path / "dwave.conf"
    conf.write_text(f"[defaults]\ntoken = not-this-one\n\n[local]\nendpoint = {sapi.endpoint}\ntoken = {sapi.token}\n")
    cli = Cli(tmp_path)
    cli.env = {**qcli.env, "DWAVE_API_ENDPOINT": "", "DWAVE_API_TOKEN": "", "DWAVE_CONFIG_FILE": str(conf)}
    _ok(
        cli(
            *FAST,
            "solver=dwave_qpu",
            "solver.profile=local",
            "embedding=clique",
            "solver.num_reads=25000",
            "embedding.cache=false",
            "tracking.run_name=clique",
        )
    )
    run = _run(cli, "clique")
    assert run.data.tags["embedding_status"] == "ok" and run.data.params["embedding.strategy"] == "clique"
    assert _artifact(cli, run, "embedding.json")["strategy"] == "clique"
    assert [c["num_reads"] for c in _artifact(cli, run, "calls.json")] == [8334, 8333, 8333]
    assert run.data.metrics["qpu_calls"] == 3
    raw = dimod.SampleSet.from_serializable(_artifact(cli, run, "raw_samples.json.gz"))
    assert raw.record.num_occurrences.sum() == 25000


def test_fig13_sweep_through_the_service_samples_one_solver_per_target(qcli):
    """+experiment=fig13_t99 shrunk to two jobs (C12 and C16), in parallel through joblib, sharing
    the service: each job on the solver of its embedding.target, the parent with the figure and the
    sweep's total QPU access time."""
    res = qcli(
        "+experiment=fig13_t99",
        "solver=dwave_qpu",
        "instance.rank=0",
        "discretization.delay_step=6",
        "solver.num_reads=200",
        "embedding.tries=1",
        "metrics.bootstrap_resamples=200",
        multirun=True,
    )
    _ok(res)
    runs = qcli.runs("fig13_t99")
    (parent,) = [r for r in runs if "mlflow.parentRunId" not in r.data.tags]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert sorted(r.data.params["embedding.target"] for r in kids) == ["chimera_c12", "chimera_c16"]
    solver_of = {"chimera_c12": "emulated_DW_2X_C12", "chimera_c16": "emulated_DW_2000Q_C16"}
    for r in kids:
        assert r.info.status == "FINISHED"
        assert r.data.tags["device_kind"] == "simulated"
        assert r.data.tags["qpu_solver_id"] == solver_of[r.data.params["embedding.target"]]
    assert parent.data.metrics["children_finished"] == 2
    assert parent.data.metrics["qpu_access_time_s_total"] == pytest.approx(
        sum(r.data.metrics["qpu_access_time_us"] for r in kids) / 1e6
    )
    assert any(a.path == "figures" for a in qcli.client().list_artifacts(parent.info.run_id))


def test_recalibrated_chip_gets_a_new_embedding(sapi, tmp_path):
    """The same solver name with qubits lost (a recalibration): the embedding cached on the full chip
    is not reused (its key is the working graph), so the run samples instead of failing."""
    cache, cli = tmp_path / "cache", Cli(tmp_path)
    small = SapiService(tmp_path, "--solvers", "chimera_c16", "--yield", "0.97", "--yield-seed", "1")
    small_qubits = make_solvers(["chimera_c16"], yield_fraction=0.97, yield_seed=1)[0].qubits
    try:
        cli.env = sapi.env(tmp_path / "dw")
        _ok(cli(*FAST, "solver=dwave_qpu", f"cache_dir={cache}", "tracking.run_name=full"))
        cli.env = small.env(tmp_path / "dw")
        _ok(cli(*FAST, "solver=dwave_qpu", f"cache_dir={cache}", "tracking.run_name=recalibrated"))
    finally:
        small.stop()
    full, recal = _run(cli, "full"), _run(cli, "recalibrated")
    assert full.data.tags["qpu_graph_id"] != recal.data.tags["qpu_graph_id"]
    assert recal.data.tags["embedding_cache"] == "miss" and recal.info.status == "FINISHED"
    assert full.data.tags["target_removed_qubits"] == "0"
    assert recal.data.tags["target_removed_qubits"] == str(2048 - len(small_qubits))
    used = {q for chain in _artifact(cli, recal, "embedding.json")["chains"].values() for q in chain}
    assert used <= set(small_qubits)


# ------------------------------------------------------------------------------------ failures


def _blackhole() -> list[socket.socket]:
    """A listening socket whose connection queue is full, so that a new connection attempt hangs as
    it does for an unreachable host (first the listener, then the connections that fill it)."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(0)
    held = [srv]
    for _ in range(4):
        c = socket.socket()
        c.setblocking(False)
        try:
            c.connect(srv.getsockname())
        except BlockingIOError:
            pass
        held.append(c)
    time.sleep(0.3)
    return held


def _closed_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@pytest.fixture
def fcli(sapi, tmp_path):
    cli = Cli(tmp_path)
    cli.env = sapi.env(tmp_path / "dw")
    return cli


@pytest.mark.parametrize(
    "env, args, needles",
    [
        ({"DWAVE_API_TOKEN": "wrong"}, [], ["refused the token (HTTP 401)"]),
        ({"DWAVE_API_ENDPOINT": "closed"}, [], ["cannot reach the Solver API", "Connection refused"]),
        (
            {},
            ["solver.qpu_solver=Advantage_system4.1"],
            ["no solver.qpu_solver='Advantage_system4.1'", "available: emulated_DW_2X_C12 (chimera [12, 12, 4])"],
        ),
        ({}, ["solver.qpu_solver=emulated_Advantage_P16"], ["is pegasus [16]", "set embedding.target=pegasus_p16"]),
        (
            {},
            ["solver.num_reads=20000", "solver.split_reads=false"],
            ["solver.num_reads=20000 exceeds emulated_DW_2000Q_C16's limit of 10000 reads per call"],
        ),
        ({}, ["solver.anneal_time_us=2500"], ["solver.anneal_time_us=2500", "annealing_time_range [1, 2000]"]),
        # (2000 + 0) · R + 1000 <= 10^6 holds for R <= 499
        (
            {},
            ["solver.anneal_time_us=2000", "solver.num_reads=1000", "solver.split_reads=false"],
            ["limit of 499 reads per call", "<= 1e+06 us"],
        ),
        # the device's own limits: 1 / min(annealing_time_range) = 1 /µs
        ({}, ["schedule=quench", "schedule.slope=2"], ["schedule.slope=2", "rule max_slope", "emulated_DW_2000Q_C16"]),
    ],
    ids=["token", "endpoint", "solver", "topology", "num_reads", "annealing_time", "run_duration", "schedule"],
)
def test_preflight_failures_exit_2_before_any_run(fcli, env, args, needles):
    if env.get("DWAVE_API_ENDPOINT") == "closed":
        env = {"DWAVE_API_ENDPOINT": f"http://127.0.0.1:{_closed_port()}/sapi/v2/"}
    fcli.env.update(env)
    one_line_error(fcli(*FAST, "solver=dwave_qpu", *args), *needles)
    assert fcli.runs() == []


def test_unreachable_endpoint_fails_within_30_seconds(fcli):
    hole = _blackhole()
    try:
        fcli.env["DWAVE_API_ENDPOINT"] = f"http://127.0.0.1:{hole[0].getsockname()[1]}/sapi/v2/"
        t0 = time.monotonic()
        res = fcli(*FAST, "solver=dwave_qpu")
        elapsed = time.monotonic() - t0
    finally:
        for s in hole:
            s.close()
    one_line_error(res, "cannot reach the Solver API", "timed out")
    assert elapsed < 30
    assert fcli.runs() == []


@pytest.mark.parametrize(
    "args, needles",
    [
        (
            [
                "embedding=clique",
                "embedding.target=chimera_c12",
                "instance.num_flights=30",
                "instance.num_conflicts=60",
            ],
            ["does not fit emulated_DW_2X_C12's working graph (1152 qubits)"],
        ),
        (
            ["solver.auto_scale=false", "embedding.chain_strength=2"],
            ["emulated_DW_2000Q_C16 failed the problem", "outside h_range/j_range"],
        ),
    ],
    ids=["does-not-fit", "server-error"],
)
def test_failures_while_running_exit_2_and_leave_a_failed_run(fcli, args, needles):
    """Found only by embedding, or by the service: one line, exit 2, the run FAILED with the error
    and without samples."""
    line = one_line_error(fcli(*FAST, "solver=dwave_qpu", *args), *needles)
    (run,) = fcli.runs()
    assert (
        run.info.status == "FAILED" and run.data.tags["atmexp.error"] == "UserError: " + line[len("atmexp: error: ") :]
    )
    names = {a.path for a in fcli.client().list_artifacts(run.info.run_id)}
    assert "error.txt" in names and not names & {"samples.json.gz", "raw_samples.json.gz"}
    assert run.data.tags["device_kind"] == "simulated"


def test_every_job_closes_its_sampler(sapi, tmp_path, monkeypatch, compose_cfg):
    """In one process (as the basic launcher runs a sweep's jobs) each job closes its client: the
    client's threads are gone after the job."""
    from atmexp.cli import run_job
    from atmexp.solvers.dwave_qpu import DWaveQpu

    for key, value in sapi.env(tmp_path / "dw").items():
        monkeypatch.setenv(key, value)
    closed = []
    original = DWaveQpu.close
    monkeypatch.setattr(DWaveQpu, "close", lambda self: (closed.append(self.device is not None), original(self)))
    before = threading.active_count()
    for seed in (0, 1):
        cfg = compose_cfg([*FAST, "solver=dwave_qpu", f"solver.seed={seed}", f"tracking.uri=sqlite:///{tmp_path}/m.db"])
        assert run_job(cfg)["success_probability"] >= 0
    assert closed == [True, True]
    deadline = time.monotonic() + 10
    while threading.active_count() > before + 2 and time.monotonic() < deadline:  # the run writer may linger
        time.sleep(0.1)
    assert threading.active_count() <= before + 2
    # a job refused while connecting closes the client DWaveSampler had already started
    from omegaconf import OmegaConf

    from atmexp.cli import open_solver
    from atmexp.errors import UserError

    monkeypatch.setenv("DWAVE_API_TOKEN", "wrong")
    settings = OmegaConf.to_object(compose_cfg(["solver=dwave_qpu"]))
    after_jobs = threading.active_count()
    for _ in range(3):
        with pytest.raises(UserError, match="refused the token"):
            open_solver(settings)
    time.sleep(0.5)
    assert threading.active_count() <= after_jobs


# ------------------------------------------------------------------------------------ the pieces


def test_a_device_target_is_keyed_by_its_working_graph():
    """Two working graphs under one solver name have different fingerprints (a recalibration), the
    same graph the same; named targets keep their key."""
    from atmexp.embedding.targets import Target, make_target

    g = nx.path_graph(5)
    h = g.copy()
    h.remove_node(4)
    a, b, c = (Target("Advantage_system4.1", "pegasus", (16,), x) for x in (g, h, g.copy()))
    assert a.fingerprint != b.fingerprint and a.fingerprint == c.fingerprint
    assert make_target("chimera_c12").fingerprint == make_target("chimera_c12").fingerprint


class _Reporting(dimod.Sampler, dimod.Structured):
    """A structured device that answers with its own timing and problem id, as a QPU does."""

    def __init__(self, graph, anneal_us):
        from atmexp.solvers.emulator import QpuEmulatorSampler

        self.inner = QpuEmulatorSampler(graph, seed=0)
        self.anneal_us = anneal_us
        self.n = 0

    nodelist = property(lambda self: self.inner.nodelist)
    edgelist = property(lambda self: self.inner.edgelist)
    properties = property(lambda self: {"h_range": [-2, 2], "j_range": [-1, 1]})
    parameters = property(lambda self: {"num_reads": [], "annealing_time": []})

    def sample(self, bqm, **kw):
        ss = self.inner.sample(bqm, **kw)
        self.n += 1
        ss.info.update(
            problem_id=f"p{self.n}",
            timing={"qpu_anneal_time_per_sample": self.anneal_us, "qpu_access_time": 1000.0 + kw["num_reads"]},
        )
        return ss


def test_t99_uses_the_anneal_time_the_device_reports_and_gauges_keep_every_call(compose_cfg):
    """A device reporting 33 µs per anneal while the config says 20: T99 is on the device's 33 µs;
    with 3 gauges of 10 reads each and reads split at 4 per call, every one of the 9 calls keeps
    its id and timing, and the totals add up."""
    from atmexp.solvers.base import SOLVERS
    from atmexp.solvers.sampling import sample

    g = nx.grid_2d_graph(3, 3)
    g = nx.convert_node_labels_to_integers(g)
    bqm = dimod.BinaryQuadraticModel({"a": 0.5, "b": -0.5}, {("a", "b"): 1.0}, 0.0, "BINARY")
    chains = {"a": (0, 1), "b": (2,)}
    solver = SOLVERS.get("qpu_emulator")(SOLVERS.schema("qpu_emulator")(num_reads=30, num_gauges=3))
    device = _Reporting(g, 33.0)
    solver.sampler = lambda target: device
    solver.max_reads_per_call = 4
    out = sample(solver, bqm, target=None, chains=chains, chain_strength=2.0, chain_break="majority_vote")
    assert out.time_per_read_us == 33.0
    calls = out.info["calls"]
    assert [c["num_reads"] for c in calls] == [4, 3, 3] * 3
    assert out.info["problem_ids"] == [f"p{i}" for i in range(1, 10)]
    assert out.info["timing"]["qpu_access_time"] == pytest.approx(9 * 1000.0 + 30)
    assert all(c["auto_scale_factor"] == pytest.approx(0.5) for c in calls)  # chain coupling -2 fills [-1, 1]
    assert out.sampleset.record.num_occurrences.sum() == 30
