r"""An offline emulator of a D-Wave QPU's control path, as a structured dimod sampler.

:class:`QpuEmulatorSampler` sits where a ``DWaveSampler`` sits (e.g. under
``dwave.system.FixedEmbeddingComposite``): it receives the *embedded* model on physical qubits,
exactly as a QPU is programmed, and returns one read per anneal. What it emulates is the part of
the machine that limits the study's results (docs/model.md §5): auto-scaling into the hardware ranges,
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
Metropolis at inverse temperature β_k over K sweeps, as *Schedules* below derives them from the
device's A(s), B(s): β_k = B(s_k)/(2 k_B T), the problem energy scale against a fixed k_B·T, and
the sweeps spread in time as the driver allows (155 on the study's 20 µs linear anneal on the
2000Q, β from 0.13 to 10.6, the last at s = 0.64). With ``beta_schedule="geometric"`` β instead runs geometrically from
``beta_range[0]`` to ``beta_range[1]`` over K = max(``min_sweeps``, round(``sweeps_per_us`` ·
annealing_time)) sweeps (the emulator's model before schedules). A read starts from uniformly random spins (the transverse-field ground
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
``docs/emulator.md``.

Schedules
---------
A call with ``anneal_schedule`` ([t µs, s] points, Ocean's form; checked by
:func:`atmexp.schedules.validate.check_schedule` against the sampler's properties) is run through
the published annealing functions A(s), B(s) of ``annealing_functions`` (default DW_2000Q_6,
:mod:`atmexp.schedules.functions`) at ``temperature_mk`` (12 mK, k_B·T ≈ 0.25 GHz·h), as
:mod:`.schedule` derives: sweep k at β_k = B(s_k)/(2 k_B T), and the sweeps spread in time with
density ``sweeps_per_us`` · A/(A + B), so that spins and chains stop moving where the device's A/B
falls to 0; a pause thermalises at fixed β before freeze-out and does nothing after it. The cluster
moves, the control errors, auto-scaling and the timing model are unchanged. A call with
``annealing_time`` T alone (the ``linear`` schedule) is the schedule [[0, 0], [T, 1]], the same
samples bit for bit (``beta_schedule="device"``, the default; ``sweeps_per_us`` = 20 keeps the
default run's p inside the interval it had under the earlier geometric ramp: docs/emulator.md).

A reverse schedule (from s = 1) needs ``initial_state``: each read starts from it
(``reinitialize_state=True``) or from the previous read's final state (``False``; the reads then
run one after another). The timing model charges the schedule's whole duration (its last t).

``dynamics="rotor"`` (:mod:`.kernel_rotor`) replaces the Ising spins by classical rotors under the
device's full Hamiltonian, driver included: spin-vector Monte Carlo whose angle moves shrink with
A/B (SVMC-TF) plus chain moves at the rate A/B, compiled like the thermal kernel, with the same
control errors, auto-scaling and timing. It shows what the thermal sampler cannot (the
suppression of Boixo et al.'s isolated ground state), at some 1.8 times the cost per sweep and a
lower p per sweep on embedded problems (docs/emulator.md).

Other ``dynamics`` select cross-check backends from dwave-samplers (:mod:`.backends`): spin-vector Monte
Carlo (``svmc``; Shin, Smith, Smolin and Vazirani), SVMC with transverse-field-dependent angle
moves (``svmc_tf``) and path-integral SQA (``sqa``), all fed H_p = B/(2 k_B T), H_d = A/(2 k_B T)
on the same schedule, with the same auto-scaling, control errors (one draw per programming) and
timing, and no cluster moves.

Implementation
--------------
``kernel="numba"`` (the default; :mod:`.compiled` drives the numba kernels of :mod:`.kernel_numba`):
a compiled sweep over a (qubits × reads) float32 state, SIMD across the reads of a batch, about
four batches (programmings) per kernel call, on a thread pool over all usable cores; each
cluster's qubits are proposed one after another and then the cluster, the qubits in no cluster
last. Every read has its own random streams (initial spins, δh, acceptances; δJ per programming),
so a sample depends on the seed and the read's index only: not on ``batch_size`` nor on the
thread count. ``kernel="numpy"`` (:mod:`.kernel_numpy`): one colour class at a time with sparse
products (every qubit by colour class, a Chimera subgraph being bipartite, else a DSATUR
colouring; then every cluster by colour class of the cluster graph), one thread, samples
dependent on ``batch_size``; the reference the compiled kernel is checked against (same moves and
acceptance rule, so p agrees within its sampling error: ``tests/test_emulator.py``,
``bench/bench_emulator.py``).

Modules
-------
- :mod:`.settings`: :class:`EmulatorSettings`, the one source of the configuration, and why its
  defaults are what they are;
- :mod:`.model`: auto-scaling, the programmed precision, the clusters and the update order;
- :mod:`.compiled`, :mod:`.kernel_numba` (and :mod:`.gaussian`, its field errors): the compiled
  anneal; :mod:`.kernel_rotor`: the rotor dynamics; :mod:`.kernel_numpy`: the numpy reference;
- :mod:`.schedule`: a schedule s(t) into sweeps through A(s), B(s); :mod:`.backends`: the
  dwave-samplers dynamics;
- :mod:`.timing`: the timing model, ``info["timing"]``;
- :mod:`.sampler`: :class:`QpuEmulatorSampler`.

Timing
------
As a QPU reports it (:mod:`.timing`): t_sampling = R (T_a + T_r + T_d) for R reads and
t_access = T_p + t_sampling (T_a: ``annealing_time`` or the schedule's duration), with the DW_2000Q_6 problem-timing data as defaults. Network and
post-processing overheads are not modelled (reported as 0).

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

from atmexp.solvers.emulator.model import auto_scale_factor, programmed_scaling
from atmexp.solvers.emulator.sampler import QpuEmulatorSampler, StructureError
from atmexp.solvers.emulator.settings import KERNELS, NOISE_REFRESH, PRECISION_2000Q, EmulatorSettings
from atmexp.solvers.emulator.timing import (
    ANNEALING_TIME_RANGE_US,
    DEFAULT_ANNEALING_TIME_US,
    DELAY_TIME_US,
    PROGRAMMING_THERMALIZATION_US,
    READOUT_TIME_US,
    TYPICAL_PROGRAMMING_TIME_US,
    timing_model,
)

__all__ = [
    "ANNEALING_TIME_RANGE_US",
    "DEFAULT_ANNEALING_TIME_US",
    "DELAY_TIME_US",
    "KERNELS",
    "NOISE_REFRESH",
    "PRECISION_2000Q",
    "PROGRAMMING_THERMALIZATION_US",
    "READOUT_TIME_US",
    "TYPICAL_PROGRAMMING_TIME_US",
    "EmulatorSettings",
    "QpuEmulatorSampler",
    "StructureError",
    "auto_scale_factor",
    "programmed_scaling",
    "timing_model",
]
