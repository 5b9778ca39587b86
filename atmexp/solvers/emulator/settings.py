"""The emulator's settings: :class:`EmulatorSettings`, the one source of its configuration.

The sampler's keyword arguments and the ``solver=qpu_emulator`` config
(:mod:`atmexp.solvers.qpu_emulator`) are made from its fields; every sample set records them.

Defaults and why
----------------
- ``noise_h_sigma = noise_j_sigma = 1/30``: the study's stated 2000Q precision (docs/model.md §5).
- ``noise_refresh = "programming"``, ``reads_per_programming = 100``: see *Control errors* in
  :mod:`atmexp.solvers.emulator`.
- ``beta_range = (0.1, 8)`` (the geometric ramp only): from effectively random (β·max|J| ≪ 1) to β_eff = 8, inside the
  range of effective inverse temperatures of a few to ~10 (hardware units) reported for D-Wave
  processors at freeze-out; lower β_eff thermally excites the smallest logical gaps (Δd/d_max = 1/3
  in QUBO units here) and loses ground states of even small instances, higher β_eff changes
  little.
- ``sweeps_per_us = 20``: the density of sweeps while the driver dominates (A ≫ B); the thermal
  dynamics spreads them with density ``sweeps_per_us`` · A/(A + B), which gives 155 sweeps on the
  study's 20 µs linear anneal on the 2000Q (the rotor dynamics and the backends: 400, evenly in
  time). Not a physical constant: it was set so that the default run's p stayed inside the
  bootstrap interval it had under the geometric ramp of 200 sweeps that was the default before
  (docs/emulator.md); ten times more sweeps raises p on mid-size instances severalfold, so p is a
  property of this dynamics, not a prediction of the hardware's absolute success rate.
- ``cluster_bond_fraction = 0.5``: couplers at least half as ferromagnetic as the strongest are
  chain couplings (every chain coupling of a uniform chain strength; all couplings of the one-hot
  QUBO are antiferromagnetic). With spin-reversal gauges, chain couplings change sign: pass
  ``chains`` then.
- ``batch_size = 128``: reads annealed together. With the compiled kernel a batch never spans two
  programmings (its reads share their couplings), so at the default 100 reads per programming a
  batch is one programming, padded to the SIMD width (112 lanes with AVX-512, 104 with AVX2),
  and about four batches share a kernel call (:func:`atmexp.solvers.emulator.compiled._groups`);
  it only sets speed and memory (about 8·qubits·batch_size bytes per batch). The numpy kernel's
  samples depend on it.
- ``kernel = "numba"``: see *Implementation* in :mod:`atmexp.solvers.emulator`.
- ``dynamics = "thermal"``: the emulator's own Metropolis sampler with cluster moves; ``rotor``
  its spin-vector Monte Carlo with transverse-field-limited moves and chain moves
  (:mod:`atmexp.solvers.emulator.kernel_rotor`: it shows the transverse field's signature that
  the thermal sampler cannot, at about 1.8 times the cost per sweep and with a lower p per sweep
  on embedded problems); ``svmc``, ``svmc_tf`` and ``sqa`` run dwave-samplers' spin-vector Monte
  Carlo (plain and with transverse-field-dependent moves) and path-integral SQA as cross-check
  backends, with the same auto-scaling, control errors and timing but no cluster moves
  (*Schedules* in :mod:`atmexp.solvers.emulator`, docs/emulator.md).
- ``beta_schedule = "device"``: a call with no ``anneal_schedule`` runs as the schedule
  [[0, 0], [annealing_time, 1]] through the device's A(s), B(s), as every ``anneal_schedule`` is
  run, so ``annealing_time=T`` and that schedule give the same samples; ``"geometric"`` keeps
  the thermal dynamics' earlier geometric β ramp over ``beta_range`` (measured in
  docs/emulator.md).
- ``annealing_functions = "DW_2000Q_6"``: the device whose published A(s), B(s)
  (:mod:`atmexp.schedules.functions`) turn a schedule into dynamics; ``temperature_mk = 12``,
  k_B·T ≈ 0.25 GHz·h, a common choice for these devices.
- ``reinitialize_time_us = 0``: time charged per read of a reverse anneal that reinitialises the
  initial state (``reinitialize_state=True``); no figure from D-Wave was found, so none is
  charged unless set (docs/emulator.md).
- The timing fields: the DW_2000Q_6 data of :mod:`atmexp.solvers.emulator.timing`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

from atmexp.errors import check_choice
from atmexp.schedules.functions import DEVICES, kelvin_to_ghz
from atmexp.solvers.emulator.timing import (
    DELAY_TIME_US,
    PROGRAMMING_THERMALIZATION_US,
    READOUT_TIME_US,
    TYPICAL_PROGRAMMING_TIME_US,
)

PRECISION_2000Q = 1.0 / 30.0

#: When the control errors are drawn (*Control errors* in :mod:`atmexp.solvers.emulator`): per
#: choice, the reads that share one draw of δJ (a programming) given the call's reads and
#: ``reads_per_programming``; None where every read draws its own.
COUPLER_DRAW_READS: dict[str, Callable[[int, int], int | None]] = {
    "programming": lambda num_reads, per_programming: per_programming,
    "read": lambda num_reads, per_programming: None,
    "call": lambda num_reads, per_programming: num_reads,
}
NOISE_REFRESH: tuple[str, ...] = tuple(COUPLER_DRAW_READS)
#: The anneal's implementation: compiled (the default) or the numpy reference (*Implementation*).
KERNELS: tuple[str, ...] = ("numba", "numpy")
#: The dwave-samplers cross-check backends (:mod:`atmexp.solvers.emulator.backends`).
BACKENDS: tuple[str, ...] = ("svmc", "svmc_tf", "sqa")
#: The anneal's dynamics: the emulator's thermal or rotor sampler, or a cross-check backend.
DYNAMICS: tuple[str, ...] = ("thermal", "rotor", *BACKENDS)
#: How the thermal dynamics runs a call with no ``anneal_schedule`` (*Defaults and why*).
BETA_SCHEDULES: tuple[str, ...] = ("geometric", "device")


@dataclass(frozen=True)
class EmulatorSettings:
    """Everything that defines the emulator's behaviour (recorded on every sample set).

    The one source of the emulator's settings: the sampler's keyword arguments and the
    ``solver=qpu_emulator`` config (``atmexp.solvers.qpu_emulator``) are made from these fields.
    """

    noise_h_sigma: float = PRECISION_2000Q
    noise_j_sigma: float = PRECISION_2000Q
    noise_refresh: str = "programming"
    reads_per_programming: int = 100
    h_range: tuple[float, float] = (-2.0, 2.0)
    j_range: tuple[float, float] = (-1.0, 1.0)
    programming_time_us: float = TYPICAL_PROGRAMMING_TIME_US
    programming_thermalization_us: float = PROGRAMMING_THERMALIZATION_US
    readout_time_us: float = READOUT_TIME_US
    delay_between_reads_us: float = DELAY_TIME_US
    readout_thermalization_us: float = 0.0
    sweeps_per_us: float = 20.0
    min_sweeps: int = 10
    beta_range: tuple[float, float] = (0.1, 8.0)
    cluster_moves: bool = True
    cluster_bond_fraction: float = 0.5
    batch_size: int = 128
    kernel: str = "numba"
    dynamics: str = "thermal"
    beta_schedule: str = "device"
    annealing_functions: str = "DW_2000Q_6"
    temperature_mk: float = 12.0
    reinitialize_time_us: float = 0.0

    def __post_init__(self) -> None:
        """Raises ``ValueError`` naming the first field out of range (``name=value ...``)."""
        for name in ("h_range", "j_range", "beta_range"):  # lists from a config file
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 2:
                raise ValueError(f"{name}={list(value)} must be a pair [low, high]")
            object.__setattr__(self, name, value)
        for name in (
            "noise_h_sigma",
            "noise_j_sigma",
            "programming_time_us",
            "programming_thermalization_us",
            "readout_time_us",
            "delay_between_reads_us",
            "readout_thermalization_us",
            "reinitialize_time_us",
        ):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)} must be >= 0")
        check_choice("kernel", self.kernel, KERNELS, error=ValueError)
        check_choice("noise_refresh", self.noise_refresh, NOISE_REFRESH, error=ValueError)
        check_choice("dynamics", self.dynamics, DYNAMICS, error=ValueError)
        check_choice("beta_schedule", self.beta_schedule, BETA_SCHEDULES, error=ValueError)
        if self.dynamics == "rotor" and self.kernel != "numba":
            raise ValueError(f"dynamics=rotor runs on kernel=numba only, not kernel={self.kernel}")
        if self.dynamics == "rotor" and self.noise_refresh == "read":
            raise ValueError("dynamics=rotor needs couplings shared per programming: noise_refresh=programming or call")
        check_choice("annealing_functions", self.annealing_functions, tuple(DEVICES), error=ValueError)
        if self.temperature_mk <= 0:
            raise ValueError(f"temperature_mk={self.temperature_mk} must be > 0")
        for name in ("reads_per_programming", "min_sweeps", "batch_size"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}={getattr(self, name)} must be >= 1")
        for name in ("h_range", "j_range"):
            lo, hi = getattr(self, name)
            if not lo < 0 < hi:
                raise ValueError(f"{name}={[lo, hi]} must contain 0 strictly inside")
        if self.sweeps_per_us <= 0:
            raise ValueError(f"sweeps_per_us={self.sweeps_per_us} must be > 0")
        b0, b1 = self.beta_range
        if not 0 < b0 <= b1:
            raise ValueError(f"beta_range={[b0, b1]} must satisfy 0 < start <= end")
        if not 0 < self.cluster_bond_fraction <= 1:
            raise ValueError(f"cluster_bond_fraction={self.cluster_bond_fraction} must be in (0, 1]")

    def coupler_draw_reads(self, num_reads: int) -> int | None:
        """Reads of a call of ``num_reads`` that share one draw of δJ; None: one draw per read."""
        return COUPLER_DRAW_READS[self.noise_refresh](num_reads, self.reads_per_programming)

    @property
    def kt_ghz(self) -> float:
        """k_B·T/h of ``temperature_mk``, GHz."""
        return kelvin_to_ghz(self.temperature_mk * 1e-3)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["h_range"], d["j_range"], d["beta_range"] = list(self.h_range), list(self.j_range), list(self.beta_range)
        return d
