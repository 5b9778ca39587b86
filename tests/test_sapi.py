"""The local Solver API service (atmexp.sapi) through the real dwave-cloud-client and dwave-system.

The protocol is checked by round trips: the client encodes a problem and the service's decoder
reads it; the service encodes an answer and the client's decoders read it. Against a running
service, what the client sees is checked against values worked out independently: energies
recomputed from the model, the ground state of a small model by brute force, the timing against
the client's own ``estimate_qpu_access_time``.
"""

from __future__ import annotations

import itertools
import os
import re
import signal
import subprocess
import sys

import dimod
import numpy as np
import pytest
import requests
from conftest import SapiService

from atmexp.sapi.codec import decode_problem, encode_answer
from atmexp.sapi.problems import ProblemStore, run_problem
from atmexp.sapi.solvers import MODELS, make_solvers, nominal_qubits


@pytest.fixture(scope="module")
def c16():
    return make_solvers(["chimera_c16"])[0]


def _client_solver(emulated):
    from dwave.cloud.solver import StructuredSolver

    return StructuredSolver(client=None, data=emulated.description())


# ------------------------------------------------------------------------------------ the codec


def test_problem_encoded_by_the_client_decodes_in_the_service(c16):
    """Random h on some qubits (others inactive) and J on some of their couplers, both directions of
    a coupler summed, as the client encodes them."""
    from dwave.cloud.coders import encode_problem_as_qp

    rng = np.random.default_rng(3)
    solver = _client_solver(c16)
    active = set(rng.choice(c16.qubits, size=40, replace=False).tolist()) | {0, 4}
    edges = [(u, v) for u, v in c16.couplers if u in active and v in active]
    linear = {q: float(rng.normal()) for q in active}
    quadratic = {e: float(rng.normal()) for e in edges}
    quadratic[(4, 0)] = 0.25  # the reverse of coupler (0, 4): the client adds it to (0, 4)
    data = encode_problem_as_qp(solver, linear, quadratic, offset=1.5)
    p = decode_problem(data, qubits=c16.qubits, couplers=c16.couplers)
    assert p.active.tolist() == sorted(active)
    assert dict(zip(p.active.tolist(), p.h.tolist())) == linear
    got = {(u, v): j for u, v, j in zip(p.u.tolist(), p.v.tolist(), p.j.tolist())}
    want = {e: quadratic.get(e, 0.0) for e in edges}
    want[(0, 4)] = quadratic.get((0, 4), 0.0) + 0.25
    assert got == pytest.approx(want) and p.offset == 1.5


def test_answer_encoded_by_the_service_decodes_in_the_client(c16):
    """Both of the client's decoders (numpy and pure Python) read back every solution, energy and
    count, for SPIN (±1) and BINARY (0/1) answers, with active sets not a multiple of 8."""
    from dwave.cloud.coders import decode_qp, decode_qp_numpy

    rng = np.random.default_rng(5)
    active = np.array(sorted(rng.choice(c16.qubits, size=13, replace=False)))
    for ptype, values in (("ising", (-1, 1)), ("qubo", (0, 1))):
        sols = rng.choice(values, size=(6, len(active)))
        energies, occ = rng.normal(size=6), rng.integers(1, 50, size=6)
        answer = encode_answer(
            solutions=sols,
            active=active,
            energies=energies,
            num_occurrences=occ,
            num_variables=c16.num_qubits,
            timing={"qpu_access_time": 1.0},
        )
        for decode in (decode_qp_numpy, decode_qp):
            out = decode({"type": ptype, "answer": dict(answer)})
            full = np.asarray(out["solutions"])
            assert full.shape == (6, 2048)
            assert np.array_equal(full[:, active], sols)
            assert np.allclose(out["energies"], energies) and list(out["num_occurrences"]) == occ.tolist()
            assert list(out["active_variables"]) == active.tolist()


