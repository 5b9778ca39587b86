"""Submitted problems: validation, a queue per solver, the emulator's answers, status and cancel.

A problem goes PENDING → IN_PROGRESS → COMPLETED (or FAILED, or CANCELLED while still PENDING),
as on Leap. Each solver has one worker thread, as a QPU runs one problem at a time; problems for
different solvers run side by side.

Submission rules (a violation is the job's error item, ``error_code`` 400, as SAPI answers a bad
job in a batch): the solver exists and its ``graph_id`` is current; ``type`` is ising or qubo; the
data decode against the solver's qubits and couplers; every parameter is one of the solver's
``parameters`` and within its property range; and the run fits ``problem_run_duration_range``:

.. math::  (T_a + T_{rt}) \\cdot R + T_{pt} \\le \\max(\\texttt{problem\\_run\\_duration\\_range})

with T_a the annealing time, T_rt and T_pt the readout and programming thermalizations, R the
reads (the rule the client's ``max_num_reads`` applies). An ``anneal_schedule`` (then T_a is its
last point's time; never with ``annealing_time``) must pass
:func:`atmexp.schedules.validate.check_schedule` with the solver's properties, a reverse one (it
starts at s = 1) with an ``initial_state``: the client sends one value per qubit of the chip,
−1/+1 (ising) or 0/1 (qubo), 3 for a qubit the problem does not use, and every qubit the problem
uses needs a value (docs/qpu.md, "Anneal schedules").

Seeds: a problem's samples depend only on the service's ``seed``, the problem (solver, type, data,
parameters) and how many identical problems this service ran before it, so a restarted service
answers the same sequence of submissions with the same samples, and a repeated submission gets
fresh reads, as a QPU gives. Couplers submitted with J = 0 are left out of the emulated problem (no
control error on them), so a problem gets the same dynamics through the service as in-process.
"""

from __future__ import annotations

import hashlib
import logging
import queue
import threading
import uuid
from collections import defaultdict
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

import dimod
import numpy as np

from atmexp.fingerprint import fingerprint
from atmexp.sapi.codec import ProblemDataError, QuadraticProblem, decode_problem, encode_answer
from atmexp.sapi.solvers import PARAMETERS, EmulatedSolver
from atmexp.schedules.validate import ScheduleError, check_schedule

log = logging.getLogger(__name__)

ONGOING = ("PENDING", "IN_PROGRESS")
TERMINAL = ("COMPLETED", "FAILED", "CANCELLED")


class JobError(Exception):
    """A job SAPI refuses: its ``error_code`` and ``error_msg``."""

    def __init__(self, code: int, msg: str):
        super().__init__(msg)
        self.code, self.msg = code, msg

    def item(self) -> dict:
        return {"error_code": self.code, "error_msg": self.msg}


def _now() -> str:
    return datetime.now(UTC).isoformat()


@dataclass(eq=False)
class Problem:
    id: str
    solver: EmulatedSolver
    type: str
    label: str | None
    params: dict
    data: dict
    seed: int
    decoded: QuadraticProblem | None
    #: The run's settings, every default filled (:func:`check_params`, at submission).
    run: dict = field(default_factory=dict)
    submitted_on: str = field(default_factory=_now)
    status: str = "PENDING"
    solved_on: str | None = None
    answer: dict | None = None
    error: str | None = None
    messages: list[dict] = field(default_factory=list)

    def status_dict(self, *, answer: bool = False) -> dict:
        out: dict[str, Any] = {
            "id": self.id,
            "type": self.type,
            "solver": self.solver.identity,
            "label": self.label,
            "status": self.status,
            "submitted_on": self.submitted_on,
            "solved_on": self.solved_on,
        }
        if self.status == "FAILED":
            out["error_message"] = self.error
        if answer and self.answer is not None:
            out["answer"] = self.answer
        return out

    def info(self) -> dict:
        return {
            "id": self.id,
            "data": self.data,
            "params": self.params,
            "metadata": {
                "solver": self.solver.identity,
                "type": self.type,
                "label": self.label,
                "status": self.status,
                "submitted_by": "atmexp-sapi-user",
                "submitted_on": self.submitted_on,
                "solved_on": self.solved_on,
                "messages": self.messages,
            },
            "answer": self.answer,
        }


def _number(params: dict, key: str, default: float, lo: float, hi: float, *, integer: bool = False) -> float:
    value = params.get(key, default)
    ok_type = isinstance(value, int) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok_type:
        raise JobError(400, f"parameter {key}={value!r} must be {'an integer' if integer else 'a number'}")
    if not lo <= value <= hi:
        raise JobError(400, f"parameter {key}={value} is outside its range [{lo}, {hi}]")
    return value


