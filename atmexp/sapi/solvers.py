"""The emulated QPU solvers the local Solver API service offers, one per hardware target.

=====================  ============  =============  ===========================================
solver name            target        emulates       ranges and timing taken from
=====================  ============  =============  ===========================================
emulated_DW_2X_C12     chimera_c12   D-Wave 2X      the 2000Q's (no 2X data is published here)
emulated_DW_2000Q_C16  chimera_c16   D-Wave 2000Q   DW_2000Q_6
emulated_Advantage_P16 pegasus_p16   Advantage      Advantage_system4.1
emulated_Advantage2    zephyr_z15    Advantage2     Advantage_system4.1 (Z15 working graph)
=====================  ============  =============  ===========================================

Each solver's description has the properties a structured QPU solver has on Leap (``qubits``,
``couplers``, ``topology``, ``h_range``, ``j_range``, ``extended_j_range``, ``num_reads_range``,
``annealing_time_range``, ``problem_run_duration_range``, ``max_anneal_schedule_points``, the
thermalization defaults and ranges, ``problem_timing_data``, ``parameters``) and says what it is:
``emulated: true``, ``device_kind: "simulated"``, the tag ``emulated`` and the emulator's settings.
Its ``parameters`` are the ones the emulator honours, so the client refuses any other before
submitting. The timing data are the August 2022 values dwave-cloud-client ships
(``dwave.cloud.testing.mocks.qpu_problem_timing_data``); an answer's timing follows the same model,
so ``Solver.estimate_qpu_access_time`` predicts it exactly, for an ``anneal_schedule`` too (its
last point's time is the anneal time, and a reverse anneal adds the timing data's
``reverse_annealing_*`` deltas to the programming and to each read's delay; docs/qpu.md,
"Anneal schedules"). The annealing-time range is the
emulator's, 1 to 2000 µs, on every solver (Advantage's own starts at 0.5 µs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from atmexp import __version__
from atmexp.embedding.targets import TARGETS, Target, make_target
from atmexp.fingerprint import fingerprint
from atmexp.solvers.emulator import (
    ANNEALING_TIME_RANGE_US,
    DEFAULT_ANNEALING_TIME_US,
    EmulatorSettings,
    QpuEmulatorSampler,
    timing_model,
)

#: Emulator settings each solver takes from the device it emulates, not from the service's options
#: (``readout_time_us``: an answer's readout follows the solver's timing data).
SOLVER_FIELDS = frozenset(
    {
        "h_range",
        "j_range",
        "programming_time_us",
        "programming_thermalization_us",
        "delay_between_reads_us",
        "readout_thermalization_us",
        "readout_time_us",
    }
)

#: The parameters a submitted problem may carry (besides ``x_``-prefixed ones, which are refused).
PARAMETERS = {
    "num_reads": "Number of reads (anneals), within num_reads_range.",
    "annealing_time": "Anneal duration in microseconds, within annealing_time_range; sets the emulator's sweeps.",
    "anneal_schedule": "Points [t us, s] of a piecewise-linear anneal (not with annealing_time); D-Wave's rules.",
    "initial_state": "A reverse anneal's state: per qubit, -1/+1 (ising) or 0/1 (qubo), 3 for an unused one.",
    "reinitialize_state": "Whether each read of a reverse anneal starts from initial_state (default true).",
    "answer_mode": "'histogram' (unique samples with counts, the default) or 'raw' (one row per read).",
    "auto_scale": "Rescale h and J into h_range and j_range by the largest coefficient (default true).",
    "max_answers": "At most this many answers: distinct samples in histogram mode, reads in raw mode.",
    "programming_thermalization": "Microseconds to wait after programming; within programming_thermalization_range.",
    "readout_thermalization": "Microseconds to wait after each read; within readout_thermalization_range.",
    "label": "Problem label.",
}


@dataclass(frozen=True)
class SolverModel:
    """What one emulated solver imitates: its name, hardware graph, ranges and timing data."""

    target: str
    name: str
    device: str
    timing_data: str
    h_range: tuple[float, float]
    j_range: tuple[float, float] = (-1.0, 1.0)
    extended_j_range: tuple[float, float] = (-2.0, 1.0)
    annealing_time_range: tuple[float, float] = ANNEALING_TIME_RANGE_US
    per_qubit_coupling_range: tuple[float, float] = (-9.0, 6.0)


MODELS: dict[str, SolverModel] = {
    m.target: m
    for m in (
        SolverModel("chimera_c12", "emulated_DW_2X_C12", "D-Wave 2X", "2000q", (-2.0, 2.0)),
        SolverModel("chimera_c16", "emulated_DW_2000Q_C16", "D-Wave 2000Q", "2000q", (-2.0, 2.0)),
        SolverModel(
            "pegasus_p16",
            "emulated_Advantage_P16",
            "Advantage",
            "advantage",
            (-4.0, 4.0),
            per_qubit_coupling_range=(-18.0, 15.0),
        ),
        SolverModel(
            "zephyr_z15",
            "emulated_Advantage2",
            "Advantage2",
            "advantage",
            (-4.0, 4.0),
            per_qubit_coupling_range=(-18.0, 15.0),
        ),
    )
}


def nominal_qubits(family: str, shape: tuple[int, ...]) -> int:
    """A chip's nominal qubit count (the answer's ``num_variables``), working or not.

    >>> nominal_qubits("chimera", (16, 16, 4)), nominal_qubits("pegasus", (16,)), nominal_qubits("zephyr", (15, 4))
    (2048, 5760, 7440)
    """
    if family == "chimera":
        m, n, t = shape
        return 2 * m * n * t
    if family == "pegasus":
        return 24 * shape[0] * (shape[0] - 1)
    m, t = shape
    return 4 * t * m * (2 * m + 1)


def readout_time_us(timing: dict, num_qubits: int) -> float:
    """Readout time per read for ``num_qubits`` active qubits, by the timing data's piecewise-linear
    model (``pwl_log_log``: log10 time against log10 qubits; ``pwl_linear``), as the client's
    ``estimate_qpu_access_time`` computes it."""
    params = timing["readout_time_model_parameters"]
    q, t = params[: len(params) // 2], params[len(params) // 2 :]
    if timing["readout_time_model"] == "pwl_log_log":
        return float(10 ** np.interp(math.log10(max(num_qubits, 1)), q, t))
    return float(np.interp(num_qubits, q, t))


@dataclass(frozen=True, eq=False)
class EmulatedSolver:
    """One solver of the service: its model, working graph and emulator."""

    model: SolverModel
    target: Target
    settings: dict
    seed: int

    @property
    def name(self) -> str:
        return self.model.name

    @cached_property
    def timing_data(self) -> dict:
        from dwave.cloud.testing.mocks import qpu_problem_timing_data

        return qpu_problem_timing_data(self.model.timing_data)

    @cached_property
    def qubits(self) -> list[int]:
        return sorted(int(q) for q in self.target.graph.nodes)

    @cached_property
    def couplers(self) -> list[tuple[int, int]]:
        return sorted((min(int(u), int(v)), max(int(u), int(v))) for u, v in self.target.graph.edges)

    @cached_property
    def identity(self) -> dict:
        graph_id = fingerprint({"qubits": self.qubits, "couplers": self.couplers})[:10]
        return {"name": self.name, "version": {"graph_id": graph_id}}

    @cached_property
    def num_qubits(self) -> int:
        return nominal_qubits(self.target.family, self.target.shape)

    @cached_property
    def sampler(self) -> QpuEmulatorSampler:
        return QpuEmulatorSampler(
            self.target.graph,
            topology_type=self.target.family,
            topology_shape=list(self.target.shape),
            **self.emulator_settings,
        )

    @cached_property
    def emulator_settings(self) -> dict:
        """The emulator's settings: the service's, with this solver's ranges and timing data."""
        t = self.timing_data
        return {
            **self.settings,
            "h_range": self.model.h_range,
            "j_range": self.model.j_range,
            "programming_time_us": t["typical_programming_time"],
            "programming_thermalization_us": t["default_programming_thermalization"],
            "delay_between_reads_us": t["qpu_delay_time_per_sample"],
            "readout_thermalization_us": t["default_readout_thermalization"],
        }

    @cached_property
    def properties(self) -> dict:
        m, t = self.model, self.timing_data
        settings = EmulatorSettings(**self.emulator_settings).to_dict()
        return {
            "category": "qpu",
            "emulated": True,
            "device_kind": "simulated",
            "tags": ["emulated"],
            "emulator": {
                "package": "atmexp",
                "version": __version__,
                "emulates": m.device,
                "target": m.target,
                "settings": settings,
                "seed": self.seed,
            },
            "chip_id": m.name,
            "topology": {"type": self.target.family, "shape": list(self.target.shape)},
            "num_qubits": self.num_qubits,
            "qubits": self.qubits,
            "couplers": [list(c) for c in self.couplers],
            "supported_problem_types": ["ising", "qubo"],
            "h_range": list(m.h_range),
            "j_range": list(m.j_range),
            "extended_j_range": list(m.extended_j_range),
            "per_qubit_coupling_range": list(m.per_qubit_coupling_range),
            "num_reads_range": [1, 10000],
            "annealing_time_range": list(m.annealing_time_range),
            "default_annealing_time": DEFAULT_ANNEALING_TIME_US,
            "problem_run_duration_range": [0.0, 1000000.0],
            "max_anneal_schedule_points": 12,
            "default_programming_thermalization": t["default_programming_thermalization"],
            "default_readout_thermalization": t["default_readout_thermalization"],
            "programming_thermalization_range": [0.0, 10000.0],
            "readout_thermalization_range": [0.0, 10000.0],
            "problem_timing_data": t,
            "quota_conversion_rate": 1,
            "vfyc": False,
            "parameters": dict(PARAMETERS),
        }

    def description(self, *, avg_load: float = 0.0) -> dict:
        """The solver's SAPI description (``identity``, ``status``, ``description``, ``properties``,
        ``avg_load``)."""
        return {
            "identity": self.identity,
            "status": "ONLINE",
            "description": f"Emulated {self.model.device} ({self.target.family} {list(self.target.shape)}): "
            "atmexp's offline QPU emulator, not a quantum processor",
            "properties": self.properties,
            "avg_load": float(avg_load),
        }

    def timing(
        self,
        *,
        num_reads: int,
        annealing_time: float,
        num_active: int,
        programming_thermalization: float | None,
        readout_thermalization: float | None,
        reverse: bool = False,
        reinitialize_state: bool = True,
    ) -> dict:
        """An answer's ``timing``: the emulator's timing model with this solver's timing data
        (``annealing_time``: a schedule's whole duration; a ``reverse`` anneal adds the timing
        data's reverse-annealing deltas, with or without ``reinitialize_state``, as the client's
        estimate does)."""
        t = self.timing_data
        pt = (
            t["default_programming_thermalization"]
            if programming_thermalization is None
            else programming_thermalization
        )
        rt = t["default_readout_thermalization"] if readout_thermalization is None else readout_thermalization
        with_reinit = "with" if reinitialize_state else "without"
        ra_prog = t[f"reverse_annealing_{with_reinit}_reinit_prog_time_delta"] if reverse else 0.0
        ra_delay = t[f"reverse_annealing_{with_reinit}_reinit_delay_time_delta"] if reverse else 0.0
        return timing_model(
            num_reads=num_reads,
            annealing_time_us=annealing_time,
            readout_time_us=readout_time_us(t, num_active),
            delay_us=t["qpu_delay_time_per_sample"] + ra_delay + rt,
            programming_time_us=t["typical_programming_time"] + ra_prog + pt,
        )


def make_solvers(
    targets: list[str],
    *,
    settings: dict | None = None,
    seed: int = 0,
    yield_fraction: float | None = None,
    yield_seed: int = 0,
) -> list[EmulatedSolver]:
    """The service's solvers on ``targets`` (names of :data:`MODELS`), each with the emulator
    ``settings`` (fields of :class:`~atmexp.solvers.emulator.EmulatorSettings`) and, with
    ``yield_fraction``, that share of its qubits working (drawn with ``yield_seed``)."""
    unknown = [t for t in targets if t not in MODELS]
    if unknown:
        raise ValueError(f"unknown target {unknown[0]!r}; allowed values: {', '.join(MODELS)}")
    assert set(MODELS) <= set(TARGETS)
    return [
        EmulatedSolver(
            MODELS[name], make_target(name, yield_fraction=yield_fraction, seed=yield_seed), dict(settings or {}), seed
        )
        for name in targets
    ]
