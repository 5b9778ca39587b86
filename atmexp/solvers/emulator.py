r"""An offline emulator of a D-Wave QPU's control path, as a structured dimod sampler.

:class:`QpuEmulatorSampler` sits where a ``DWaveSampler`` sits (e.g. under
``dwave.system.FixedEmbeddingComposite``): it receives the *embedded* model on physical qubits,
exactly as a QPU is programmed, and returns one read per anneal. What it emulates is the part of
the machine that limits the study's results (MODEL.md §5): auto-scaling into the hardware ranges,
control errors fixed in absolute hardware units, a finite-temperature anneal, and the timing.

Problem
-------
A BINARY model is converted to SPIN, s = 2x − 1 (offsets kept), so the QPU sees

.. math::  H(s) = \sum_i h_i s_i + \sum_{(i,j)} J_{ij} s_i s_j, \qquad s_i \in \{-1, +1\},

on nodes and edges of the hardware graph (anything else raises ``ValueError``, as a QPU does).

Auto-scaling
------------
As the QPU's ``auto_scale``: with ranges h ∈ [h_min, h_max], J ∈ [j_min, j_max] (default [−2, 2]
and [−1, 1]) the model is divided by

.. math::  α = \max\Big(\max_{h_i>0} \tfrac{h_i}{h_{max}}, \max_{h_i<0} \tfrac{h_i}{h_{min}},
                         \max_{J_{ij}>0} \tfrac{J_{ij}}{j_{max}}, \max_{J_{ij}<0} \tfrac{J_{ij}}{j_{min}}\Big),

chain couplings included, so the largest coefficient just fills its range (scaling up as well as
down). ``info["emulator"]["auto_scale_factor"]`` records 1/α: h = 4 gives 0.5, J = −3 gives 1/3.
With ``auto_scale=False`` coefficients outside the ranges raise ``ValueError``.

Control errors
--------------
The programmed problem is h̃_i = h_i/α + δh_i, J̃_ij = J_ij/α + δJ_ij with δh ~ N(0, σ_h²),
δJ ~ N(0, σ_J²) in absolute hardware units (default σ = 1/30 of the largest |J|, about the 2000Q's
precision). Because σ does not shrink with the problem, a model whose small coefficients are
≈ max/C_max loses them in the noise once C_max ≳ 1/σ; and the chain coupling, being usually the
largest coefficient, sets α, so strong chains shrink everything else towards the noise. These two
are the precision effects the study saw.

When they are drawn (``noise_refresh``):

- ``"programming"`` (default): δh afresh for every read, δJ afresh every ``reads_per_programming``
  reads (default 100). On the hardware the qubits' flux noise (1/f) moves the biases from anneal to
  anneal, while the couplers' errors (calibration, DAC steps, crosstalk) are static for a
  programming. A 10^4-read call is emulated as 100 programmings of 100 reads, so its success
  probability is the average over control-error realisations, which is what the study's repeated
  runs (several embeddings and calls per instance) sampled, with a small sampling error of its
  own. The timing model still charges one programming per call: what a caller of a QPU pays.
- ``"read"``: δh and δJ afresh for every read (the fullest average; per-read couplings make the
  anneal 1.5-2.5x slower).
- ``"call"``: one realisation of both for the whole call, as a single programming of the QPU
  holds it (p then belongs to that realisation).

Dynamics
--------
Each read is an independent classical anneal of H̃ (the noisy, scaled problem) in hardware units:
Metropolis at inverse temperature β_k, geometric from ``beta_range[0]`` to ``beta_range[1]`` over
K = max(``min_sweeps``, round(``sweeps_per_us`` · annealing_time)) sweeps. The geometric ramp
stands for the growth of the problem energy scale B(s)/2 against a fixed k_B·T during a QPU
anneal; the final β is β_eff = B(s*)/(2 k_B T) at freeze-out, a few units for a 2000Q at ~13 mK
(hence the default 5). A read starts from uniformly random spins (the transverse-field ground
state measured in the computational basis). One sweep proposes (in the order given under
*Implementation*)

1. *single-spin moves*: every qubit, s_i → −s_i with ΔE = −2 s_i f_i, f_i = h̃_i + Σ_j J̃_ij s_j,
   accepted with probability min(1, e^{−β ΔE});
2. *cluster moves*: every cluster of qubits, flipping the whole cluster c with

   .. math::  ΔE_c = -2 \sum_{i \in c} s_i \Big(\tilde h_i + \sum_{j \notin c} \tilde J_{ij} s_j\Big),

   accepted the same way. Clusters are the chains when ``chains`` is given, else the connected
   components of the strongly ferromagnetic couplers, J ≤ ``cluster_bond_fraction`` · min J (the
   chain couplings of an embedded model).

Why this and not plain single-spin annealing: on an embedded one-hot problem a flight changes
delay only by flipping two whole chains, which single-spin moves must do domain wall by domain
wall against the chain coupling, so the search freezes (measured: no optimum in 10^4 reads of a
91-logical-qubit instance). A QPU does find such ground states: strongly coupled chains freeze and
tunnel as units, i.e. the hardware's relevant degrees of freedom are the logical spins, which is
what cluster moves give, while the single-spin moves keep what chains do when they are weak
(they break). Both moves satisfy detailed balance for H̃ (each is its own inverse, proposed with a
fixed schedule), so at fixed β the anneal samples the Boltzmann distribution of the noisy problem;
the emulator is a thermal sampler of the programmed problem, which is the standard classical model
of a QPU at freeze-out. How its chains break at weak J_F compared with what is known of hardware,
and how much of p the chain-break repair contributes (``success_probability_unrepaired``), is in
``docs/emulator.md``. Spin-vector Monte Carlo (Shin, Smith, Smolin and Vazirani) with the same
cluster moves is the alternative; it needs the annealing schedule A(s), B(s) of the device, which
it would be guessing here, and continuous-angle updates that cost more per move, for no effect on
the control-path precision that this emulator exists to reproduce.

Implementation
--------------
``kernel="numba"`` (the default, :mod:`atmexp.solvers._emulator_kernel`): a compiled sweep over a
(qubits × reads) float32 state, SIMD across the reads of a batch, about four batches (programmings)
per kernel call, on a thread pool over all usable cores; each cluster's qubits are proposed one
after another and then the cluster, the qubits in no cluster last. Every read has its own random streams (initial
spins, δh, acceptances; δJ per programming), so a sample depends on the seed and the read's
index only: not on ``batch_size`` nor on the thread count. ``kernel="numpy"``
(:mod:`atmexp.solvers.emulator_numpy`): the implementation before issue 15, one colour class at a
time with sparse products (every qubit by colour class, a Chimera subgraph being bipartite, else
a DSATUR colouring; then every cluster by colour class of the cluster graph), one thread, samples
dependent on ``batch_size``; kept as the reference
the compiled kernel is checked against (same moves and acceptance rule, so p agrees within its
sampling error: ``tests/test_emulator.py``, ``bench/bench_emulator.py``).

Defaults and why
----------------
- ``noise_h_sigma = noise_j_sigma = 1/30``: the study's stated 2000Q precision (MODEL.md §5).
- ``noise_refresh = "programming"``, ``reads_per_programming = 100``: see *Control errors*.
- ``beta_range = (0.1, 8)``: from effectively random (β·max|J| ≪ 1) to β_eff = 8, inside the
  range of effective inverse temperatures of a few to ~10 (hardware units) reported for D-Wave
  processors at freeze-out; lower β_eff thermally excites the smallest logical gaps (Δd/d_max = 1/3
  in QUBO units here) and loses ground states of even small instances, higher β_eff changes
  little.
- ``sweeps_per_us = 10`` (200 sweeps at the study's 20 µs): not a physical constant. Enough for
  p of a few tenths on the smallest I_18 instances and for p to fall smoothly with size; ten times
  more sweeps raises p on mid-size instances severalfold, so p is a property of this dynamics, not
  a prediction of the hardware's absolute success rate.
- ``cluster_bond_fraction = 0.5``: couplers at least half as ferromagnetic as the strongest are
  chain couplings (every chain coupling of a uniform chain strength; all couplings of the one-hot
  QUBO are antiferromagnetic). With spin-reversal gauges, chain couplings change sign: pass
  ``chains`` then.
- ``batch_size = 128``: reads annealed together. With the compiled kernel a batch never spans two
  programmings (its reads share their couplings), so at the default 100 reads per programming a
  batch is one programming, padded to the SIMD width (112 lanes with AVX-512, 104 with AVX2),
  and about four batches share a kernel call (:func:`_groups`); it only sets speed and memory
  (about 8·qubits·batch_size bytes per batch). The numpy kernel used 256 (pass it to reproduce
  its old samples).
- ``kernel = "numba"``: see *Implementation*.

Timing model
------------
As a QPU reports it (µs), with T_a = ``annealing_time``, T_r = readout, T_d = delay between reads
(plus ``readout_thermalization``) and T_p = programming (plus ``programming_thermalization``):

.. math::  t_{sampling} = R\,(T_a + T_r + T_d), \qquad t_{access} = T_p + t_{sampling}.

The defaults are the DW_2000Q_6 problem-timing data of August 2022 as shipped in
``dwave.cloud.testing.mocks.qpu_problem_timing_data("2000q")``: typical programming time
10536.81 µs, programming thermalization 1000 µs, readout 10^2.2975 ≈ 198.4 µs per read, delay
20.54 µs per read. Network and post-processing overheads are not modelled (reported as 0).

Every sample set carries ``info["timing"]`` and ``info["emulator"]`` (all settings, the
auto-scale factor, the sweeps and seeds used, ``device_kind="simulated"``). Sample energies are
those of the model passed in (unscaled, noiseless), in its own vartype. Results are deterministic
given ``seed`` and the settings (with the numpy kernel, ``batch_size`` included), whatever the
number of threads.

>>> import dimod, networkx as nx
>>> qpu = QpuEmulatorSampler(nx.path_graph(3), seed=1)
>>> bqm = dimod.BinaryQuadraticModel({0: 4.0}, {(0, 1): -1.0, (1, 2): -1.0}, 0.0, "SPIN")
>>> ss = qpu.sample(bqm, num_reads=20)
>>> ss.info["emulator"]["auto_scale_factor"]
0.5
>>> [int(x) for x in ss.first.sample.values()], float(ss.first.energy)
([-1, -1, -1], -6.0)
>>> ss.info["timing"]["qpu_sampling_time"] == 20 * (20.0 + 198.4 + 20.54)
True
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from typing import Callable, Iterable, Mapping, Sequence

import dimod
import networkx as nx
import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from atmexp.qubo.ising import ZERO_TOLERANCE
from atmexp.solvers.base import usable_cores

# DW_2000Q_6, August 2022 (dwave-cloud-client's recorded problem_timing_data for "2000q").
TYPICAL_PROGRAMMING_TIME_US = 10536.81
PROGRAMMING_THERMALIZATION_US = 1000.0
READOUT_TIME_US = 198.4
DELAY_TIME_US = 20.54
DEFAULT_ANNEALING_TIME_US = 20.0
ANNEALING_TIME_RANGE_US = (1.0, 2000.0)
PRECISION_2000Q = 1.0 / 30.0

#: When the control errors are drawn (module docstring, *Control errors*).
NOISE_REFRESH: tuple[str, ...] = ("programming", "read", "call")
#: The anneal's implementation: compiled (the default) or the numpy reference (*Implementation*).
KERNELS: tuple[str, ...] = ("numba", "numpy")
# A ValueError subclass: what dimod structured samplers raise for a variable or edge off the graph.
StructureError = dimod.exceptions.BinaryQuadraticModelStructureError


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
    sweeps_per_us: float = 10.0
    min_sweeps: int = 10
    beta_range: tuple[float, float] = (0.1, 8.0)
    cluster_moves: bool = True
    cluster_bond_fraction: float = 0.5
    batch_size: int = 128
    kernel: str = "numba"

    def __post_init__(self) -> None:
        """Raises ``ValueError`` naming the first field out of range (``name=value ...``)."""
        for name in ("h_range", "j_range", "beta_range"):  # lists from a config file
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 2:
                raise ValueError(f"{name}={list(value)} must be a pair [low, high]")
            object.__setattr__(self, name, value)
        for name in ("noise_h_sigma", "noise_j_sigma", "programming_time_us", "programming_thermalization_us",
                     "readout_time_us", "delay_between_reads_us", "readout_thermalization_us"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)} must be >= 0")
        if self.kernel not in KERNELS:
            raise ValueError(f"kernel={self.kernel!r} is not allowed; allowed values: {', '.join(KERNELS)}")
        if self.noise_refresh not in NOISE_REFRESH:
            raise ValueError(f"noise_refresh={self.noise_refresh!r} is not allowed; allowed values: "
                             f"{', '.join(NOISE_REFRESH)}")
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

    def to_dict(self) -> dict:
        d = asdict(self)
        d["h_range"], d["j_range"], d["beta_range"] = list(self.h_range), list(self.j_range), list(self.beta_range)
        return d


def auto_scale_factor(h: np.ndarray, j: np.ndarray, *, h_range: Sequence[float], j_range: Sequence[float]) -> float:
    """1/α of the module docstring: the factor that makes the largest coefficient fill its range.

    >>> auto_scale_factor(np.array([4.0, -1.0]), np.array([0.5]), h_range=(-2, 2), j_range=(-1, 1))
    0.5
    >>> round(auto_scale_factor(np.array([0.0]), np.array([-3.0]), h_range=(-2, 2), j_range=(-1, 1)), 12)
    0.333333333333
    >>> auto_scale_factor(np.array([0.25]), np.array([]), h_range=(-2, 2), j_range=(-1, 1))  # scales up
    8.0
    """
    h, j = np.asarray(h, dtype=float), np.asarray(j, dtype=float)
    ratios = [0.0]
    for c, (lo, hi) in ((h, h_range), (j, j_range)):
        if c.size:
            ratios += [float(np.max(c)) / hi, float(np.min(c)) / lo]
    alpha = max(ratios)
    return 1.0 / alpha if alpha > 0 else 1.0


def _precision(h: np.ndarray, j: np.ndarray, *, sigma_h: float, sigma_j: float) -> dict[str, float]:
    """Precision of the programmed (scaled, noiseless) problem against the control errors.

    ``c_max_programmed`` is C_max (MODEL.md §4) of the programmed coefficients, equal to that of the
    model passed in, since C_max is scale-invariant; what auto-scaling changes is where the
    smallest coefficients sit against the fixed σ: ``noise_to_min_coefficient`` is
    max(σ_h / min|h|, σ_J / min|J|) in hardware units (≥ 1: the smallest terms are below the noise).
    """
    out: dict[str, float] = {}
    ratios, noise = [1.0], [0.0]
    for name, c, sigma in (("h", h, sigma_h), ("j", j, sigma_j)):
        mags = np.abs(c)
        mags = mags[mags > ZERO_TOLERANCE]
        if mags.size:
            out[f"min_abs_{name}_programmed"] = float(mags.min())
            out[f"max_abs_{name}_programmed"] = float(mags.max())
            ratios.append(float(mags.max() / mags.min()))
            noise.append(sigma / float(mags.min()))
    out["c_max_programmed"] = max(ratios)
    out["noise_to_min_coefficient"] = max(noise)
    return out


def programmed_scaling(bqm: dimod.BinaryQuadraticModel, *, h_range: Sequence[float], j_range: Sequence[float],
                       auto_scale: bool = True) -> dict[str, float]:
    """What a QPU programs for ``bqm`` (SPIN form): ``auto_scale_factor`` (1/α of the module
    docstring; 1 with ``auto_scale`` off) and ``c_max_programmed`` (:func:`_precision`), the values
    the emulator reports in ``info["emulator"]``, for a device that reports neither.

    >>> bqm = dimod.BinaryQuadraticModel({0: 4.0, 1: 0.5}, {(0, 1): -1.0}, 0.0, "SPIN")
    >>> programmed_scaling(bqm, h_range=(-2, 2), j_range=(-1, 1))
    {'auto_scale_factor': 0.5, 'c_max_programmed': 8.0}
    """
    spin = bqm if bqm.vartype is dimod.SPIN else bqm.change_vartype(dimod.SPIN, inplace=False)
    h, (_, _, j), _ = spin.to_numpy_vectors()
    scale = auto_scale_factor(h, j, h_range=h_range, j_range=j_range) if auto_scale else 1.0
    c_max = _precision(h * scale, j * scale, sigma_h=0.0, sigma_j=0.0)["c_max_programmed"]
    return {"auto_scale_factor": float(scale), "c_max_programmed": float(c_max)}


def timing_model(
    *,
    num_reads: int,
    annealing_time_us: float,
    readout_time_us: float,
    delay_us: float,
    programming_time_us: float,
) -> dict[str, float]:
    """``info["timing"]`` of a QPU call, in µs (module docstring).

    >>> t = timing_model(num_reads=10, annealing_time_us=20, readout_time_us=100, delay_us=20,
    ...                  programming_time_us=1000)
    >>> t["qpu_sampling_time"], t["qpu_access_time"]
    (1400.0, 2400.0)
    """
    sampling = num_reads * (annealing_time_us + readout_time_us + delay_us)
    return {
        "qpu_anneal_time_per_sample": float(annealing_time_us),
        "qpu_readout_time_per_sample": float(readout_time_us),
        "qpu_delay_time_per_sample": float(delay_us),
        "qpu_programming_time": float(programming_time_us),
        "qpu_sampling_time": float(sampling),
        "qpu_access_time": float(programming_time_us + sampling),
        "qpu_access_overhead_time": 0.0,
        "total_post_processing_time": 0.0,
        "post_processing_overhead_time": 0.0,
    }


def _topology_of(graph: nx.Graph) -> tuple[str | None, list[int] | None]:
    """(type, shape) from a dwave_networkx graph's metadata, as solver properties spell them."""
    meta = graph.graph
    family = meta.get("family")
    if family == "chimera":
        return family, [meta["rows"], meta["columns"], meta["tile"]]
    if family == "pegasus":
        return family, [meta["rows"]]
    if family == "zephyr":
        return family, [meta["rows"], meta["tile"]]
    return None, None