def check_params(solver: EmulatedSolver, params: dict) -> dict:
    """The run's settings from a job's ``params``, every default filled; :class:`JobError` (400)
    for an unknown parameter or a value out of the solver's ranges."""
    props = solver.properties
    unknown = sorted(set(params) - (set(PARAMETERS) - {"label"}))
    if unknown:
        raise JobError(
            400,
            f"unknown parameter {unknown[0]!r} for solver {solver.name}; allowed: "
            f"{', '.join(sorted(set(PARAMETERS) - {'label'}))}",
        )
    run = {
        "num_reads": int(_number(params, "num_reads", 1, *props["num_reads_range"], integer=True)),
        **_anneal(params, props),
        "programming_thermalization": float(
            _number(
                params,
                "programming_thermalization",
                props["default_programming_thermalization"],
                *props["programming_thermalization_range"],
            )
        ),
        "readout_thermalization": float(
            _number(
                params,
                "readout_thermalization",
                props["default_readout_thermalization"],
                *props["readout_thermalization_range"],
            )
        ),
    }
    run["answer_mode"] = params.get("answer_mode", "histogram")
    if run["answer_mode"] not in ("histogram", "raw"):
        raise JobError(
            400, f"parameter answer_mode={run['answer_mode']!r} is not allowed; allowed values: histogram, raw"
        )
    run["auto_scale"] = params.get("auto_scale", True)
    if not isinstance(run["auto_scale"], bool):
        raise JobError(400, f"parameter auto_scale={run['auto_scale']!r} must be a boolean")
    run["max_answers"] = int(_number(params, "max_answers", run["num_reads"], 1, run["num_reads"], integer=True))
    duration = (run["annealing_time"] + run["readout_thermalization"]) * run["num_reads"] + run[
        "programming_thermalization"
    ]
    limit = props["problem_run_duration_range"][1]
    if duration > limit:
        raise JobError(
            400,
            f"problem run duration {duration:g} us = (annealing_time {run['annealing_time']:g} + "
            f"readout_thermalization {run['readout_thermalization']:g}) * num_reads {run['num_reads']} + "
            f"programming_thermalization {run['programming_thermalization']:g} exceeds "
            f"problem_run_duration_range [0, {limit:g}] us",
        )
    return run


def _anneal(params: dict, props: dict) -> dict:
    """``annealing_time`` (a schedule's duration), ``anneal_schedule``, ``reverse`` and
    ``reinitialize_state`` of a job; :class:`JobError` (400) for a schedule that breaks a rule."""
    schedule = params.get("anneal_schedule")
    if schedule is None:
        if "initial_state" in params:
            raise JobError(400, "parameter initial_state needs a reverse anneal_schedule (one that starts at s = 1)")
        time = _number(params, "annealing_time", props["default_annealing_time"], *props["annealing_time_range"])
        return {"annealing_time": float(time), "anneal_schedule": None, "reverse": False, "reinitialize_state": True}
    if "annealing_time" in params:
        raise JobError(400, "set only one of the parameters anneal_schedule and annealing_time")
    if not isinstance(schedule, list):
        raise JobError(400, f"parameter anneal_schedule={schedule!r} must be a list of [t, s] points")
    try:
        check_schedule(schedule, properties=props, initial_state="initial_state" in params)
    except ScheduleError as exc:
        raise JobError(400, f"parameter anneal_schedule breaks the rule {exc}") from None
    reinit = params.get("reinitialize_state", True)
    if not isinstance(reinit, bool):
        raise JobError(400, f"parameter reinitialize_state={reinit!r} must be a boolean")
    points = [[float(t), float(s)] for t, s in schedule]
    return {
        "annealing_time": points[-1][0],
        "anneal_schedule": points,
        "reverse": points[0][1] == 1,
        "reinitialize_state": reinit,
    }


def decode_initial_state(values: Any, *, active: list[int], num_qubits: int, vartype: str) -> dict[int, int]:
    """The initial state of the ``active`` qubits from the client's list (one value per qubit of the
    chip, 3 for an unused one); :class:`JobError` (400) for a wrong length, value or a used qubit
    without a value.

    >>> decode_initial_state([3, -1, 1, 3], active=[1, 2], num_qubits=4, vartype="ising")
    {1: -1, 2: 1}
    """
    allowed = (-1, 1) if vartype == "ising" else (0, 1)
    if not isinstance(values, list) or len(values) != num_qubits:
        raise JobError(400, f"parameter initial_state must be a list of {num_qubits} values, one per qubit")
    bad = next((v for v in values if v not in (*allowed, 3) or isinstance(v, bool)), None)
    if bad is not None:
        raise JobError(
            400,
            f"parameter initial_state has the value {bad!r}; allowed values: {allowed[0]}, {allowed[1]}, 3 (unused)",
        )
    unset = [q for q in active if values[q] == 3]
    if unset:
        raise JobError(400, f"parameter initial_state gives no value (3) to the problem's qubit(s) {unset[:5]}")
    return {q: int(values[q]) for q in active}


