r"""An anneal schedule s(t) turned into the emulator's sweeps (*Schedules* in
:mod:`atmexp.solvers.emulator`; docs/emulator.md, docs/model.md §9).

A schedule is Ocean's list of [t µs, s] points, joined piecewise linearly, from t = 0 to its
duration T (its last t). With the device's A(s), B(s) (:mod:`atmexp.schedules.functions`) and a
physical temperature k_B·T_phys (GHz):

- **thermal** (the compiled and numpy kernels): sweep k runs at

  .. math::  β_k = \frac{B(s(t_k))}{2 k_B T_{phys}}

  (the problem term B(s)/2 · H_Ising against k_B·T_phys), and the sweeps are spread in time with
  density ρ·r(s(t)), ρ = ``sweeps_per_us``, where the driver sets how freely spins and chains
  still move:

  .. math::  r(s) = \frac{A(s)}{A(s) + B(s)},

  1 at s = 0, ½ where A = B, and → 0 as A/B → 0, so the state freezes where the device's A/B
  does. With Λ(t) = ρ ∫_0^t r(s(t')) dt', K = round(Λ(T)) sweeps sit at the times where
  Λ(t_k) = (k + ½)/K · Λ(T); a forward anneal (s(0) = 0) has at least ``min_sweeps``. A pause
  where A/B is still large thus thermalises at fixed β, a pause after freeze-out costs time and
  changes nothing.
- **quantum backends** (dwave-samplers' SVMC and SQA, :mod:`.backends`): K = max(``min_sweeps``,
  round(ρ·T)) sweeps evenly spread in time (t_k = (k + ½) T/K), with the problem and driver
  fields in units of k_B·T_phys, H_p,k = B(s_k)/(2 k_B T_phys) and H_d,k = A(s_k)/(2 k_B T_phys);
  these dynamics slow down as A/B → 0 by themselves.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import dimod
import numpy as np

from atmexp.schedules.functions import AnnealingFunctions
from atmexp.solvers.emulator.settings import EmulatorSettings

# Grid step in s for the integral Λ(t): the tables' own spacing is 0.001.
_DS = 0.0005


@dataclass(frozen=True, eq=False)
class Path:
    """A schedule as arrays: times ``t`` (µs, from 0) and fractions ``s``, joined linearly."""

    t: np.ndarray
    s: np.ndarray

    @property
    def duration(self) -> float:
        """T, the last t: what the anneal takes, pauses included."""
        return float(self.t[-1])

    @property
    def reverse(self) -> bool:
        """A reverse anneal starts at s = 1, from a given classical state."""
        return bool(self.s[0] == 1.0)

    def at(self, t: np.ndarray) -> np.ndarray:
        return np.interp(t, self.t, self.s)


def path_of(schedule: Sequence[Sequence[float]]) -> Path:
    """The [t, s] points of ``schedule`` as a :class:`Path` (validated elsewhere: the sampler
    calls ``atmexp.schedules.validate.check_schedule`` first).

    >>> path_of([[0, 1], [2, 0.5], [4, 0.5], [5, 1]]).duration, path_of([[0, 1], [5, 1]]).reverse
    (5.0, True)
    """
    points = np.asarray(schedule, dtype=float)
    return Path(points[:, 0].copy(), points[:, 1].copy())


def linear_path(annealing_time_us: float) -> Path:
    """The standard forward anneal, s = t/T."""
    return Path(np.array([0.0, float(annealing_time_us)]), np.array([0.0, 1.0]))


def driver_rate(functions: AnnealingFunctions, s: np.ndarray) -> np.ndarray:
    """r(s) = A/(A + B): the share of sweeps per µs left to the dynamics at s (module docstring).

    >>> from atmexp.schedules.functions import annealing_functions
    >>> f = annealing_functions("DW_2000Q_6")
    >>> [round(float(x), 2) for x in driver_rate(f, np.array([0.0, f.s_where_ratio(1.0), 0.9]))]
    [0.99, 0.5, 0.0]
    """
    a, b = functions.A(s), functions.B(s)
    return a / (a + b)


def _fine(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(t, s) on a grid fine in s (steps ≤ :data:`_DS`); a pause needs only its ends."""
    ts, ss = [path.t[:1]], [path.s[:1]]
    for k in range(len(path.t) - 1):
        m = max(1, int(np.ceil(abs(path.s[k + 1] - path.s[k]) / _DS)))
        ts.append(np.linspace(path.t[k], path.t[k + 1], m + 1)[1:])
        ss.append(np.linspace(path.s[k], path.s[k + 1], m + 1)[1:])
    return np.concatenate(ts), np.concatenate(ss)


@dataclass(frozen=True, eq=False)
class Sweeps:
    """Per sweep: its time ``t`` (µs), fraction ``s``, and β (thermal) or the fields ``hp``, ``hd``
    (in units of k_B·T_phys, quantum backends; ``hp`` is then also β·B/2 in the thermal sense)."""

    t: np.ndarray
    s: np.ndarray
    hp: np.ndarray
    hd: np.ndarray

    @property
    def betas(self) -> np.ndarray:
        return self.hp

    def __len__(self) -> int:
        return len(self.t)


