"""``solver=dwave_qpu``: a D-Wave QPU solver through the Solver API (Ocean's ``DWaveSampler``), on
Leap or on atmexp's local service (:mod:`atmexp.sapi`), through the same embedding path as the
emulator.

Credentials and endpoint come from dwave-cloud-client's usual places: its configuration file
(``dwave setup``; a profile with ``solver.profile``) and the ``DWAVE_API_TOKEN``,
``DWAVE_API_ENDPOINT``, … environment variables. Without a token a sampling task stops before any
work with a one-line message saying how to configure.

**The device is the target.** The run embeds on the solver's own working graph:

- ``solver.qpu_solver`` names the solver; ``embedding.target`` must then be the named hardware
  graph of the same topology (``chimera_c16`` for a Chimera C16 chip, …) or ``device``;
- without a name (and none in the Ocean configuration) the solver is chosen by ``embedding.target``:
  the one whose topology is that target's (so a sweep over ``embedding.target`` samples one solver
  per target), or, for ``embedding.target=device``, the QPU with the most qubits.

A target that does not match the solver's topology is refused before any work, so no run records
one graph while sampling another; the tags ``target`` (the solver's name), ``target_topology`` and
``qpu_graph_id`` say what was sampled.

**Preflight**, when the job starts and before its run is opened: the token, the endpoint (within
``connect_timeout_s`` · (1 + ``connect_retries``) seconds), the solver, the topology and the
hardware limits from the solver's properties: ``anneal_time_us`` within ``annealing_time_range``,
and each call's reads within ``num_reads_range`` and

.. math::  (T_a + T_{rt}) \\cdot R + T_{pt} \\le \\max(\\texttt{problem\\_run\\_duration\\_range}),

the rule of the client's ``max_num_reads`` (T_a: the schedule's whole duration). A ``schedule``
other than ``linear`` is checked by :func:`atmexp.schedules.check_on` against the solver's own
``annealing_time_range`` and ``max_anneal_schedule_points`` (docs/qpu.md, "Anneal schedules"),
and sent as ``anneal_schedule`` instead of ``annealing_time``; a reverse one adds
``reinitialize_state`` and the ``initial_state`` of every qubit of each chain. The reads of a gauge (``num_reads / num_gauges``) that
exceed it are split over the fewest calls that fit, as evenly as possible (``split_reads``, on by
default; off, the job is refused instead).

**Device kind.** A solver whose properties declare it emulated (``emulated: true`` or
``device_kind: simulated``, as every solver of :mod:`atmexp.sapi` does) is tagged
``device_kind=simulated``; only a solver of category ``qpu`` that declares nothing of the kind is
tagged ``qpu``.
"""

from __future__ import annotations

import logging
import math
from contextlib import contextmanager
from dataclasses import dataclass

from atmexp.errors import UserError
from atmexp.schedules import check_on, is_linear
from atmexp.solvers.base import SOLVERS, EmbeddedSolverConfig, Solver, positive
from atmexp.solvers.embedded import reads_per_call

HOW_TO = (
    "solver=dwave_qpu needs D-Wave Leap credentials: run `dwave setup` (dwave-cloud-client) "
    "or set DWAVE_API_TOKEN; or use solver=qpu_emulator offline"
)
ANSWER_MODES = ("histogram", "raw")
#: Seconds an answer may take to start arriving (the client's long polls wait 30 s).
READ_TIMEOUT_S = 60.0


