"""The sampler: :class:`QpuEmulatorSampler`, a structured dimod sampler of the emulated QPU
(:mod:`atmexp.solvers.emulator`), and the sample set it assembles from the anneal's final states."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import dimod
import networkx as nx
import numpy as np

from atmexp.schedules.functions import annealing_functions
from atmexp.schedules.validate import check_schedule
from atmexp.solvers.emulator import kernel_numpy
from atmexp.solvers.emulator.backends import anneal_backend
from atmexp.solvers.emulator.compiled import anneal_compiled
from atmexp.solvers.emulator.model import OrderedModel, auto_scale_factor, order_model, precision
from atmexp.solvers.emulator.rows import PerBatch, histogram, histogram_of_keys
from atmexp.solvers.emulator.schedule import (
    Path,
    Sweeps,
    initial_spins,
    linear_path,
    path_of,
    schedule_info,
    thermal_sweeps,
    uniform_sweeps,
)
from atmexp.solvers.emulator.settings import BACKENDS, EmulatorSettings
from atmexp.solvers.emulator.timing import (
    ANNEALING_TIME_RANGE_US,
    DEFAULT_ANNEALING_TIME_US,
    MAX_ANNEAL_SCHEDULE_POINTS,
    timing_model,
)

# A ValueError subclass: what dimod structured samplers raise for a variable or edge off the graph.
StructureError = dimod.exceptions.BinaryQuadraticModelStructureError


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


#: What an anneal returns: the final states (num_reads × n, int8, in ``bqm``'s vartype), the
#: threads used and the per-read work already done (:class:`PerBatch`), if any.
Annealed = tuple[np.ndarray, int, PerBatch | None]


def _anneal_numba(
    model: OrderedModel,
    bqm: dimod.BinaryQuadraticModel,
    *,
    num_reads: int,
    betas: np.ndarray,
    settings: EmulatorSettings,
    seq: np.random.SeedSequence,
    num_threads: int | None,
    histogram: bool,
    initial: np.ndarray | None,
    chained: bool,
    driver: np.ndarray | None = None,
) -> Annealed:
    """The compiled anneal (:mod:`atmexp.solvers.emulator.compiled`), each kernel call's rows
    finished (vartype, energies, histogram keys) in its worker thread."""
    per_batch = PerBatch(bqm, model.labels, num_reads=num_reads, histogram=histogram)
    states, threads = anneal_compiled(
        model,
        num_reads=num_reads,
        betas=betas,
        settings=settings,
        seq=seq,
        num_threads=num_threads,
        finish=per_batch,
        initial=initial,
        chained=chained,
        driver=driver,
    )
    return states, threads, per_batch


def _anneal_numpy(
    model: OrderedModel,
    bqm: dimod.BinaryQuadraticModel,
    *,
    num_reads: int,
    betas: np.ndarray,
    settings: EmulatorSettings,
    seq: np.random.SeedSequence,
    num_threads: int | None,
    histogram: bool,
    initial: np.ndarray | None,
    chained: bool,
    driver: None = None,
) -> Annealed:
    """The numpy reference anneal (:mod:`atmexp.solvers.emulator.kernel_numpy`), on one thread;
    thermal only (``driver`` is always None: the settings refuse the rotor dynamics here)."""
    s = settings
    rng = np.random.Generator(np.random.SFC64(seq))
    states = kernel_numpy.anneal(
        kernel_numpy.compile_classes(model),
        num_reads=num_reads,
        betas=betas,
        sigma_h=s.noise_h_sigma,
        sigma_j=s.noise_j_sigma,
        refresh=s.noise_refresh,
        reads_per_programming=s.reads_per_programming,
        batch_size=s.batch_size,
        rng=rng,
        initial=initial,
        chained=chained,
    )
    if bqm.vartype is dimod.BINARY:
        states = (states + 1) // 2
    return states, 1, None


@dataclass(frozen=True)
class _Kernel:
    """One implementation of the anneal (*Implementation* in :mod:`atmexp.solvers.emulator`)."""

    colour: bool  # sweeps by colour classes, so the model is ordered by them
    sweep_order: str  # as ``info["emulator"]["sweep_order"]`` records it
    anneal: Callable[..., Annealed]


#: ``kernel=`` → its implementation; the names are :data:`atmexp.solvers.emulator.settings.KERNELS`.
_KERNELS: dict[str, _Kernel] = {
    "numba": _Kernel(colour=False, sweep_order="sequential", anneal=_anneal_numba),
    "numpy": _Kernel(colour=True, sweep_order="colour classes", anneal=_anneal_numpy),
}


class QpuEmulatorSampler(dimod.Sampler, dimod.Structured):
    """A simulated QPU on ``graph`` (:mod:`atmexp.solvers.emulator`); ``device_kind="simulated"``.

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
            "max_anneal_schedule_points": MAX_ANNEAL_SCHEDULE_POINTS,
            "annealing_functions": self.settings.annealing_functions,
            "default_programming_thermalization": self.settings.programming_thermalization_us,
            "default_readout_thermalization": self.settings.readout_thermalization_us,
            "num_reads_range": [1, 10**7],
            "supported_problem_types": ["ising", "qubo"],
            "emulator_settings": self.settings.to_dict(),
            "parameters": {
                "num_reads": "Number of reads (anneals), a positive integer.",
                "annealing_time": "Anneal duration in microseconds; sets the number of sweeps.",
                "anneal_schedule": "Anneal schedule as [t µs, s] points (not with annealing_time); "
                "run through the device's A(s), B(s).",
                "initial_state": "Initial state of a reverse anneal: variable -> spin (0/1 for BINARY models).",
                "reinitialize_state": "Reverse anneal: start every read from initial_state (True) "
                "or from the previous read's final state (False).",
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
            "anneal_schedule": ["max_anneal_schedule_points", "annealing_time_range"],
            "initial_state": [],
            "reinitialize_state": [],
            "seed": [],
            "chains": [],
            "auto_scale": [],
            "answer_mode": [],
            "programming_thermalization": ["default_programming_thermalization"],
            "readout_thermalization": ["default_readout_thermalization"],
        }

    @classmethod
    def for_target(cls, name: str, **settings) -> QpuEmulatorSampler:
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

    def num_sweeps(
        self, annealing_time: float | None = None, *, anneal_schedule: Sequence[Sequence[float]] | None = None
    ) -> int:
        """Sweeps per read of the linear anneal of ``annealing_time`` µs (default 20), or of
        ``anneal_schedule`` (not checked here; :meth:`sample` checks it), under these settings."""
        if anneal_schedule is not None:
            return len(self._sweeps(path_of(anneal_schedule), given=True))
        annealing_time = DEFAULT_ANNEALING_TIME_US if annealing_time is None else float(annealing_time)
        sweeps = self._sweeps(linear_path(annealing_time), given=False)
        return self._geometric_sweeps(annealing_time) if sweeps is None else len(sweeps)

    def _geometric_sweeps(self, annealing_time: float) -> int:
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
        anneal_schedule: Sequence[Sequence[float]] | None = None,
        initial_state: Mapping | None = None,
        reinitialize_state: bool = True,
        seed: int | None = None,
        chains: Iterable[Iterable] | Mapping | None = None,
        auto_scale: bool = True,
        answer_mode: str = "histogram",
        programming_thermalization: float | None = None,
        readout_thermalization: float | None = None,
    ) -> dimod.SampleSet:
        """Anneal ``bqm`` (physical qubits, SPIN or BINARY) ``num_reads`` times.

        ``anneal_schedule`` ([t µs, s] points, not with ``annealing_time``, as on a QPU) is checked
        by :func:`atmexp.schedules.validate.check_schedule` against :attr:`properties` and run
        through the device's A(s), B(s) (*Schedules* in :mod:`atmexp.solvers.emulator`). A reverse
        schedule (from s = 1) needs ``initial_state`` (every variable of ``bqm`` → ±1, or 0/1 for
        a BINARY model); each read starts from it (``reinitialize_state=True``) or from the
        previous read's final state (``False``).

        Returns samples in ``bqm``'s vartype with its energies (unscaled, noiseless), sorted by
        energy when ``answer_mode="histogram"``. Raises ``ValueError`` for a variable or
        interaction not on the hardware graph, an out-of-range parameter, a schedule that breaks
        a rule (``ScheduleError``), or (with ``auto_scale=False``) a coefficient outside
        ``h_range``/``j_range``.
        """
        t_wall = time.perf_counter()
        s = self.settings
        num_reads = int(num_reads)
        if num_reads < 1:
            raise ValueError(f"num_reads must be >= 1, not {num_reads}")
        path = self._path(annealing_time, anneal_schedule, initial_state)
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
            if (h.size and (h.min() < s.h_range[0] or h.max() > s.h_range[1])) or (
                j.size and (j.min() < s.j_range[0] or j.max() > s.j_range[1])
            ):
                raise ValueError("coefficients outside h_range/j_range with auto_scale=False")
        start = None if initial_state is None else initial_spins(initial_state, variables, bqm.vartype)
        chained = start is not None and not reinitialize_state

        chains_idx = None
        if chains is not None:
            chains_idx = self._chain_indices(spin, chains)

        seq = np.random.SeedSequence(seed) if seed is not None else self._seed_seq.spawn(1)[0]
        sweeps = self._sweeps(path, given=anneal_schedule is not None)
        if sweeps is None:  # the standard anneal's geometric ramp (*Dynamics*)
            num_sweeps = self._geometric_sweeps(path.duration)
            b0, b1 = s.beta_range
            betas = np.geomspace(b0, b1, num_sweeps) if num_sweeps > 1 else np.array([b1])
        else:
            betas, num_sweeps = sweeps.betas, len(sweeps)

        kernel = _KERNELS[s.kernel]
        model, threads, per_batch = None, 0, None
        if spin.num_variables and s.dynamics in BACKENDS:
            states = anneal_backend(
                (h * scale).astype(np.float64),
                u0.astype(np.int64),
                v0.astype(np.int64),
                (j * scale).astype(np.float64),
                num_reads=num_reads,
                sweeps=sweeps,
                settings=s,
                seq=seq,
                initial=start,
                chained=chained,
            )
            if bqm.vartype is dimod.BINARY:
                states = (states + 1) // 2
            labels, threads = variables, 1
        elif spin.num_variables:
            model = order_model(
                variables, h, u0, v0, j, scale=scale, chains_idx=chains_idx, settings=s, colour=kernel.colour
            )
            labels = model.labels
            if start is not None and labels != variables:  # in the model's update order
                position = {x: k for k, x in enumerate(variables)}
                start = start[[position[x] for x in labels]]
            states, threads, per_batch = kernel.anneal(
                model,
                bqm,
                num_reads=num_reads,
                betas=betas,
                settings=s,
                seq=seq,
                num_threads=self.num_threads,
                histogram=answer_mode == "histogram",
                initial=start,
                chained=chained,
                driver=sweeps.hd if s.dynamics == "rotor" else None,
            )
        else:
            states, labels = np.zeros((num_reads, 0), np.int8), []
        occurrences = np.ones(num_reads, dtype=np.int64)
        if answer_mode == "histogram" and num_reads > 1:
            first, occurrences = histogram(states) if per_batch is None else histogram_of_keys(per_batch.keys)
            energies = bqm.energies((states[first], labels)) if per_batch is None else per_batch.energies[first]
            order = np.argsort(energies, kind="stable")
            states, occurrences, energies = states[first[order]], occurrences[order], energies[order]
        else:
            energies = bqm.energies((states, labels)) if per_batch is None else per_batch.energies

        reinitialize = s.reinitialize_time_us if start is not None and reinitialize_state else 0.0
        timing = timing_model(
            num_reads=num_reads,
            annealing_time_us=path.duration,
            readout_time_us=s.readout_time_us,
            delay_us=s.delay_between_reads_us
            + reinitialize
            + (s.readout_thermalization_us if readout_thermalization is None else float(readout_thermalization)),
            programming_time_us=s.programming_time_us
            + (
                s.programming_thermalization_us
                if programming_thermalization is None
                else float(programming_thermalization)
            ),
        )
        num_clusters = model.num_clusters if model else 0
        per_draw = s.coupler_draw_reads(num_reads)
        programmed = precision(h * scale, j * scale, sigma_h=s.noise_h_sigma, sigma_j=s.noise_j_sigma)
        info = {
            "timing": timing,
            "emulator": {
                "device_kind": "simulated",
                "settings": s.to_dict(),
                "auto_scale": bool(auto_scale),
                "auto_scale_factor": float(scale),
                **programmed,
                "num_sweeps": num_sweeps,
                **schedule_info(anneal_schedule, path, sweeps, s, start is not None, reinitialize_state),
                "num_qubits": spin.num_variables,
                "num_couplers": spin.num_interactions,
                "num_clusters": num_clusters,
                "max_cluster_size": model.max_cluster_size if model else 0,
                "clustered_qubits": model.clustered_qubits if model else 0,
                "clusters_from": "chains" if chains is not None else "couplings",
                "sweep_order": f"dwave-samplers {s.dynamics}" if s.dynamics in BACKENDS else kernel.sweep_order,
                "num_spin_colours": len(model.class_bounds) - 1 if model else 0,
                "num_cluster_colours": len(model.cluster_class_sizes) if model else 0,
                "kernel": s.kernel,
                "threads": threads,
                "spin_updates_per_read": num_sweeps * (spin.num_variables + num_clusters),
                "noise_realisations_h": 1 if s.noise_refresh == "call" else num_reads,
                "noise_realisations_j": num_reads if per_draw is None else -(-num_reads // per_draw),
                "seed_entropy": str(seq.entropy),
                "seed_spawn_key": list(seq.spawn_key),
                "wall_time_s": time.perf_counter() - t_wall,
            },
        }
        if per_batch is not None:  # its columns are already in the order from_samples would sort them to
            return dimod.SampleSet.from_samples(
                (states, per_batch.sorted_labels),
                vartype=bqm.vartype,
                energy=energies,
                num_occurrences=occurrences,
                info=info,
                sort_labels=False,
            )
        return dimod.SampleSet.from_samples(
            (states, labels), vartype=bqm.vartype, energy=energies, num_occurrences=occurrences, info=info
        )

    def _path(self, annealing_time, anneal_schedule, initial_state) -> Path:
        """The anneal's s(t): the schedule given (checked against :attr:`properties`), else the
        linear anneal of ``annealing_time`` (default 20 µs)."""
        if anneal_schedule is None:
            if initial_state is not None:
                raise ValueError("initial_state is for a reverse anneal: pass an anneal_schedule that starts at s = 1")
            annealing_time = DEFAULT_ANNEALING_TIME_US if annealing_time is None else float(annealing_time)
            lo, hi = ANNEALING_TIME_RANGE_US
            if not lo <= annealing_time <= hi:
                raise ValueError(f"annealing_time must be in [{lo}, {hi}] µs, not {annealing_time}")
            return linear_path(annealing_time)
        if annealing_time is not None:
            raise ValueError("annealing_time and anneal_schedule are mutually exclusive")
        check_schedule(anneal_schedule, properties=self.properties, initial_state=initial_state is not None)
        return path_of(anneal_schedule)

    def _sweeps(self, path: Path, *, given: bool) -> Sweeps | None:
        """The sweeps of ``path`` through the device's A(s), B(s) (:mod:`.schedule`); None where
        the thermal dynamics keeps its geometric ramp (no schedule ``given`` and
        ``beta_schedule="geometric"``)."""
        s = self.settings
        functions = annealing_functions(s.annealing_functions)
        options = dict(sweeps_per_us=s.sweeps_per_us, kt_ghz=s.kt_ghz, min_sweeps=s.min_sweeps)
        if s.dynamics != "thermal":  # the rotor and the backends' dynamics slow down by themselves
            return uniform_sweeps(path, functions, **options)
        if given or s.beta_schedule == "device":
            return thermal_sweeps(path, functions, **options)
        return None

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