def _fields(path: Path, functions: AnnealingFunctions, t: np.ndarray, kt_ghz: float) -> Sweeps:
    s = path.at(t)
    return Sweeps(t, s, functions.B(s) / (2 * kt_ghz), functions.A(s) / (2 * kt_ghz))


def thermal_sweeps(
    path: Path, functions: AnnealingFunctions, *, sweeps_per_us: float, kt_ghz: float, min_sweeps: int
) -> Sweeps:
    """The thermal dynamics' sweeps (module docstring): density ρ·r(s) in time, β = B/(2 k_B T).

    >>> from atmexp.schedules.functions import annealing_functions
    >>> f = annealing_functions("DW_2000Q_6")
    >>> sw = thermal_sweeps(linear_path(20), f, sweeps_per_us=10, kt_ghz=0.25, min_sweeps=10)
    >>> len(sw), round(float(sw.betas[0]), 2), bool(np.all(np.diff(sw.betas) > 0))
    (78, 0.13, True)
    >>> len(thermal_sweeps(path_of([[0, 1], [5, 1]]), f, sweeps_per_us=10, kt_ghz=0.25, min_sweeps=10))
    0
    """
    t, s = _fine(path)
    r = driver_rate(functions, s)
    cum = np.concatenate([[0.0], np.cumsum(np.diff(t) * (r[1:] + r[:-1]) / 2)]) * sweeps_per_us
    total = float(cum[-1])
    k = int(round(total))
    if not path.reverse:
        k = max(min_sweeps, k)
    if k == 0 or total <= 0:
        return _fields(path, functions, np.zeros(0), kt_ghz)
    targets = (np.arange(k) + 0.5) / k * total
    # Λ is flat where r = 0 (frozen); searchsorted takes the first time Λ reaches each target
    idx = np.clip(np.searchsorted(cum, targets, side="left"), 1, len(cum) - 1)
    c0, c1 = cum[idx - 1], cum[idx]
    frac = np.where(c1 > c0, (targets - c0) / np.where(c1 > c0, c1 - c0, 1.0), 0.0)
    times = t[idx - 1] + frac * (t[idx] - t[idx - 1])
    return _fields(path, functions, times, kt_ghz)


def uniform_sweeps(
    path: Path, functions: AnnealingFunctions, *, sweeps_per_us: float, kt_ghz: float, min_sweeps: int
) -> Sweeps:
    """The quantum backends' sweeps (module docstring): evenly in time, fields A, B over 2 k_B T.

    >>> from atmexp.schedules.functions import annealing_functions
    >>> sw = uniform_sweeps(linear_path(20), annealing_functions("DW_2000Q_6"), sweeps_per_us=10,
    ...                     kt_ghz=0.25, min_sweeps=10)
    >>> len(sw), float(sw.t[0]), bool(sw.hd[0] > sw.hp[0] and sw.hd[-1] < sw.hp[-1])
    (200, 0.05, True)
    """
    k = max(min_sweeps, int(round(sweeps_per_us * path.duration)))
    return _fields(path, functions, (np.arange(k) + 0.5) / k * path.duration, kt_ghz)


def initial_spins(initial_state: Mapping, variables: list, vartype) -> np.ndarray:
    """``initial_state`` (variable → ±1, or 0/1 for a BINARY model) as ±1 int8 in ``variables``'
    order; ``ValueError`` for a missing variable or a value of the wrong vartype."""
    allowed = (0, 1) if vartype is dimod.BINARY else (-1, 1)
    out = np.empty(len(variables), np.int8)
    for k, x in enumerate(variables):
        if x not in initial_state:
            raise ValueError(f"initial_state has no value for variable {x!r}")
        value = initial_state[x]
        if value not in allowed:
            raise ValueError(f"initial_state[{x!r}] = {value!r}; a {vartype.name} model takes {allowed}")
        out[k] = 2 * int(value) - 1 if vartype is dimod.BINARY else int(value)
    return out


def schedule_info(
    anneal_schedule,
    path: Path,
    sweeps: Sweeps | None,
    settings: EmulatorSettings,
    reverse: bool,
    reinitialize_state: bool,
) -> dict:
    """What ``info["emulator"]`` records of the anneal's path and of the sweeps it became."""
    out = {
        "dynamics": settings.dynamics,
        "anneal_schedule": None if anneal_schedule is None else [[float(t), float(s)] for t, s in anneal_schedule],
        "anneal_duration_us": path.duration,
        "reverse_anneal": reverse,
        "reinitialize_state": bool(reinitialize_state) if reverse else None,
        "beta_schedule": "geometric" if sweeps is None else "annealing_functions",
    }
    if sweeps is not None:
        out["annealing_functions"] = settings.annealing_functions
        out["temperature_mk"] = settings.temperature_mk
        out["last_sweep_s"] = float(sweeps.s[-1]) if len(sweeps) else None
    return out