@dataclass
class DWaveQpuConfig(EmbeddedSolverConfig):
    """``qpu_solver``: a solver name (null: chosen by ``embedding.target``); ``profile``: a
    dwave-cloud-client profile; ``split_reads``: split reads over several calls where one call
    cannot hold them; ``answer_mode``, ``auto_scale``: the QPU parameters; ``label``: the problem
    label (null: ``atmexp run <run id>``); ``connect_timeout_s`` and ``connect_retries``: how long
    an unreachable endpoint is tried, and how often a request that got no answer in 60 s is retried
    (unless the Ocean configuration sets ``request_timeout``, ``http_retry_connect`` or
    ``http_retry_read``)."""

    name: str = "dwave_qpu"
    num_reads: int = 10000
    qpu_solver: str | None = None
    profile: str | None = None
    split_reads: bool = True
    answer_mode: str = "histogram"
    auto_scale: bool = True
    label: str | None = None
    connect_timeout_s: float = 5.0
    connect_retries: int = 2


def check_credentials(profile: str | None = None) -> dict:
    """The Ocean configuration (file, profile, environment); :class:`UserError` when it has no API
    token. Contacts no server."""
    from dwave.cloud.config import load_config

    try:
        config = load_config(profile=profile)
    except Exception as exc:  # a malformed config file or an unknown profile is a configuration problem
        raise UserError(f"{HOW_TO} (reading the dwave config failed: {exc})") from None
    if not config.get("token"):
        raise UserError(HOW_TO)
    return config


def device_kind_of(properties: dict) -> str:
    """``simulated`` for a solver that declares itself emulated, ``qpu`` for a QPU solver, else
    ``classical``.

    >>> device_kind_of({"category": "qpu"}), device_kind_of({"category": "qpu", "emulated": True})
    ('qpu', 'simulated')
    >>> device_kind_of({"category": "qpu", "device_kind": "simulated"}), device_kind_of({"category": "hybrid"})
    ('simulated', 'classical')
    """
    if (
        properties.get("emulated") is True
        or properties.get("device_kind") in ("simulated", "classical")
        or "emulated" in (properties.get("tags") or ())
    ):
        return "simulated"
    return "qpu" if str(properties.get("category", "")).lower() == "qpu" else "classical"


def _topology(props: dict) -> tuple[str, tuple[int, ...]]:
    topo = props.get("topology") or {}
    return str(topo.get("type", "unknown")), tuple(int(v) for v in topo.get("shape") or ())


def _target_matching(family: str, shape: tuple[int, ...]) -> str | None:
    from atmexp.embedding.targets import TARGETS

    return next((name for name, (f, s, _) in TARGETS.items() if f == family and tuple(s) == shape), None)


