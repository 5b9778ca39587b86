r"""``solver=pt_icm``: parallel tempering with Houdayer's isoenergetic cluster moves on the logical
model, the study's classical baseline (Zhu, Ochoa and Katzgraber, PRL 115, 077201 (2015);
Houdayer, Eur. Phys. J. B 22, 479 (2001)); ``device_kind=classical``.

:class:`PtIcmSampler` takes any dimod BQM and works on its Ising form
E(s) = offset + Σ_i h_i s_i + Σ_{i<j} J_ij s_i s_j, s_i = ±1 (a BINARY model is converted; the
offset is kept). The betas are in units of the model's energy scale: the sampler divides h and J by
their largest absolute value ``energy_scale`` (reported in the info) before applying them, so
β = 1 is the inverse temperature at which the largest single term costs e^{-1}.

One read is one independent run of ``num_sweeps`` PT sweeps on a ladder of temperatures
β_0 < β_1 < … < β_{K−1}, with two replicas (chains a and b) at each temperature:

- **Metropolis** at each β_k: every spin in turn is flipped with probability min(1, e^{−β_k ΔE}).
- **Replica exchange** after each sweep, within each chain, for each adjacent pair in turn: the
  states at β_k and β_{k+1} swap with probability min(1, exp((β_k − β_{k+1})(E_k − E_{k+1}))).
- **Houdayer move**, every ``icm_every`` sweeps at each of the ``icm_temperatures`` coldest
  temperatures: take the overlap q_i = s_i^a s_i^b of the two replicas at that β, pick a random
  site with q = −1, grow the cluster of q = −1 sites connected to it through nonzero couplings
  J_ij and flip it in both replicas. Each term then keeps its sum over the two replicas: a field
  term because the pair's values at a cluster site are exchanged; a bond inside the cluster or
  outside it likewise; a bond from a cluster site i to a neighbour j outside has q_j = +1 and
  J_ij s_j (s_i^a + s_i^b) = 0 before and after. So E_a + E_b is unchanged and the move needs no
  acceptance test. As Zhu et al., it is applied only at low temperatures: above the percolation
  threshold of the q = −1 sites the cluster is almost the whole system and the move amounts to an
  exchange of the two replicas.

A read returns the lowest-energy state any of its replicas held during the run (checked after
every accepted flip and cluster move); its energy in the sample set is computed by dimod from the
input BQM, in the input vartype. Reads are seeded from ``np.random.SeedSequence(seed).spawn(num_reads)``
(each read owns its generator) and run on ``usable_cores()`` threads, each read one
nogil kernel call timed on its own, so the samples do not depend on the thread count.
``info["pt_icm"]`` holds the settings, the seed, the per-read wall times, the number of cluster moves
and the exchange acceptance of each adjacent temperature pair.

The kernels compile on the first call (about 3 s) and are cached on disk (numba ``cache=True``);
later processes load them in a fraction of a second.

>>> import dimod
>>> bqm = dimod.BinaryQuadraticModel({"a": 1.0, "b": -1.0}, {("a", "b"): -0.5}, 0.25, "SPIN")
>>> ss = PtIcmSampler().sample(bqm, num_reads=3, seed=7, num_sweeps=10, num_temperatures=4)
>>> ss.first.sample == {"a": -1, "b": 1}, float(ss.first.energy), len(ss)
(True, -1.25, 3)
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import dimod
import numpy as np

from atmexp.errors import UserError
from atmexp.solvers.base import SOLVERS, Solver, SolverConfig, usable_cores

# Tuned on the one-hot delay QUBOs (Δd = 6, d_max = 18) of 48-200 variables in
# bench/bench_solvers.py and random_instance(50, 104): at 100 sweeps every read of those reached the
# optimum (8 temperatures, or 50 sweeps, left 200-variable instances at p ≈ 0.8-0.9), ~10 ms per read
# for 200 variables. β_max = 100 is cold enough to hold the optimum (at β_max = 20 p fell to ~0.02),
# and 16 temperatures keep every adjacent exchange acceptance above ~0.15. Without cluster moves
# the same ladder reached p ≈ 0.1 on the 200-variable instances.
DEFAULTS: dict = {
    "beta_min": 1.0,
    "beta_max": 100.0,
    "num_temperatures": 16,
    "betas": None,
    "num_sweeps": 100,
    "icm_every": 1,
    "icm_temperatures": 0.5,
}


def beta_ladder(
    *, beta_min: float, beta_max: float, num_temperatures: int, betas: Sequence[float] | None = None
) -> np.ndarray:
    """The ascending betas: ``betas`` sorted when given, else ``num_temperatures`` geometric
    steps from ``beta_min`` to ``beta_max``.

    >>> beta_ladder(beta_min=1.0, beta_max=4.0, num_temperatures=3).tolist()
    [1.0, 2.0, 4.0]
    """
    if betas is not None:
        return np.sort(np.asarray(list(betas), dtype=np.float64))
    return np.geomspace(beta_min, beta_max, num_temperatures)


def icm_count(icm_temperatures: float, num_temperatures: int) -> int:
    """How many of the coldest temperatures get cluster moves: a value in [0, 1) is a share of the
    ladder (rounded up), a whole number ≥ 1 a count.

    >>> icm_count(0.5, 8), icm_count(0.3, 8), icm_count(3, 8), icm_count(0, 8)
    (4, 3, 3, 0)
    """
    if icm_temperatures < 1:
        return math.ceil(icm_temperatures * num_temperatures - 1e-12)
    return int(icm_temperatures)


def check_settings(settings: dict, *, prefix: str = "", error: type[Exception] = ValueError) -> None:
    """Raise ``error`` with a one-line message naming the key (``prefix`` + name) on a bad setting."""

    def bad(key: str, value, rule: str):
        raise error(f"{prefix}{key}={value} {rule}")

    betas = settings["betas"]
    if betas is not None:
        values = [float(b) for b in betas]
        if len(values) < 2:
            bad("betas", values, "must hold >= 2 values (two temperatures at least)")
        if not all(math.isfinite(b) and b > 0 for b in values):
            bad("betas", values, "must be finite and > 0")
        num_temperatures = len(values)
    else:
        if not (math.isfinite(settings["beta_min"]) and settings["beta_min"] > 0):
            bad("beta_min", settings["beta_min"], "must be finite and > 0")
        if not (math.isfinite(settings["beta_max"]) and settings["beta_max"] >= settings["beta_min"]):
            bad("beta_max", settings["beta_max"], f"must be finite and >= {prefix}beta_min={settings['beta_min']}")
        num_temperatures = settings["num_temperatures"]
        if num_temperatures < 2:
            bad("num_temperatures", num_temperatures, "must be >= 2")
    if settings["num_sweeps"] < 1:
        bad("num_sweeps", settings["num_sweeps"], "must be >= 1")
    if settings["icm_every"] < 1:
        bad("icm_every", settings["icm_every"], "must be >= 1")
    icm = settings["icm_temperatures"]
    if not (math.isfinite(icm) and icm >= 0):
        bad("icm_temperatures", icm, "must be >= 0 (a share below 1, else a count)")
    if icm >= 1 and (icm != int(icm) or icm > num_temperatures):
        bad("icm_temperatures", icm, f"must be a share in [0, 1) or a whole count <= {num_temperatures} temperatures")


def ising_arrays(bqm: dimod.BinaryQuadraticModel):
    """``(labels, h, indptr, nbr, w, energy_scale)``: the SPIN form of ``bqm`` as symmetric CSR
    arrays without zero couplings, divided by the largest |h_i|, |J_ij| (1 when all are zero)."""
    spin = bqm if bqm.vartype is dimod.SPIN else bqm.change_vartype(dimod.SPIN, inplace=False)
    labels = list(spin.variables)
    h, (row, col, J), _ = spin.to_numpy_vectors(variable_order=labels)
    h = np.asarray(h, dtype=np.float64)
    J = np.asarray(J, dtype=np.float64)
    keep = J != 0
    row, col, J = np.asarray(row)[keep].astype(np.int64), np.asarray(col)[keep].astype(np.int64), J[keep]
    scale = max(float(np.abs(h).max(initial=0.0)), float(np.abs(J).max(initial=0.0)))
    scale = scale if scale > 0 else 1.0
    n = len(labels)
    src = np.concatenate([row, col])
    dst = np.concatenate([col, row])
    val = np.concatenate([J, J]) / scale
    order = np.lexsort((dst, src))
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    return (
        labels,
        np.ascontiguousarray(h / scale),
        indptr,
        np.ascontiguousarray(dst[order]),
        np.ascontiguousarray(val[order]),
        scale,
    )


_compiled = threading.Lock()
_compile_seconds: list[float] = []


def compile_kernels() -> float:
    """Compile (or load from numba's cache) the kernels once per process; returns the seconds the
    first call took (later calls return the same number)."""
    with _compiled:
        if not _compile_seconds:
            from atmexp.solvers import _pt_icm_kernel as k

            t0 = time.perf_counter()
            h = np.zeros(2)
            indptr = np.array([0, 1, 2], dtype=np.int64)
            nbr = np.array([1, 0], dtype=np.int64)
            w = np.array([1.0, 1.0])
            k.pt_icm_read(
                h,
                indptr,
                nbr,
                w,
                np.array([1.0, 2.0]),
                1,
                1,
                1,
                np.array([1, 2, 3, 4], dtype=np.uint64),
                np.zeros(2, np.int8),
                np.zeros(1, np.int64),
                np.zeros(2, np.int64),
            )
            _compile_seconds.append(time.perf_counter() - t0)
        return _compile_seconds[0]


def read_states(seed: int | None, num_reads: int) -> tuple[int, np.ndarray]:
    """The root entropy and one xoshiro256** state (4 uint64) per read, from
    ``np.random.SeedSequence(seed).spawn(num_reads)``."""
    root = np.random.SeedSequence(seed)
    states = np.array(
        [child.generate_state(4, dtype=np.uint64) for child in root.spawn(num_reads)], dtype=np.uint64
    ).reshape(num_reads, 4)
    states[~states.any(axis=1), 0] = 1  # xoshiro's one forbidden state
    return int(root.entropy), states


class PtIcmSampler(dimod.Sampler):
    """Parallel tempering with Houdayer cluster moves (module docstring). Every option of
    :meth:`sample` is keyword-only; those left out take :data:`DEFAULTS`."""

    parameters = {"num_reads": [], "seed": [], **{key: [] for key in DEFAULTS}}
    properties = {"defaults": dict(DEFAULTS), "energy_units": "betas in units of max |h_i|, |J_ij| of the SPIN model"}

    def sample(
        self,
        bqm: dimod.BinaryQuadraticModel,
        *,
        num_reads: int = 1,
        seed: int | None = None,
        num_threads: int | None = None,
        **options,
    ) -> dimod.SampleSet:
        """``num_reads`` independent runs seeded by ``seed`` (None: fresh entropy, reported), on
        ``num_threads`` threads (default: the usable cores); ``options`` override
        :data:`DEFAULTS`."""
        from atmexp.solvers import _pt_icm_kernel as k

        unknown = sorted(set(options) - set(DEFAULTS))
        if unknown:
            raise ValueError(f"unknown PtIcmSampler option(s): {', '.join(unknown)}; allowed: {', '.join(DEFAULTS)}")
        settings = {**DEFAULTS, **options}
        check_settings(settings)
        if num_reads < 1:
            raise ValueError(f"num_reads={num_reads} must be >= 1")
        betas = beta_ladder(
            beta_min=settings["beta_min"],
            beta_max=settings["beta_max"],
            num_temperatures=settings["num_temperatures"],
            betas=settings["betas"],
        )
        num_icm = icm_count(settings["icm_temperatures"], betas.size)
        labels, h, indptr, nbr, w, scale = ising_arrays(bqm)
        entropy, states = read_states(seed, num_reads)
        n = len(labels)
        spins = np.ones((num_reads, n), dtype=np.int8)
        swaps = np.zeros((num_reads, betas.size - 1), dtype=np.int64)
        counters = np.zeros((num_reads, 2), dtype=np.int64)
        wall = np.zeros(num_reads)
        compile_s = compile_kernels()
        sweeps, every = int(settings["num_sweeps"]), int(settings["icm_every"])

        def read(i: int) -> None:
            t0 = time.perf_counter()
            if n:
                k.pt_icm_read(
                    h, indptr, nbr, w, betas, sweeps, every, num_icm, states[i], spins[i], swaps[i], counters[i]
                )
            wall[i] = time.perf_counter() - t0

        threads = max(1, min(num_threads or usable_cores(), num_reads))
        t0 = time.perf_counter()
        if threads == 1:
            for i in range(num_reads):
                read(i)
        else:
            with ThreadPoolExecutor(threads) as pool:
                list(pool.map(read, range(num_reads)))
        total = time.perf_counter() - t0

        samples = spins if bqm.vartype is dimod.SPIN else (spins + 1) // 2
        moves = int(counters[:, 0].sum())
        info = {
            "pt_icm": {
                "wall_time_per_read_s": float(wall.mean()),
                "read_wall_s": wall.tolist(),
                "wall_s": total,
                "threads": threads,
                "jit_first_call_s": compile_s,
                "seed": entropy,
                "read_seeds": "np.random.SeedSequence(seed).spawn(num_reads), 4 uint64 each (xoshiro256**)",
                "energy_scale": scale,
                "betas": betas.tolist(),
                "num_sweeps": sweeps,
                "icm_every": every,
                "icm_temperatures": num_icm,
                "icm_moves": moves,
                "icm_moves_per_read": moves / num_reads,
                "icm_mean_cluster_size": float(counters[:, 1].sum()) / moves if moves else 0.0,
                "swap_acceptance": (swaps.sum(axis=0) / (2.0 * sweeps * num_reads)).tolist(),
            }
        }
        return dimod.SampleSet.from_samples_bqm((samples, labels), bqm, info=info)


@dataclass
class PtIcmConfig(SolverConfig):
    """Settings of :class:`PtIcmSampler` (betas in units of the model's max |coefficient|)."""

    name: str = "pt_icm"
    num_reads: int = 100
    beta_min: float = DEFAULTS["beta_min"]
    beta_max: float = DEFAULTS["beta_max"]
    num_temperatures: int = DEFAULTS["num_temperatures"]
    betas: list[float] | None = field(default=None)
    num_sweeps: int = DEFAULTS["num_sweeps"]
    icm_every: int = DEFAULTS["icm_every"]
    icm_temperatures: float = DEFAULTS["icm_temperatures"]


@SOLVERS.register("pt_icm")
class PtIcm(Solver):
    Config = PtIcmConfig

    @classmethod
    def check(cls, cfg, root):
        super().check(cfg, root)
        check_settings(_settings(cfg), prefix="solver.", error=UserError)

    def sampler(self, target):
        compile_kernels()  # before the pipeline starts its clock: JIT time is no part of T99
        return PtIcmSampler()

    def parameters(self):
        return _settings(self.cfg)

    def sweeps_per_read(self, info):
        """Metropolis sweeps of every replica: num_sweeps × 2 replicas × temperatures."""
        temperatures = len(self.cfg.betas) if self.cfg.betas is not None else self.cfg.num_temperatures
        return float(self.cfg.num_sweeps * 2 * temperatures)


def _settings(cfg) -> dict:
    out = {key: getattr(cfg, key) for key in DEFAULTS}
    out["betas"] = None if cfg.betas is None else [float(b) for b in cfg.betas]
    return out