def _colour_classes(n: int, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """A proper colouring of the graph on range(n) with the given edges; colour per node.

    Two colours when the graph is bipartite (Chimera); otherwise DSATUR, which on Pegasus and
    Zephyr subgraphs needs only a handful. Fewer classes means fewer passes per sweep.
    """
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_edges_from(zip(rows.tolist(), cols.tolist()))
    if nx.is_bipartite(g):
        colour = nx.bipartite.color(g)
    else:
        colour = nx.greedy_color(g, strategy="saturation_largest_first")
    return np.array([colour[i] for i in range(n)], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class _Ordered:
    """The SPIN model in update order, scaled into hardware units.

    Qubits are permuted so that each colour class is contiguous (``class_bounds``); ``clusters``
    lists each multi-qubit cluster's qubits, clusters of one colour class together
    (``cluster_class_sizes`` clusters per class). A sweep visits qubits 0 … n−1, then the
    clusters in this order.
    """

    labels: list  # internal index → BQM variable
    h: np.ndarray  # scaled, float32
    u: np.ndarray
    v: np.ndarray
    j: np.ndarray  # scaled, float32
    class_bounds: np.ndarray  # starts of the qubit colour classes, and n
    clusters: list[np.ndarray]
    cluster_class_sizes: list[int]

    @property
    def num_clusters(self) -> int:
        return len(self.clusters)

    @property
    def max_cluster_size(self) -> int:
        return max((len(c) for c in self.clusters), default=1)

    @property
    def clustered_qubits(self) -> int:
        return sum(len(c) for c in self.clusters)


def _clusters(n: int, u: np.ndarray, v: np.ndarray, j: np.ndarray, chains: list[np.ndarray] | None,
              fraction: float) -> list[np.ndarray]:
    """Multi-qubit clusters: the given chains, or components of the strongest ferromagnetic bonds."""
    if chains is not None:
        return [c for c in chains if len(c) > 1]
    if not len(j) or j.min() >= 0:
        return []
    strong = j <= fraction * j.min()
    adj = sp.coo_matrix((np.ones(int(strong.sum())), (u[strong], v[strong])), shape=(n, n))
    _, label = connected_components(adj, directed=False)
    order = np.argsort(label, kind="stable")
    groups = np.split(order, np.flatnonzero(np.diff(label[order])) + 1)
    return [g for g in groups if len(g) > 1]


def _order(variables: list, h0: np.ndarray, u0: np.ndarray, v0: np.ndarray, j0: np.ndarray, *, scale: float,
           chains_idx: list[np.ndarray] | None, settings: EmulatorSettings, colour: bool) -> _Ordered:
    """The SPIN model (``variables``, h0, couplers (u0[e], v0[e]) of j0 as dimod's
    ``to_numpy_vectors`` gives them) in update order: by colour classes (``colour``, for the numpy
    kernel, which updates a class at once), else in the model's own order (the compiled kernel
    updates one qubit or cluster after another, for which any fixed order is a valid sweep)."""
    n = len(variables)
    u0, v0 = u0.astype(np.int64), v0.astype(np.int64)
    # Qubits of one colour class are made contiguous, so a class is a slice of the state.
    colours = _colour_classes(n, u0, v0) if colour else np.zeros(n, np.int64)
    perm = np.argsort(colours, kind="stable")
    inv = np.empty(n, np.int64)
    inv[perm] = np.arange(n)
    u, v = inv[u0], inv[v0]
    j = (j0 * scale).astype(np.float32)
    bounds = np.r_[0, np.flatnonzero(np.diff(colours[perm])) + 1, n].astype(np.int64)
    ordered: list[np.ndarray] = []
    sizes: list[int] = []
    if settings.cluster_moves:
        given = None if chains_idx is None else [inv[c] for c in chains_idx]
        clusters = _clusters(n, u, v, j, given, settings.cluster_bond_fraction)
        if clusters:
            owner = np.full(n, -1, np.int64)
            for c, members in enumerate(clusters):
                owner[members] = c
            cu, cv = owner[u], owner[v]
            between = (cu >= 0) & (cv >= 0) & (cu != cv)
            ccol = _colour_classes(len(clusters), cu[between], cv[between]) if colour else \
                np.zeros(len(clusters), np.int64)
            for colour_k in np.unique(ccol):
                chosen = np.flatnonzero(ccol == colour_k)
                ordered += [clusters[c] for c in chosen]
                sizes.append(len(chosen))
    return _Ordered([variables[k] for k in perm], (h0[perm] * scale).astype(np.float32), u, v, j, bounds,
                    ordered, sizes)


_PAD_READ = 1 << 62  # generator ids of padding lanes, apart from every real read's


def _aligned(shape: tuple[int, ...], dtype=np.float32) -> np.ndarray:
    """An uninitialised C-contiguous array on cache lines of its own: it starts on a 64-byte
    boundary (numpy only promises 16), so with rows of a multiple of 16 floats no SIMD load
    straddles a line, and no other allocation shares a line with it. The second matters: two
    threads whose small generator arrays came out of numpy's cache next to each other wrote to the
    same lines on every move, and each batch took 1.6× as long (false sharing)."""
    nbytes = int(np.prod(shape)) * np.dtype(dtype).itemsize
    buf = np.empty(nbytes + 128, np.uint8)
    start = -buf.ctypes.data % 64
    return buf[start:start + nbytes].view(dtype).reshape(shape)


def _histogram(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(states, axis=0, return_index=True, return_counts=True)[1:]`` for rows of ±1 or
    0/1: the first row of each distinct one, and its count, in the same order as numpy's. Rows
    packed to bits (first variable the most significant) compare as bytes exactly as the rows
    compare lexicographically, and sorting them as opaque keys of 1/8 the size is some 100× faster
    than numpy's sort of structured rows (1 s for 10^4 reads of 1,015 qubits)."""
    if states.shape[1] == 0:
        return np.zeros(1, np.int64), np.array([len(states)], np.int64)
    return _histogram_of_keys(np.packbits(states > 0, axis=1))


def _histogram_of_keys(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_histogram` of the rows whose ``np.packbits(rows > 0, axis=1)`` are ``keys``."""
    _, first, counts = np.unique(keys.view(np.dtype((np.void, keys.shape[1]))).ravel(), return_index=True,
                                 return_counts=True)
    return first, counts


class _PerBatch:
    """The work per read that follows the anneal, done by :func:`_anneal_compiled`'s worker on
    each kernel call's rows as soon as they are final, while the other threads anneal on: the
    rows in the model's vartype, their energies (dimod's, as before), their histogram keys (of the
    rows in the model's order, so the histogram's order of distinct rows is as before), and then
    the rows' columns in ``sorted_labels``' order, the order ``SampleSet.from_samples`` would
    otherwise gather them into on one thread (dimod 0.12 gathers even labels already sorted)."""

    def __init__(self, bqm: dimod.BinaryQuadraticModel, labels: list, *, num_reads: int, histogram: bool):
        self.bqm, self.labels = bqm, labels
        try:  # as from_samples sorts: stably, and not at all for labels Python cannot order
            perm = sorted(range(len(labels)), key=labels.__getitem__)
        except TypeError:
            perm = list(range(len(labels)))
        self.perm = None if perm == list(range(len(labels))) else np.array(perm, np.int64)
        self.sorted_labels = [labels[k] for k in perm]
        self.energies = np.empty(num_reads)
        self.keys = np.empty((num_reads, -(-len(labels) // 8)), np.uint8) if histogram else None

    def __call__(self, first: int, rows: np.ndarray) -> None:
        if self.bqm.vartype is dimod.BINARY:
            rows += 1
            rows //= 2
        stop = first + len(rows)
        self.energies[first:stop] = self.bqm.energies((rows, self.labels))
        if self.keys is not None:
            self.keys[first:stop] = np.packbits(rows > 0, axis=1)
        if self.perm is not None:
            rows[:] = rows[:, self.perm]


def _batches(num_reads: int, settings: EmulatorSettings) -> list[tuple[int, int, int]]:
    """(first read, reads, programming) of every batch; a batch never spans two programmings
    (except with ``noise_refresh="read"``, whose couplings are per read; programming −1)."""
    s = settings
    if s.noise_refresh == "read":
        return [(f, min(s.batch_size, num_reads - f), -1) for f in range(0, num_reads, s.batch_size)]
    block = s.reads_per_programming if s.noise_refresh == "programming" else num_reads
    out = []
    for start in range(0, num_reads, block):
        stop = min(start + block, num_reads)
        out += [(f, min(s.batch_size, stop - f), start // block if s.noise_refresh == "programming" else 0)
                for f in range(start, stop, s.batch_size)]
    return out


#: batches (programmings) annealed together in one kernel call; see :func:`_groups`
GROUP_BATCHES = 4


def _groups(batches: list[tuple[int, int, int]], *, threads: int, per_read: bool) -> list[list[tuple[int, int, int]]]:
    """Consecutive batches in groups of about :data:`GROUP_BATCHES`, one kernel call each, and a
    number of groups that is a multiple of ``threads`` where there are enough, so that the threads
    finish together. A move's latency is paid once per call whatever its lanes, so four
    programmings of 100 reads in one call anneal some 15–20 % faster per read than one at a time
    (a microbench of the bench's model, ``docs/emulator.md``); more adds little, as the state then spills out of the core's
    cache. Per-read couplings (``noise_refresh="read"``) take one batch per call."""
    if per_read or len(batches) <= threads:
        return [[b] for b in batches]
    count = threads * max(1, round(len(batches) / (threads * GROUP_BATCHES)))
    return [[batches[k] for k in part] for part in np.array_split(np.arange(len(batches)), count)]


def _anneal_compiled(model: _Ordered, *, num_reads: int, betas: np.ndarray, settings: EmulatorSettings,
                     seq: np.random.SeedSequence, num_threads: int | None,
                     finish: Callable[[int, np.ndarray], None] | None = None) -> tuple[np.ndarray, int]:
    """Final states (num_reads × n, int8, internal order) from the compiled kernel, and the threads
    used. Batches of at most ``batch_size`` reads of one programming run on a thread pool; every
    read's random streams are its own (:mod:`atmexp.solvers._emulator_kernel`), so neither the
    batching nor the thread count changes a sample. ``finish(first, rows)``, if given, is called
    in the worker thread on each kernel call's rows (a view of the result, which it may change in
    place) as soon as they are final: the GIL-bound work per read then overlaps the other threads' anneal
    instead of following it."""
    from atmexp.solvers import _emulator_kernel as kern
    from atmexp._numba import SIMD_LANES

    s = settings
    n, E = len(model.h), len(model.j)
    packed = kern.pack(n, model.u, model.v, model.clusters)
    index = [packed[k] for k in ("ptr", "nbr", "eid", "deg", "cptr", "members", "iptr", "inbr", "ieid", "free")]
    key_reads, key_j, key_h = (np.uint64(k) for k in seq.generate_state(3, np.uint64))
    sigma_h, sigma_j = float(s.noise_h_sigma), float(s.noise_j_sigma)
    h_call = None
    if s.noise_refresh == "call":
        h_call = model.h + kern.coupler_errors(key_h, 0, sigma_h, n)

    def couplings(programming: int) -> np.ndarray:
        j = model.j if sigma_j == 0 else model.j + kern.coupler_errors(key_j, programming, sigma_j, E)
        return np.append(j, np.float32(0.0)).astype(np.float32)

    betas = np.ascontiguousarray(betas, dtype=np.float64)
    out = np.empty((num_reads, n), dtype=np.int8)

    def run(group: list[tuple[int, int, int]]) -> None:
        # every batch's reads padded to whole SIMD registers (the padding lanes annealed and
        # discarded): a loop over the reads then has no scalar remainder
        lanes = [-(-reads // SIMD_LANES) * SIMD_LANES for _, reads, _ in group]
        seg = np.concatenate([[0], np.cumsum(lanes)]).astype(np.int64)
        R = int(seg[-1])
        S = _aligned((n + 1, R))
        H = _aligned((n, R))
        gens = list(_aligned((4, R), np.uint32))
        if h_call is not None:
            H[:] = h_call[:, None]
        for (first, reads, _), a, b in zip(group, seg[:-1], seg[1:]):
            for lo, hi, read0 in ((a, a + reads, first), (a + reads, b, _PAD_READ + first)):
                if hi > lo:
                    kern.start_batch(key_reads, read0, S, H, lo, hi, model.h, sigma_h, h_call is not None, *gens)
        scratch = _aligned((3, R))
        if group[0][2] >= 0:
            J = np.stack([couplings(programming) for _, _, programming in group])
            kern.anneal_shared(S, H, J, seg, *index, betas, *gens, scratch)
        else:
            JR = np.zeros((E + 1, R), np.float32)
            (first, reads, _), = group
            for lane in range(R):
                JR[:, lane] = couplings(first + lane if lane < reads else _PAD_READ + first + lane)
            kern.anneal_per_read(S, H, JR, *index, betas, *gens, scratch)
        for (first, reads, _), a in zip(group, seg[:-1]):
            out[first:first + reads] = S[:n, a:a + reads].T
        if finish is not None:  # a group's batches are consecutive reads
            first, stop = group[0][0], group[-1][0] + group[-1][1]
            finish(first, out[first:stop])

    batches = _batches(num_reads, s)
    threads = max(1, min(num_threads or usable_cores(), len(batches)))
    groups = _groups(batches, threads=threads, per_read=s.noise_refresh == "read")
    if threads == 1:
        for group in groups:
            run(group)
    else:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            list(pool.map(run, groups))
    return out, threads


class QpuEmulatorSampler(dimod.Sampler, dimod.Structured):
    """A simulated QPU on ``graph`` (module docstring); ``device_kind="simulated"``.

    Args:
        graph: the hardware graph (qubits and couplers), e.g. ``atmexp.embedding.target_graph``.
        topology_type, topology_shape: for ``properties["topology"]``; read from a
            dwave_networkx graph's metadata when omitted.
        seed: seeds the stream of ``sample`` calls made without their own ``seed``; None draws
            fresh OS entropy (recorded in ``info``).
        num_threads: threads of the compiled kernel (default: the cores this process may use);
            the samples do not depend on it.
        settings: keyword arguments, the fields of :class:`EmulatorSettings` (``TypeError`` for
            any other name, ``ValueError`` for an out-of-range value).

    A call costs reads · sweeps · (qubits + clusters) Metropolis updates; ``bench/bench_emulator.py``
    measures the rate against dwave-samplers' SA. Memory is bounded by ``batch_size``.
    """

    def __init__(
        self,
        graph: nx.Graph,
        *,
        topology_type: str | None = None,
        topology_shape: Sequence[int] | None = None,
        seed: int | None = None,
        num_threads: int | None = None,
        **settings,
    ) -> None:
        self.settings = EmulatorSettings(**settings)
        self.num_threads = num_threads
        self._nodelist = sorted(graph.nodes)
        self._edgelist = sorted(tuple(sorted(e)) for e in graph.edges)
        self._edgeset = frozenset(self._edgelist)
        self._nodeset = frozenset(self._nodelist)
        if topology_type is None:
            topology_type, shape = _topology_of(graph)
            topology_shape = shape if topology_shape is None else topology_shape
        self._seed_seq = np.random.SeedSequence(seed)
        self._properties = {
            "category": "qpu",
            "chip_id": "atmexp_qpu_emulator",
            "device_kind": "simulated",
            "num_qubits": len(self._nodelist),
            "qubits": list(self._nodelist),
            "couplers": [list(e) for e in self._edgelist],
            "topology": {"type": topology_type, "shape": list(topology_shape) if topology_shape else None},
            "h_range": list(self.settings.h_range),
            "j_range": list(self.settings.j_range),
            "annealing_time_range": list(ANNEALING_TIME_RANGE_US),
            "default_annealing_time": DEFAULT_ANNEALING_TIME_US,
            "default_programming_thermalization": self.settings.programming_thermalization_us,
            "default_readout_thermalization": self.settings.readout_thermalization_us,
            "num_reads_range": [1, 10**7],
            "supported_problem_types": ["ising", "qubo"],
            "emulator_settings": self.settings.to_dict(),
            "parameters": {
                "num_reads": "Number of reads (anneals), a positive integer.",
                "annealing_time": "Anneal duration in microseconds; sets the number of sweeps.",
                "seed": "Seed of this call's randomness (control errors, dynamics).",
                "chains": "Physical-qubit chains to use as clusters (default: found from the couplings).",
                "auto_scale": "Rescale h and J into h_range and j_range by the largest coefficient.",
                "answer_mode": "'histogram' (unique samples with counts) or 'raw' (one row per read).",
                "programming_thermalization": "Microseconds added to the programming time.",
                "readout_thermalization": "Microseconds added to the delay after each read.",
            },
        }
        self._parameters = {
            "num_reads": ["num_reads_range"],
            "annealing_time": ["annealing_time_range", "default_annealing_time"],
            "seed": [],
            "chains": [],
            "auto_scale": [],
            "answer_mode": [],
            "programming_thermalization": ["default_programming_thermalization"],
            "readout_thermalization": ["default_readout_thermalization"],
        }

    @classmethod
    def for_target(cls, name: str, **settings) -> "QpuEmulatorSampler":
        """The emulator on one of :data:`atmexp.embedding.targets.TARGETS` (e.g. ``chimera_c16``)."""
        from atmexp.embedding.targets import target_graph, topology

        family, shape = topology(name)
        return cls(target_graph(name), topology_type=family, topology_shape=shape, **settings)

    @property
    def nodelist(self) -> list:
        return self._nodelist

    @property
    def edgelist(self) -> list:
        return self._edgelist

    @property
    def properties(self) -> dict:
        return self._properties

    @property
    def parameters(self) -> dict:
        return self._parameters

    def num_sweeps(self, annealing_time: float) -> int:
        """Sweeps per read for an anneal of ``annealing_time`` µs."""
        s = self.settings
        return max(s.min_sweeps, int(round(s.sweeps_per_us * annealing_time)))

    def _check_structure(self, variables: list, u: np.ndarray, v: np.ndarray) -> None:
        """StructureError for a variable not a qubit, or a coupler (variables[u[e]], variables[v[e]])
        not on the graph."""
        for x in variables:
            if x not in self._nodeset:
                raise StructureError(f"variable {x!r} is not a qubit of this solver")
        for a, b in zip(u.tolist(), v.tolist()):
            if (variables[a], variables[b]) not in self._edgeset and (variables[b], variables[a]) not in self._edgeset:
                raise StructureError(f"interaction {(variables[a], variables[b])!r} is not a coupler of this solver")

    def sample(
        self,
        bqm: dimod.BinaryQuadraticModel,
        *,
        num_reads: int = 1,
        annealing_time: float | None = None,
        seed: int | None = None,
        chains: Iterable[Iterable] | Mapping | None = None,
        auto_scale: bool = True,
        answer_mode: str = "histogram",
        programming_thermalization: float | None = None,
        readout_thermalization: float | None = None,
    ) -> dimod.SampleSet:
        """Anneal ``bqm`` (physical qubits, SPIN or BINARY) ``num_reads`` times.

        Returns samples in ``bqm``'s vartype with its energies (unscaled, noiseless), sorted by
        energy when ``answer_mode="histogram"``. Raises ``ValueError`` for a variable or
        interaction not on the hardware graph, an out-of-range parameter, or (with
        ``auto_scale=False``) a coefficient outside ``h_range``/``j_range``.
        """
        t_wall = time.perf_counter()
        s = self.settings
        num_reads = int(num_reads)
        if num_reads < 1:
            raise ValueError(f"num_reads must be >= 1, not {num_reads}")
        annealing_time = DEFAULT_ANNEALING_TIME_US if annealing_time is None else float(annealing_time)
        lo, hi = ANNEALING_TIME_RANGE_US
        if not lo <= annealing_time <= hi:
            raise ValueError(f"annealing_time must be in [{lo}, {hi}] µs, not {annealing_time}")
        if answer_mode not in ("histogram", "raw"):
            raise ValueError(f"answer_mode must be histogram or raw, not {answer_mode!r}")
        spin = bqm if bqm.vartype is dimod.SPIN else bqm.change_vartype(dimod.SPIN, inplace=False)
        # the couplers in the order of spin.quadratic (each programming's δJ is drawn in it)
        variables = list(spin.variables)
        h, (u0, v0, j), _ = spin.to_numpy_vectors(variable_order=variables)
        self._check_structure(variables, u0, v0)
        if auto_scale:
            scale = auto_scale_factor(h, j, h_range=s.h_range, j_range=s.j_range)
        else:
            scale = 1.0
            if (h.size and (h.min() < s.h_range[0] or h.max() > s.h_range[1])) or \
                    (j.size and (j.min() < s.j_range[0] or j.max() > s.j_range[1])):
                raise ValueError("coefficients outside h_range/j_range with auto_scale=False")

        chains_idx = None
        if chains is not None:
            chains_idx = self._chain_indices(spin, chains)

        seq = np.random.SeedSequence(seed) if seed is not None else self._seed_seq.spawn(1)[0]
        num_sweeps = self.num_sweeps(annealing_time)
        b0, b1 = s.beta_range
        betas = np.geomspace(b0, b1, num_sweeps) if num_sweeps > 1 else np.array([b1])

        if spin.num_variables:
            model = _order(variables, h, u0, v0, j, scale=scale, chains_idx=chains_idx, settings=s,
                           colour=s.kernel == "numpy")
            labels = model.labels
            if s.kernel == "numba":
                per_batch = _PerBatch(bqm, labels, num_reads=num_reads, histogram=answer_mode == "histogram")
                states, threads = _anneal_compiled(model, num_reads=num_reads, betas=betas, settings=s, seq=seq,
                                                   num_threads=self.num_threads, finish=per_batch)
            else:
                from atmexp.solvers import emulator_numpy

                rng = np.random.Generator(np.random.SFC64(seq))
                states = emulator_numpy.anneal(
                    emulator_numpy.compile_classes(model), num_reads=num_reads, betas=betas,
                    sigma_h=s.noise_h_sigma, sigma_j=s.noise_j_sigma, refresh=s.noise_refresh,
                    reads_per_programming=s.reads_per_programming, batch_size=s.batch_size, rng=rng)
                threads, per_batch = 1, None
                if bqm.vartype is dimod.BINARY:
                    states = (states + 1) // 2
        else:
            model, states, labels, threads, per_batch = None, np.zeros((num_reads, 0), np.int8), [], 0, None
        occurrences = np.ones(num_reads, dtype=np.int64)
        if answer_mode == "histogram" and num_reads > 1:
            first, occurrences = _histogram(states) if per_batch is None else _histogram_of_keys(per_batch.keys)
            energies = bqm.energies((states[first], labels)) if per_batch is None else per_batch.energies[first]
            order = np.argsort(energies, kind="stable")
            states, occurrences, energies = states[first[order]], occurrences[order], energies[order]
        else:
            energies = bqm.energies((states, labels)) if per_batch is None else per_batch.energies

        timing = timing_model(
            num_reads=num_reads,
            annealing_time_us=annealing_time,
            readout_time_us=s.readout_time_us,
            delay_us=s.delay_between_reads_us + (s.readout_thermalization_us if readout_thermalization is None
                                                 else float(readout_thermalization)),
            programming_time_us=s.programming_time_us + (s.programming_thermalization_us
                                                          if programming_thermalization is None
                                                          else float(programming_thermalization)),
        )
        num_clusters = model.num_clusters if model else 0
        programmed = _precision(h * scale, j * scale, sigma_h=s.noise_h_sigma, sigma_j=s.noise_j_sigma)
        info = {
            "timing": timing,
            "emulator": {
                "device_kind": "simulated",
                "settings": s.to_dict(),
                "auto_scale": bool(auto_scale),
                "auto_scale_factor": float(scale),
                **programmed,
                "num_sweeps": num_sweeps,
                "num_qubits": spin.num_variables,
                "num_couplers": spin.num_interactions,
                "num_clusters": num_clusters,
                "max_cluster_size": model.max_cluster_size if model else 0,
                "clustered_qubits": model.clustered_qubits if model else 0,
                "clusters_from": "chains" if chains is not None else "couplings",
                "sweep_order": "colour classes" if s.kernel == "numpy" else "sequential",
                "num_spin_colours": len(model.class_bounds) - 1 if model else 0,
                "num_cluster_colours": len(model.cluster_class_sizes) if model else 0,
                "kernel": s.kernel,
                "threads": threads,
                "spin_updates_per_read": num_sweeps * (spin.num_variables + num_clusters),
                "noise_realisations_h": 1 if s.noise_refresh == "call" else num_reads,
                "noise_realisations_j": {"read": num_reads, "programming": -(-num_reads // s.reads_per_programming),
                                         "call": 1}[s.noise_refresh],
                "seed_entropy": str(seq.entropy),
                "seed_spawn_key": list(seq.spawn_key),
                "wall_time_s": time.perf_counter() - t_wall,
            },
        }
        if per_batch is not None:  # its columns are already in the order from_samples would sort them to
            return dimod.SampleSet.from_samples((states, per_batch.sorted_labels), vartype=bqm.vartype,
                                                energy=energies, num_occurrences=occurrences, info=info,
                                                sort_labels=False)
        return dimod.SampleSet.from_samples((states, labels), vartype=bqm.vartype, energy=energies,
                                            num_occurrences=occurrences, info=info)

    @staticmethod
    def _chain_indices(spin: dimod.BinaryQuadraticModel, chains) -> list[np.ndarray]:
        groups = chains.values() if isinstance(chains, Mapping) else chains
        seen: set = set()
        out = []
        for chain in groups:
            chain = list(chain)
            for q in chain:
                if q not in spin.variables:
                    raise ValueError(f"chain qubit {q!r} is not a variable of the model")
                if q in seen:
                    raise ValueError(f"qubit {q!r} is in more than one chain")
                seen.add(q)
            out.append(np.array([spin.variables.index(q) for q in chain], dtype=np.int64))
        return out