@SOLVERS.register("dwave_qpu")
class DWaveQpu(Solver):
    Config = DWaveQpuConfig
    device_kind = "unknown"  # until connected: "qpu", or "simulated" for an emulated solver
    embedded = True
    annealer = True
    opens_device = True

    def __init__(self, cfg, *, schedule=None) -> None:
        super().__init__(cfg, schedule=schedule)
        self.device = None
        self.endpoint: str | None = None

    @classmethod
    def check(cls, cfg, root):
        super().check(cfg, root)
        if cfg.answer_mode not in ANSWER_MODES:
            raise UserError(
                f"solver.answer_mode={cfg.answer_mode!r} is not allowed; allowed values: {', '.join(ANSWER_MODES)}"
            )
        positive("solver.connect_timeout_s", cfg.connect_timeout_s)
        positive("solver.connect_retries", cfg.connect_retries, low=0)
        emb = getattr(root, "embedding", None)
        if emb is not None:
            if emb.target == "solver_properties":
                raise UserError(
                    "embedding.target=solver_properties describes a saved working graph, but with "
                    "solver=dwave_qpu the device's own is used: set embedding.target=device or the "
                    "target of the solver's topology"
                )
            if emb.target_yield is not None or list(emb.faulty_qubits):
                raise UserError(
                    "embedding.target_yield and embedding.faulty_qubits do not apply to solver=dwave_qpu: "
                    "the device's working graph already lacks its missing qubits"
                )

    @classmethod
    def preflight(cls, cfg) -> None:
        check_credentials(cfg.profile)

    # ------------------------------------------------------------------------------ connecting
    def _client_options(self, ocean: dict, target: str) -> dict:
        from atmexp.embedding.targets import TARGETS

        opts: dict = {}
        if self.cfg.profile:
            opts["profile"] = self.cfg.profile
        if ocean.get("request_timeout") is None:  # read: above the client's 30 s long polls
            opts["request_timeout"] = (float(self.cfg.connect_timeout_s), READ_TIMEOUT_S)
        for key in ("http_retry_connect", "http_retry_read"):
            if ocean.get(key) is None:
                opts[key] = int(self.cfg.connect_retries)
        if self.cfg.qpu_solver:
            opts["solver"] = {"name": self.cfg.qpu_solver}
        elif not ocean.get("solver") and target in TARGETS:
            family, shape, _ = TARGETS[target]
            opts["solver"] = {"topology__type": family, "topology__shape": list(shape)}
        return opts

    def _available(self, ocean_options: dict) -> str:
        """The endpoint's QPU solvers with their topologies, for a message (best effort)."""
        from dwave.cloud import Client

        try:
            opts = {k: v for k, v in ocean_options.items() if k != "solver"}
            with Client.from_config(client="qpu", **opts) as client:
                found = [
                    f"{s.name} ({_topology(s.properties)[0]} {list(_topology(s.properties)[1])})"
                    for s in client.get_solvers()
                ]
        except Exception:  # noqa: BLE001  (the message is what matters)
            return "the list of solvers could not be read"
        return "available: " + (", ".join(found) if found else "none")

    def open(self, *, embedding=None):
        """Connect, check the topology and the limits, and return the solver's working graph."""
        from atmexp.embedding.targets import TARGETS, Target

        ocean = check_credentials(self.cfg.profile)
        # the client logs every solver it sees at INFO; atmexp says what matters itself
        logging.getLogger("dwave.cloud").setLevel(logging.WARNING)
        target = getattr(embedding, "target", "device")
        opts = self._client_options(ocean, target)
        self.endpoint = ocean.get("endpoint") or "Leap's default endpoint"
        self._connect(opts, target)
        self.endpoint = str(self.device.client.config.endpoint)
        props = self.device.properties
        self.device_kind = device_kind_of(props)
        family, shape = _topology(props)
        if target in TARGETS:
            want = TARGETS[target][:2]
            if (want[0], tuple(want[1])) != (family, shape):
                match = _target_matching(family, shape)
                raise UserError(
                    f"embedding.target={target} is {want[0]} {list(want[1])}, but the solver {self.device.solver.name} "
                    f"is {family} {list(shape)}: with solver=dwave_qpu the device is the target; set "
                    f"embedding.target={match or 'device'}"
                )
        self._check_limits(props)
        self._check_schedule(props)
        graph = self.device.to_networkx_graph()
        self.target = Target(
            self.device.solver.name,
            family,
            shape,
            graph,
            removed=_missing_qubits(family, shape, graph),
            source=f"D-Wave solver {self.device.solver.name} (graph_id "
            f"{self.device.solver.graph_id}) at {self.endpoint}",
        )
        return self.target

    def _connect(self, opts: dict, target: str) -> None:
        """``self.device``: a DWaveSampler, or a one-line :class:`UserError` for what a user must fix.
        Its client (about 16 threads) exists before the solver is chosen, so a failure closes it."""
        from dwave.cloud.api.exceptions import RequestError, ResourceAuthenticationError
        from dwave.cloud.exceptions import SolverAuthenticationError, SolverNotFoundError
        from dwave.system import DWaveSampler
        from requests.exceptions import RequestException

        sampler = DWaveSampler.__new__(DWaveSampler)
        try:
            with _quiet("urllib3.connectionpool"):  # its retry warnings; the error below says it once
                sampler.__init__(**opts)
        except BaseException as exc:
            if getattr(sampler, "client", None) is not None:
                sampler.client.close()
            if isinstance(exc, (SolverAuthenticationError, ResourceAuthenticationError)):
                raise UserError(
                    f"the Solver API at {self.endpoint} refused the token (HTTP 401): check the token "
                    "of your dwave config (`dwave config inspect`) or DWAVE_API_TOKEN"
                ) from None
            if isinstance(exc, SolverNotFoundError):
                wanted = (
                    f"solver.qpu_solver={self.cfg.qpu_solver!r}"
                    if self.cfg.qpu_solver
                    else f"a QPU solver for embedding.target={target}"
                    if "solver" in opts
                    else "a QPU solver"
                )
                raise UserError(f"no {wanted} at {self.endpoint}; {self._available(opts)}") from None
            if isinstance(exc, RequestError) and exc.error_code is not None:
                raise UserError(
                    f"{self.endpoint} answered HTTP {exc.error_code} ({exc.error_msg or exc}) where the "
                    "Solver API lists its solvers: is it a Solver API endpoint? (DWAVE_API_ENDPOINT or "
                    "the endpoint of your dwave config; the local service's ends in /sapi/v2/)"
                ) from None
            if isinstance(exc, RequestException):
                raise UserError(f"cannot reach the Solver API at {self.endpoint}: {_reason(exc)}") from None
            raise
        self.device = sampler

    def _check_limits(self, props: dict) -> None:
        name, cfg = self.device.solver.name, self.cfg
        lo, hi = props.get("annealing_time_range", (0.0, math.inf))
        if not lo <= cfg.anneal_time_us <= hi:
            raise UserError(
                f"solver.anneal_time_us={cfg.anneal_time_us:g} is outside {name}'s annealing_time_range "
                f"[{lo:g}, {hi:g}] us"
            )
        per_gauge = cfg.num_reads // max(1, cfg.num_gauges)
        limit = self.device.solver.max_num_reads(annealing_time=self.anneal_duration_us())
        if limit < 1:
            pt = props.get("default_programming_thermalization", 0.0)
            rt = props.get("default_readout_thermalization", 0.0)
            raise UserError(
                f"one read of solver.anneal_time_us={cfg.anneal_time_us:g} does not fit {name}'s "
                f"problem_run_duration_range {list(props.get('problem_run_duration_range', []))} us: "
                f"(annealing_time + readout_thermalization {rt:g}) * 1 + programming_thermalization {pt:g}"
            )
        if per_gauge > limit and not cfg.split_reads:
            gauges = f" ({per_gauge} per call with solver.num_gauges={cfg.num_gauges})" if cfg.num_gauges else ""
            raise UserError(
                f"solver.num_reads={cfg.num_reads}{gauges} exceeds {name}'s limit of {limit} reads per call "
                f"(num_reads_range {list(props.get('num_reads_range', []))}; (annealing_time {cfg.anneal_time_us:g} + "
                f"readout_thermalization) * reads + programming_thermalization <= "
                f"{props.get('problem_run_duration_range', [0, math.inf])[1]:g} us): lower solver.num_reads or "
                "set solver.split_reads=true to spread them over several calls"
            )
        self.max_reads_per_call = limit

    def _check_schedule(self, props: dict) -> None:
        """The schedule against the solver's own limits (and that it takes one at all)."""
        if is_linear(self.schedule):
            return
        name = self.device.solver.name
        wanted = ["anneal_schedule", *(["initial_state", "reinitialize_state"] if self.reverse() else [])]
        missing = [p for p in wanted if p not in self.device.parameters]
        if missing:
            raise UserError(
                f"schedule={self.schedule.kind}: {name} does not take the parameter(s) {', '.join(missing)}; "
                "use schedule=linear"
            )
        check_on(self.schedule, anneal_time_us=self.cfg.anneal_time_us, properties=props, solver=name)

    def tags(self):
        if self.device is None:
            return {}
        solver = self.device.solver
        family, shape = _topology(self.device.properties)
        return {
            "qpu_solver_id": str(solver.name),
            "qpu_graph_id": str(solver.graph_id or ""),
            "target_topology": f"{family} {list(shape)}",
            "qpu_endpoint": str(self.endpoint),
        }

    def sampler(self, target):
        return self.device

    def parameters(self):
        params = {
            **self.schedule_parameters(),
            "answer_mode": self.cfg.answer_mode,
            "auto_scale": self.cfg.auto_scale,
        }
        if self.label:
            params["label"] = self.label
        return params

    def calls(self) -> list[int]:
        per_gauge = self.cfg.num_reads // max(1, self.cfg.num_gauges)
        return reads_per_call(per_gauge, self.max_reads_per_call) * max(1, self.cfg.num_gauges)

    def estimate_access_time_us(self, num_qubits: int) -> float | None:
        """The QPU access time of this job's calls by the solver's timing model (the client's
        ``estimate_qpu_access_time``), for a problem of ``num_qubits`` physical qubits."""
        if self.device is None or "problem_timing_data" not in self.device.properties:
            return None
        solver = self.device.solver
        try:
            return float(
                sum(
                    solver.estimate_qpu_access_time(num_qubits, num_reads=r, **self._timing_parameters())
                    for r in self.calls()
                )
            )
        except (KeyError, ValueError) as exc:  # a timing model this client does not know: no estimate
            logging.getLogger(__name__).warning("no QPU access time estimate for %s: %s", solver.name, exc)
            return None

    def _timing_parameters(self) -> dict:
        """The schedule as the client's timing model takes it."""
        params = self.schedule_parameters()
        if "anneal_schedule" in params and self.reverse():
            params["initial_state"] = list((self.initial_state or {0: 1}).values())
        return params

    def user_error(self, exc: BaseException) -> UserError | None:
        """What a failure while sampling means to the user, in one line (None: a bug)."""
        from dimod.exceptions import BinaryQuadraticModelStructureError
        from dwave.cloud.api.exceptions import ResourceAuthenticationError
        from dwave.cloud.exceptions import SolverFailureError
        from requests.exceptions import RequestException

        name = self.device.solver.name if self.device is not None else "the solver"
        if isinstance(exc, BinaryQuadraticModelStructureError):
            return UserError(
                f"the embedded problem uses qubits or couplers that {name} does not have; was the "
                f"embedding made for another working graph? ({exc})"
            )
        if isinstance(exc, ResourceAuthenticationError):
            return UserError(f"the Solver API at {self.endpoint} refused the token (HTTP 401) while sampling")
        if isinstance(exc, SolverFailureError):
            return UserError(f"{name} failed the problem: {exc}")
        if isinstance(exc, RequestException):
            return UserError(f"sampling on {name} at {self.endpoint} failed: {_reason(exc)}")
        return None

    def close(self) -> None:
        if self.device is not None:
            self.device.close()
            self.device = None


@contextmanager
def _quiet(logger: str):
    """``logger`` at ERROR for the duration."""
    log = logging.getLogger(logger)
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


def _missing_qubits(family: str, shape: tuple[int, ...], graph) -> tuple[int, ...]:
    """The qubits of the full graph of this topology that the working graph lacks (a chip's
    missing qubits; empty for an unknown topology)."""
    from atmexp.embedding.targets import FAMILIES, family_graph

    if family not in FAMILIES or not shape:
        return ()
    return tuple(sorted(int(q) for q in set(family_graph(family, shape).nodes) - set(graph.nodes)))


def _reason(exc: BaseException) -> str:
    """The innermost cause of a requests/urllib3 failure, in a few words."""
    seen, cause = [], exc
    while cause is not None and cause not in seen:
        seen.append(cause)
        cause = cause.__cause__ or cause.__context__
    last = seen[-1]
    text = str(getattr(last, "reason", None) or last)
    return f"{type(last).__name__}: {text}"[:300]