def test_every_solver_description_is_a_client_structured_solver():
    """The client accepts each description; the properties carry the ranges and the emulated label."""
    for emulated in make_solvers(list(MODELS)):
        solver = _client_solver(emulated)
        props = solver.properties
        assert solver.qpu and solver.name == emulated.name and solver.graph_id
        assert props["emulated"] is True and props["device_kind"] == "simulated" and "emulated" in props["tags"]
        for key in (
            "num_reads_range",
            "annealing_time_range",
            "problem_run_duration_range",
            "h_range",
            "j_range",
            "extended_j_range",
            "max_anneal_schedule_points",
            "default_programming_thermalization",
            "default_readout_thermalization",
            "problem_timing_data",
            "parameters",
        ):
            assert key in props, key
        assert props["num_qubits"] == nominal_qubits(emulated.target.family, emulated.target.shape)
        assert len(solver.nodes) == emulated.target.graph.number_of_nodes()
        assert len(solver.undirected_edges) == emulated.target.graph.number_of_edges()
        # the largest run the solver takes, by the client's formula: (1e6 - 1000) / 20 = 49950 > 10000
        assert solver.max_num_reads(annealing_time=20) == 10000
        assert solver.max_num_reads(annealing_time=200) == int((1e6 - 1000) // 200)


# ------------------------------------------------------------------------------------ a running service


def _sampler(service, **kw):
    from dwave.system import DWaveSampler

    return DWaveSampler(endpoint=service.endpoint, token=service.token, **kw)


def test_plain_ocean_script_samples_through_the_service(sapi):
    """DWaveSampler + EmbeddingComposite as in any Ocean script: the ground state of a 6-spin
    frustrated model (brute force), energies that are the model's own, problem id, label and timing."""
    from dwave.system import EmbeddingComposite

    bqm = dimod.BinaryQuadraticModel(
        {i: 0.3 * (-1) ** i for i in range(6)},
        {(i, j): 1.0 for i, j in itertools.combinations(range(6), 2) if (i + j) % 3},
        0.7,
        "SPIN",
    )
    ground = min(bqm.energy(dict(zip(range(6), s))) for s in itertools.product((-1, 1), repeat=6))
    with _sampler(sapi, solver={"topology__type": "pegasus"}) as qpu:
        assert qpu.solver.name == "emulated_Advantage_P16" and qpu.properties["emulated"] is True
        ss = EmbeddingComposite(qpu).sample(bqm, num_reads=200, label="ocean script")
        assert ss.first.energy == pytest.approx(ground)
        assert np.allclose(ss.record.energy, bqm.energies(ss))
        assert ss.record.num_occurrences.sum() == 200
        assert ss.info["problem_label"] == "ocean script" and ss.info["problem_id"]
        assert ss.info["timing"]["qpu_anneal_time_per_sample"] == 20.0


def test_timing_is_what_the_client_estimates_and_the_answer_modes(sapi):
    """The answer's qpu_access_time equals the client's estimate_qpu_access_time for the active
    qubits; raw mode returns one row per read, histogram unique rows; a QUBO answers in 0/1."""
    with _sampler(sapi, solver={"name": "emulated_DW_2000Q_C16"}) as qpu:
        u, v = qpu.edgelist[0]
        w = next(b for a, b in qpu.edgelist if a == v and b != u)
        ising = dimod.BinaryQuadraticModel({u: 0.5, v: -0.2, w: 0.1}, {(u, v): -1.0, (v, w): 0.5}, 0.0, "SPIN")
        raw = qpu.sample(ising, num_reads=50, answer_mode="raw", annealing_time=35.0, readout_thermalization=5.0)
        hist = qpu.sample(ising, num_reads=50)
        qubo = qpu.sample(ising.change_vartype("BINARY", inplace=False), num_reads=30)
        assert len(raw) == 50 and set(raw.record.num_occurrences) == {1}
        assert len(hist) <= 8 and hist.record.num_occurrences.sum() == 50
        assert len({tuple(r) for r in hist.record.sample}) == len(hist)
        assert set(np.unique(qubo.record.sample)) <= {0, 1} and np.allclose(
            qubo.record.energy, qubo.data_vectors["energy"]
        )
        est = qpu.solver.estimate_qpu_access_time(3, num_reads=50, annealing_time=35.0, readout_thermalization=5.0)
        assert raw.info["timing"]["qpu_access_time"] == pytest.approx(est)
        assert raw.info["timing"]["qpu_anneal_time_per_sample"] == 35.0
        # 2000Q: readout 10^2.2975 us per read, delay 20.54 + 5 us, programming 10536.81 + 1000 us
        assert est == pytest.approx(50 * (35.0 + 10**2.2975416678181597 + 25.54) + 11536.81)


def test_bad_submissions_and_failed_problems_are_the_clients_errors(sapi):
    """A parameter out of range and an out-of-range coefficient with auto_scale off reach the client
    as SolverFailureError with the service's message; an unknown parameter the client refuses itself."""
    from dwave.cloud.exceptions import SolverFailureError

    with _sampler(sapi, solver={"name": "emulated_DW_2X_C12"}) as qpu:
        u, v = qpu.edgelist[0]
        bqm = dimod.BinaryQuadraticModel({u: 0.5}, {(u, v): -3.0}, 0.0, "SPIN")
        with pytest.raises(SolverFailureError, match=r"num_reads=20000 is outside its range \[1, 10000\]"):
            qpu.sample(bqm, num_reads=20000).resolve()
        with pytest.raises(SolverFailureError, match="problem run duration .* exceeds problem_run_duration_range"):
            qpu.sample(bqm, num_reads=1000, annealing_time=1500.0).resolve()
        with pytest.raises(SolverFailureError, match="outside h_range/j_range with auto_scale=False"):
            qpu.sample(bqm, num_reads=10, auto_scale=False).resolve()
        with pytest.raises(KeyError, match="flux_biases"):
            qpu.sample(bqm, num_reads=10, flux_biases=[0.0] * 1152)


def test_pause_and_reverse_schedules_through_the_client(sapi):
    """A pause and a reverse anneal through DWaveSampler: the service receives the schedule and the
    initial state as the client encodes them (one value per qubit of the chip, 3 for unused ones),
    charges the schedule's whole duration per read, and its timing is the client's estimate,
    reverse-annealing deltas included (2000Q: +586.38 µs per read with reinitialize_state)."""
    pause = [[0.0, 0.0], [8.0, 0.4], [18.0, 0.4], [30.0, 1.0]]
    reverse = [[0.0, 1.0], [11.0, 0.45], [16.0, 0.45], [27.0, 1.0]]
    with _sampler(sapi, solver={"name": "emulated_DW_2000Q_C16"}) as qpu:
        u, v = qpu.edgelist[0]
        w = next(b for a, b in qpu.edgelist if a == v and b != u)
        bqm = dimod.BinaryQuadraticModel({u: 0.5, v: -0.2, w: 0.1}, {(u, v): -1.0, (v, w): 0.5}, 0.0, "SPIN")
        paused = qpu.sample(bqm, num_reads=40, anneal_schedule=pause)
        assert paused.info["timing"]["qpu_anneal_time_per_sample"] == 30.0
        est = qpu.solver.estimate_qpu_access_time(3, num_reads=40, anneal_schedule=pause)
        assert paused.info["timing"]["qpu_access_time"] == pytest.approx(est)
        assert est == pytest.approx(40 * (30.0 + 10**2.2975416678181597 + 20.54) + 11536.81)

        state = {u: 1, v: 1, w: -1}
        rev = qpu.sample(bqm, num_reads=40, anneal_schedule=reverse, initial_state=state, reinitialize_state=True)
        assert rev.info["timing"]["qpu_anneal_time_per_sample"] == 27.0
        est = qpu.solver.estimate_qpu_access_time(
            3, num_reads=40, anneal_schedule=reverse, initial_state=[1], reinitialize_state=True
        )
        assert rev.info["timing"]["qpu_access_time"] == pytest.approx(est)
        assert est == pytest.approx(40 * (27.0 + 10**2.2975416678181597 + 20.54 + 586.38) + 11536.81)
        info = requests.get(
            f"{sapi.endpoint}problems/{rev.info['problem_id']}/info", headers={"X-Auth-Token": sapi.token}, timeout=30
        ).json()
        sent = info["params"]["initial_state"]
        assert len(sent) == qpu.properties["num_qubits"] == 2048
        assert {q: sent[q] for q in (u, v, w)} == state and sent.count(3) == 2048 - 3
        assert info["params"]["anneal_schedule"] == reverse and "annealing_time" not in info["params"]


def test_bad_schedules_get_the_clients_error(sapi):
    """The service validates a schedule (atmexp.schedules.validate) and a bad one fails with the
    rule it breaks, as SolverFailureError in the client, which does not validate it itself."""
    from dwave.cloud.exceptions import SolverFailureError

    with _sampler(sapi, solver={"name": "emulated_DW_2000Q_C16"}) as qpu:
        u, v = qpu.edgelist[0]
        bqm = dimod.BinaryQuadraticModel({u: 0.5}, {(u, v): -1.0}, 0.0, "SPIN")
        cases = [
            ({"anneal_schedule": [[0, 0], [10, 0.2], [10.5, 1]]}, "max_slope"),
            ({"anneal_schedule": [[0, 0], [10, 0.5], [2001, 1]]}, "duration_range"),
            ({"anneal_schedule": [[0, 0], [10, 0.5], [10.005, 0.6], [20, 1]]}, "min_time_step"),
            ({"anneal_schedule": [[0, 0]] + [[i, i / 13] for i in range(1, 13)] + [[13, 1]]}, "max_points"),
            ({"anneal_schedule": [[0, 1], [10, 0.5], [20, 1]]}, "initial_state"),
            ({"anneal_schedule": [[0, 0], [20, 1]], "initial_state": {u: 1, v: 1}}, "reverse_start"),
            ({"anneal_schedule": [[0, 0], [20, 1]], "annealing_time": 20.0}, "set only one of"),
            (
                {"anneal_schedule": [[0, 1], [10, 0.5], [20, 1]], "initial_state": {u: 1}},
                f"gives no value (3) to the problem's qubit(s) [{v}]",
            ),
        ]
        for params, needle in cases:
            with pytest.raises(SolverFailureError, match=re.escape(needle)):
                qpu.sample(bqm, num_reads=10, **params).resolve()


def test_wrong_token_is_refused_as_leap_refuses_it(sapi):
    from dwave.cloud.exceptions import SolverAuthenticationError

    r = requests.get(sapi.endpoint + "solvers/remote/", headers={"X-Auth-Token": "wrong"}, timeout=10)
    assert r.status_code == 401 and r.json()["error_code"] == 401
    from dwave.cloud import Client

    with pytest.raises(SolverAuthenticationError):
        with Client(endpoint=sapi.endpoint, token="wrong") as client:
            client.get_solvers()


def test_one_job_gets_one_status_and_an_unknown_id_is_404(sapi, c16):
    """A POST of one job (not a list) gets one status object, as the client's api.Problems.submit_problem
    expects; a poll naming an unknown problem is HTTP 404."""
    from dwave.cloud.api import Problems
    from dwave.cloud.api.models import ProblemData
    from dwave.cloud.coders import encode_problem_as_qp

    u, v = c16.couplers[0]
    data = encode_problem_as_qp(_client_solver(c16), {u: 1.0}, {(u, v): -0.5})
    with Problems(endpoint=sapi.endpoint, token=sapi.token) as api:
        status = api.submit_problem(
            data=ProblemData.model_validate(data),
            params={"num_reads": 5},
            solver=_client_solver(c16).identity,
            type="ising",
            label="single",
        )
        assert status.label == "single" and status.status in ("PENDING", "IN_PROGRESS", "COMPLETED")
    r = requests.get(
        sapi.endpoint + "problems/",
        params={"id": "no-such-problem", "timeout": 5},
        headers={"X-Auth-Token": sapi.token},
        timeout=10,
    )
    assert r.status_code == 404 and "no-such-problem" in r.json()["error_msg"]


def test_cancel_a_queued_problem_and_find_problems_by_label(sapi):
    """Two problems for one solver run one after the other: the second, cancelled while the first
    runs, ends CANCELLED; a label finds its problem in the service's problem list."""
    from dwave.cloud import Client
    from dwave.cloud.exceptions import CanceledFutureError

    with Client(endpoint=sapi.endpoint, token=sapi.token) as client:
        solver = client.get_solver(name="emulated_Advantage2")
        h = {q: 0.01 for q in solver.nodes}
        first = solver.sample_ising(h, {}, num_reads=2000, label="long one")
        second = solver.sample_ising({min(solver.nodes): 1.0}, {}, num_reads=10, label="to cancel")
        second.wait_id()
        second.cancel()
        with pytest.raises(CanceledFutureError):
            second.result()
        first.result()
    listed = requests.get(
        sapi.endpoint + "problems/", params={"label": "long one"}, headers={"X-Auth-Token": sapi.token}, timeout=10
    ).json()
    assert [p["id"] for p in listed] == [first.id] and listed[0]["status"] == "COMPLETED"
    status = requests.get(sapi.endpoint + f"problems/{second.id}/", headers={"X-Auth-Token": sapi.token}, timeout=10)
    assert status.json()["status"] == "CANCELLED"


def test_samples_depend_on_the_seed_and_the_problem_only(c16):
    """The same submissions to a fresh service give the same samples; a repeated one gets fresh reads."""
    from dwave.cloud.coders import encode_problem_as_qp

    u, v = c16.couplers[0]
    # weak and unscaled, so that every read is close to a coin toss per qubit
    data = encode_problem_as_qp(_client_solver(c16), {u: 0.001, v: -0.001}, {(u, v): 0.001})
    job = {
        "solver": c16.identity,
        "data": data,
        "type": "ising",
        "params": {"num_reads": 300, "answer_mode": "raw", "auto_scale": False},
    }

    def answers(seed):
        store = ProblemStore([c16], seed=seed)
        try:
            problems = [store._accept(dict(job)) for _ in range(2)]
            return [run_problem(p)["solutions"] for p in problems]
        finally:
            store.close()

    a, b = answers(0), answers(0)
    assert a == b and a[0] != a[1]
    assert answers(1)[0] != a[0]


@pytest.mark.e2e
def test_service_command_starts_reports_and_stops_cleanly(tmp_path):
    """--yield removes that share of qubits (a new graph_id); SIGTERM stops it with exit code 0; a
    missing token or a bad setting is one line and exit code 2."""
    full = make_solvers(["chimera_c16"])[0]
    service = SapiService(tmp_path, "--solvers", "chimera_c16", "--yield", "0.99", "--yield-seed", "4")
    try:
        from dwave.cloud import Client

        with Client(endpoint=service.endpoint, token=service.token) as client:
            (solver,) = client.get_solvers()
        assert len(solver.nodes) == 2048 - round(0.01 * 2048)
        assert solver.graph_id != full.identity["version"]["graph_id"]
    finally:
        service.proc.send_signal(signal.SIGTERM)
        assert service.proc.wait(timeout=30) == 0
    assert "atmexp.sapi: stopped" in service.log.read_text()
    env = {k: v for k, v in os.environ.items() if k != "ATMEXP_SAPI_TOKEN"}
    for args, message in (
        (["--port", "0"], "give --token"),
        (["--token", "t", "--set", "noise_h_sigma=-1"], "noise_h_sigma=-1"),
        (["--token", "t", "--solvers", "chimera_c99"], "chimera_c99"),
    ):
        out = subprocess.run(
            [sys.executable, "-m", "atmexp.sapi", *args], capture_output=True, text=True, env=env, timeout=120
        )
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