def run_problem(problem: Problem) -> dict:
    """The emulator's ``qp`` answer to ``problem`` (raises ``ValueError`` for a problem it refuses,
    e.g. coefficients outside the ranges with ``auto_scale`` off)."""
    solver, p = problem.solver, problem.decoded
    run = problem.run
    vartype = dimod.SPIN if problem.type == "ising" else dimod.BINARY
    index = {int(q): i for i, q in enumerate(p.active.tolist())}
    keep = p.j != 0.0
    u = np.array([index[int(q)] for q in p.u[keep]], dtype=np.int64)
    v = np.array([index[int(q)] for q in p.v[keep]], dtype=np.int64)
    bqm = dimod.BinaryQuadraticModel.from_numpy_vectors(
        p.h, (u, v, p.j[keep]), 0.0, vartype, variable_order=p.active.tolist()
    )
    anneal = (
        {"annealing_time": run["annealing_time"]}
        if run["anneal_schedule"] is None
        else {"anneal_schedule": run["anneal_schedule"]}
    )
    if run["reverse"]:
        anneal.update(initial_state=run["initial_state"], reinitialize_state=run["reinitialize_state"])
    ss = solver.sampler.sample(
        bqm,
        num_reads=run["num_reads"],
        **anneal,
        seed=problem.seed,
        auto_scale=run["auto_scale"],
        answer_mode=run["answer_mode"],
    )
    cols = [ss.variables.index(q) for q in p.active.tolist()]
    rows = slice(0, run["max_answers"])
    timing = solver.timing(
        num_reads=run["num_reads"],
        annealing_time=run["annealing_time"],
        num_active=len(p.active),
        programming_thermalization=run["programming_thermalization"],
        readout_thermalization=run["readout_thermalization"],
        reverse=run["reverse"],
        reinitialize_state=run["reinitialize_state"],
    )
    return encode_answer(
        solutions=ss.record.sample[rows][:, cols],
        active=p.active,
        energies=ss.record.energy[rows],
        num_occurrences=ss.record.num_occurrences[rows],
        num_variables=solver.num_qubits,
        timing=timing,
    )


