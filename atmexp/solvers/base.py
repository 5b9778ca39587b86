"""The ``solver`` config group: one :class:`Solver` subclass per option, registered in :data:`SOLVERS`.

A solver is a dimod sampler plus what a run needs to know about it: what produced the samples
(``device_kind``: ``classical`` for a heuristic on the logical QUBO, ``simulated`` for a classical
stand-in for the QPU on the embedded problem, ``qpu`` for a real D-Wave solver), whether it samples
the embedded problem on a hardware graph (``embedded``), and whether its time per read is an anneal
time (``annealer``: the QPU and its emulator, the study's T99 basis) or measured wall time.

Only an annealer is QPU-shaped: it alone takes a ``schedule`` other than ``linear`` (docs/qpu.md,
"Anneal schedules"), which :meth:`Solver.check` validates against the limits the solver knows
before connecting (:meth:`Solver.schedule_properties`; a device checks its own on ``open``).

Adding a solver is one module in this package (a subclass registered with ``@SOLVERS.register``,
with its config dataclass as ``Config``) and one YAML file ``conf/solver/<name>.yaml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from atmexp.embedding.targets import DEVICE_TARGET
from atmexp.errors import UserError
from atmexp.registry import Registry
from atmexp.schedules import build, check_on, describe, is_linear, is_reverse, kind_of

if TYPE_CHECKING:
    import dimod

    from atmexp.embedding.targets import Target

SOLVERS = Registry("solver", key="solver.name", packages=("atmexp.solvers",))
DEVICE_KINDS: tuple[str, ...] = ("classical", "simulated", "qpu")


@dataclass
class SolverConfig:
    """``num_reads`` reads seeded by ``seed``; ``anneal_time_us`` is the per-read anneal time
    T_anneal behind T99 (annealers only)."""

    name: str = "sa"
    num_reads: int = 1000
    anneal_time_us: float = 20.0
    seed: int = 0


@dataclass
class EmbeddedSolverConfig(SolverConfig):
    """``num_gauges`` spin-reversal gauges (dwave-preprocessing), each of num_reads/num_gauges reads."""

    num_gauges: int = 0


class Solver:
    """One configured sampler. Subclasses set the class attributes and :meth:`sampler`."""

    name: ClassVar[str]
    Config: ClassVar[type] = SolverConfig
    device_kind: ClassVar[str] = "classical"
    embedded: ClassVar[bool] = False
    annealer: ClassVar[bool] = False
    #: Whether :meth:`open` connects to a device whose working graph is the target.
    opens_device: ClassVar[bool] = False
    #: Whether the sampler reads the problem behind the QUBO (``sample_qubo(qubo, ...)``), not its BQM.
    samples_problem: ClassVar[bool] = False

    def __init__(self, cfg, *, schedule=None) -> None:
        self.cfg = cfg
        #: The ``schedule`` config (None: the standard anneal of ``anneal_time_us``).
        self.schedule = schedule
        #: A reverse anneal's logical initial state (variable → 0/1), set before sampling.
        self.initial_state: dict | None = None
        #: The device's working graph, once :meth:`open` connected to one.
        self.target: Target | None = None
        #: The problem label a device shows for this job's calls.
        self.label: str | None = None
        #: Reads one call of the device can take (None: no limit).
        self.max_reads_per_call: int | None = None

    @classmethod
    def check(cls, cfg, root) -> None:
        """Rules types cannot state; raise :class:`UserError` naming the key."""
        if cfg.num_reads < 1:
            raise UserError(f"solver.num_reads={cfg.num_reads} must be >= 1")
        if not cfg.anneal_time_us > 0:
            raise UserError(f"solver.anneal_time_us={cfg.anneal_time_us} must be > 0")
        gauges = getattr(cfg, "num_gauges", 0)
        if gauges < 0:
            raise UserError(f"solver.num_gauges={gauges} must be >= 0")
        if gauges and cfg.num_reads % gauges:
            raise UserError(f"solver.num_gauges={gauges} must divide solver.num_reads={cfg.num_reads}")
        cls.check_schedule(cfg, getattr(root, "schedule", None) if root is not None else None)
        emb = getattr(root, "embedding", None) if root is not None else None
        if emb is not None and emb.target == DEVICE_TARGET and not cls.opens_device:
            raise UserError(
                f"embedding.target={DEVICE_TARGET} (the device's working graph) needs a solver that "
                f"opens a device (solver=dwave_qpu), not solver={cfg.name}"
            )

    @classmethod
    def check_schedule(cls, cfg, schedule) -> None:
        """Refuse a schedule other than ``linear`` on a solver that is not QPU-shaped, and validate
        one against :meth:`schedule_properties` where the solver knows them."""
        if is_linear(schedule):
            return
        kind = kind_of(schedule).name
        if not cls.annealer:
            shaped = ", ".join(name for name, option in SOLVERS if option.annealer)
            raise UserError(
                f"schedule={kind} needs a QPU-shaped solver ({shaped}): solver={cfg.name} samples "
                "no anneal schedule; use schedule=linear"
            )
        reverse = is_reverse(build(schedule, anneal_time_us=cfg.anneal_time_us))
        if reverse and getattr(cfg, "num_gauges", 0):
            raise UserError(
                f"schedule={kind} is a reverse anneal, which takes no spin-reversal gauges (a gauge would "
                f"have to flip the initial state too): set solver.num_gauges=0, not {cfg.num_gauges}"
            )
        properties = cls.schedule_properties(cfg)
        if properties is not None:
            check_on(schedule, anneal_time_us=cfg.anneal_time_us, properties=properties, solver=f"solver={cfg.name}")

    @classmethod
    def schedule_properties(cls, cfg) -> dict | None:
        """The solver properties a schedule is validated against before any work (None: known
        only once :meth:`open` connected)."""
        return None

    def schedule_points(self) -> list[tuple[float, float]]:
        """The points (t µs, s) this job anneals along (``linear``: (0, 0), (T, 1))."""
        return (
            build(self.schedule, anneal_time_us=self.cfg.anneal_time_us)
            if self.schedule is not None
            else [
                (0.0, 0.0),
                (float(self.cfg.anneal_time_us), 1.0),
            ]
        )

    def reverse(self) -> bool:
        """Whether this job anneals in reverse from :attr:`initial_state`."""
        return not is_linear(self.schedule) and is_reverse(self.schedule_points())

    def schedule_record(self) -> dict:
        """The schedule as a run records it: ``kind``, ``points`` and ``duration_us``."""
        return {"kind": kind_of(self.schedule).name if self.schedule is not None else "linear"} | describe(
            self.schedule_points()
        )

    def schedule_parameters(self) -> dict:
        """The device's parameters for the schedule: ``annealing_time`` alone for ``linear``, else
        ``anneal_schedule`` (never both), with ``reinitialize_state`` for a reverse anneal (whose
        ``initial_state`` the embedding adds, on the chains)."""
        if is_linear(self.schedule):
            return {"annealing_time": self.cfg.anneal_time_us}
        params: dict = {"anneal_schedule": [[t, s] for t, s in self.schedule_points()]}
        if self.reverse():
            params["reinitialize_state"] = bool(self.schedule.reinitialize_state)
        return params

    def anneal_duration_us(self) -> float:
        """One anneal's time, µs: the schedule's last point."""
        return float(self.schedule_points()[-1][0])

    @classmethod
    def preflight(cls, cfg) -> None:
        """Called before a task that samples does any work (a QPU checks its credentials)."""

    def open(self, *, embedding=None) -> Target | None:
        """Connect, before any work (and before the job's run is opened); a device returns its
        working graph, the target to embed on (``embedding``: the embedding config, which a device
        checks against itself). Raises :class:`UserError` for what a user must fix."""
        return None

    def close(self) -> None:
        """Release the connection :meth:`open` made (called at the end of every job)."""

    def calls(self) -> list[int]:
        """Reads of each call this job makes to the device."""
        gauges = max(1, getattr(self.cfg, "num_gauges", 0))
        return [self.cfg.num_reads // gauges] * gauges

    def estimate_access_time_us(self, num_qubits: int) -> float | None:
        """The device's access time for this job's calls by its timing model (None: no model)."""
        return None

    def user_error(self, exc: BaseException) -> UserError | None:
        """A failure while sampling as a one-line :class:`UserError` (None: not the user's to fix)."""
        return None

    def tags(self) -> dict[str, str]:
        """What a run should record about the opened device (after :meth:`open`)."""
        return {}

    def sampler(self, target: Target | None) -> dimod.Sampler:
        """The dimod sampler: on the logical QUBO, or (``embedded``) the structured child on ``target``."""
        raise NotImplementedError

    def parameters(self) -> dict:
        """Keyword arguments of ``sample`` besides ``num_reads`` (and ``seed`` for logical samplers)."""
        return {}

    def sweeps_per_read(self, info: dict) -> float | None:
        """Monte Carlo sweeps (passes over every variable) one read costs, the unit of TTS99 in
        sweeps; None for a solver that does not sweep (tabu search, a QPU). ``info``: the sample
        set's info."""
        return None


def usable_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS reports one): the default
    thread count of the compiled samplers."""
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def positive(key: str, value: float, *, low: float | None = None) -> None:
    """``value`` > 0 (or ≥ ``low``), else a one-line :class:`UserError` naming ``key``."""
    if low is None:
        if not value > 0:
            raise UserError(f"{key}={value} must be > 0")
    elif value < low:
        raise UserError(f"{key}={value} must be >= {low}")