class ProblemStore:
    """Every problem this service was given, and one worker per solver that runs them in turn."""

    def __init__(self, solvers: list[EmulatedSolver], *, seed: int = 0):
        self.solvers = {s.name: s for s in solvers}
        self.seed = seed
        self._problems: dict[str, Problem] = {}
        self._repeats: dict[str, int] = defaultdict(int)
        self._lock = threading.Condition()
        self._queues = {name: queue.Queue() for name in self.solvers}
        self._closing = threading.Event()
        self._workers = [
            threading.Thread(target=self._work, args=(name,), name=f"sapi-{name}", daemon=True) for name in self.solvers
        ]
        for w in self._workers:
            w.start()

    # --------------------------------------------------------------------------- submission
    def submit(self, job: Any) -> dict:
        """A job's initial status, or its error item."""
        try:
            problem = self._accept(job)
        except JobError as exc:
            return exc.item()
        with self._lock:
            self._problems[problem.id] = problem
        self._queues[problem.solver.name].put(problem)
        log.info(
            "problem %s for %s: %s reads, label %r",
            problem.id,
            problem.solver.name,
            problem.params.get("num_reads", 1),
            problem.label,
        )
        return problem.status_dict()

    def _accept(self, job: Any) -> Problem:
        if not isinstance(job, dict):
            raise JobError(400, "a job must be a JSON object with solver, data, type and params")
        ident = job.get("solver")
        name = ident.get("name") if isinstance(ident, dict) else ident
        solver = self.solvers.get(name)
        if solver is None:
            raise JobError(404, f"solver {name!r} not found; available: {', '.join(self.solvers)}")
        graph_id = (ident.get("version") or {}).get("graph_id") if isinstance(ident, dict) else None
        if graph_id is not None and graph_id != solver.identity["version"]["graph_id"]:
            raise JobError(
                404,
                f"solver {name!r} with graph_id {graph_id!r} not found; its current graph_id is "
                f"{solver.identity['version']['graph_id']!r} (the working graph changed)",
            )
        ptype = job.get("type")
        if ptype not in ("ising", "qubo"):
            raise JobError(400, f"problem type {ptype!r} is not supported by {name}; allowed values: ising, qubo")
        params = job.get("params") or {}
        if not isinstance(params, dict):
            raise JobError(400, "params must be a JSON object")
        run = check_params(solver, params)
        data = job.get("data") or {}
        try:
            decoded = decode_problem(data, qubits=solver.qubits, couplers=solver.couplers)
        except ProblemDataError as exc:
            raise JobError(400, str(exc)) from None
        if run["reverse"]:
            run["initial_state"] = decode_initial_state(
                params["initial_state"], active=decoded.active.tolist(), num_qubits=solver.num_qubits, vartype=ptype
            )
        content = fingerprint(
            {
                "solver": solver.identity,
                "type": ptype,
                "params": params,
                "lin": data.get("lin"),
                "quad": data.get("quad"),
            }
        )
        with self._lock:
            repeat = self._repeats[content]
            self._repeats[content] += 1
        digest = hashlib.sha256(f"{self.seed}:{content}:{repeat}".encode()).digest()
        return Problem(
            id=str(uuid.uuid4()),
            solver=solver,
            type=ptype,
            label=job.get("label"),
            params=params,
            data=data,
            seed=int.from_bytes(digest[:16], "little"),
            decoded=decoded,
            run=run,
        )

    # --------------------------------------------------------------------------- the workers
    def _work(self, name: str) -> None:
        q = self._queues[name]
        while not self._closing.is_set():
            try:
                problem = q.get(timeout=0.2)
            except queue.Empty:
                continue
            with self._lock:
                if problem.status != "PENDING":
                    continue  # cancelled while queued
                problem.status = "IN_PROGRESS"
                self._lock.notify_all()
            try:
                answer, error = run_problem(problem), None
            except ValueError as exc:  # what the emulator refuses, as a QPU fails the problem
                answer, error = None, str(exc)
            except Exception as exc:  # noqa: BLE001  (reported as the problem's failure)
                log.exception("problem %s failed", problem.id)
                answer, error = None, f"internal error: {type(exc).__name__}: {exc}"
            with self._lock:  # the status last: a reader never sees COMPLETED or FAILED without its answer or error
                problem.solved_on = _now()
                problem.decoded = None
                if error is None:
                    problem.answer = answer
                    problem.status = "COMPLETED"
                else:
                    problem.error = error
                    problem.messages.append({"timestamp": problem.solved_on, "message": error, "severity": "ERROR"})
                    problem.status = "FAILED"
                self._lock.notify_all()
            log.info("problem %s %s", problem.id, problem.status)

    def load(self, name: str) -> float:
        """The solver's queue, as SAPI's ``avg_load``: queued problems over queued plus one."""
        n = self._queues[name].qsize()
        return n / (n + 1)

    def close(self) -> None:
        self._closing.set()
        with self._lock:
            self._lock.notify_all()

    # --------------------------------------------------------------------------- queries
    # Every view of a problem is built under the lock, so that it is consistent with itself.
    def view(self, problem_id: str, what: str = "status") -> Any:
        """A problem's ``status`` (``status_dict``), ``answer`` (status with the answer),
        ``info`` or ``messages``; None for an unknown id."""
        with self._lock:
            p = self._problems.get(problem_id)
            if p is None:
                return None
            if what == "info":
                return p.info()
            if what == "messages":
                return list(p.messages)
            if what == "answer_only":
                return p.answer
            return p.status_dict(answer=what == "answer")

    def finished(self, ids: list[str]) -> bool:
        """Whether one of ``ids`` is finished or unknown, or the service stops (long polling ends)."""
        with self._lock:
            return self._closing.is_set() or any(
                self._problems.get(i) is None or self._problems[i].status in TERMINAL for i in ids
            )

    def search(self, *, label: str | None, status: str | None, solver: str | None, max_results: int) -> list[dict]:
        with self._lock:
            found = [
                p.status_dict()
                for p in reversed(list(self._problems.values()))
                if (label is None or p.label == label)
                and (status is None or p.status == status)
                and (solver is None or p.solver.name == solver)
            ]
        return found[:max_results]

    def cancel(self, problem_id: str) -> dict:
        with self._lock:
            problem = self._problems.get(problem_id)
            if problem is None:
                return {"error_code": 404, "error_msg": f"problem {problem_id!r} not found"}
            if problem.status == "PENDING":
                problem.status, problem.solved_on = "CANCELLED", _now()
                self._lock.notify_all()
                return problem.status_dict()
            if problem.status == "IN_PROGRESS":
                return {"error_code": 409, "error_msg": "Problem is in progress and cannot be cancelled."}
            return {"error_code": 409, "error_msg": "Problem has been finished."}
