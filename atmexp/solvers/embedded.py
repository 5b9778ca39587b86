"""Sampling the embedded problem through Ocean's own embedding path.

``FixedEmbeddingComposite`` over a structured child that sits where a QPU sits: the QPU emulator,
a real ``DWaveSampler``, or ``MockDWaveSampler`` with simulated annealing substituted. The logical
model is submitted in SPIN form, as a QPU is programmed; chains are resolved by the chosen
chain-break method; optional spin-reversal gauges (dwave-preprocessing's
``SpinReversalTransformComposite``) go between the embedding and the device, and a gauge's reads
that one device call cannot hold are split over several calls. The child's raw (physical) sample
set is kept, so a run can be re-analysed later with another chain-break method, and so is what
every call to the device reported (timing, problem id and label) with the auto-scaling of the
problem it was sent (:class:`CallRecorder`). A reverse anneal's logical initial state goes to the
device on the chains (:func:`embed_initial_state`), as dwave-system's ``EmbeddingComposite``
spreads it (docs/qpu.md, "Anneal schedules").
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping
from dataclasses import dataclass

import dimod
import numpy as np

from atmexp.embedding.chain_breaks import chain_break_method


class _PassThrough(dimod.ComposedSampler, dimod.Structured):
    """A composite that shows its child's structure, so it can sit under an embedding composite."""

    def __init__(self, child: dimod.Sampler):
        self._children = [child]

    @property
    def children(self):
        return self._children

    @property
    def parameters(self):
        return self.child.parameters

    @property
    def properties(self):
        return self.child.properties

    @property
    def nodelist(self):
        return self.child.nodelist

    @property
    def edgelist(self):
        return self.child.edgelist


class RecordingComposite(_PassThrough):
    """Passes every call to its structured child and keeps the child's (raw) sample sets."""

    def __init__(self, child: dimod.Sampler):
        super().__init__(child)
        self.raw: list[dimod.SampleSet] = []

    def sample(self, bqm, **parameters):
        ss = self.child.sample(bqm, **parameters)
        ss.resolve()
        self.raw.append(ss)
        # a copy upwards: when every chain is one qubit, dwave-system's unembed_sampleset relabels
        # the sample set it is given in place, which would leave the kept raw reads with logical
        # labels
        return ss.copy()


def mock_sa_qpu(target, *, num_sweeps: int, seed: int):
    """MockDWaveSampler on the target graph with dwave-samplers' SA in place of the QPU."""
    from dwave.samplers import SimulatedAnnealingSampler
    from dwave.system.testing import MockDWaveSampler

    return MockDWaveSampler(
        nodelist=sorted(target.graph.nodes),
        edgelist=sorted(tuple(sorted(e)) for e in target.graph.edges),
        topology_type=target.family,
        topology_shape=list(target.shape),
        substitute_sampler=SimulatedAnnealingSampler(),
        substitute_kwargs={"num_sweeps": num_sweeps, "seed": seed},
        parameter_warnings=False,
    )


class CallRecorder(_PassThrough):
    """Directly above the device: keeps every call's sample set, to read what the device reported
    once all calls are resolved (so that calls to a remote device are all submitted before the
    first answer is awaited), and the auto-scaling of each problem it sent, computed from the
    device's ``h_range`` and ``j_range`` as a QPU's auto-scaling does
    (:func:`atmexp.solvers.emulator.programmed_scaling`) unless the device reports its own."""

    def __init__(self, child: dimod.Sampler):
        super().__init__(child)
        self._calls: list[tuple[dict, dimod.SampleSet]] = []

    def sample(self, bqm, **parameters):
        from atmexp.solvers.emulator import programmed_scaling

        call: dict = {"num_reads": int(parameters.get("num_reads", 1))}
        props = getattr(self.child, "properties", None) or {}
        if "h_range" in props and "j_range" in props:  # now: a gauge composite changes the model after the call
            call.update(
                programmed_scaling(
                    bqm,
                    h_range=props["h_range"],
                    j_range=props["j_range"],
                    auto_scale=bool(parameters.get("auto_scale", True)),
                )
            )
        ss = self.child.sample(bqm, **parameters)
        self._calls.append((call, ss))
        return ss

    def calls(self) -> list[dict]:
        """Per call: ``num_reads``, the device's ``timing``, ``problem_id`` and ``problem_label``
        where it reported them, ``auto_scale_factor`` and ``c_max_programmed``."""
        out = []
        for call, ss in self._calls:
            ss.resolve()
            call = dict(call, **{k: ss.info[k] for k in ("timing", "problem_id", "problem_label") if k in ss.info})
            emu = ss.info.get("emulator")
            if emu:
                call.update(
                    auto_scale_factor=float(emu["auto_scale_factor"]), c_max_programmed=float(emu["c_max_programmed"])
                )
            out.append(call)
        return out

    def emulator_info(self) -> dict | None:
        """The first call's ``info["emulator"]`` (the in-process emulator's report), if any."""
        for _, ss in self._calls:
            if ss.info.get("emulator"):
                return ss.info["emulator"]
        return None


def embed_initial_state(
    state: Mapping[Hashable, int], chains: Mapping[Hashable, tuple], *, vartype=dimod.BINARY
) -> dict:
    """The physical initial state, in SPIN: every qubit of variable v's chain gets v's value,
    2·x_v − 1 for a BINARY ``state`` (x_v ∈ {0, 1}), s_v itself for a SPIN one (s_v = ±1).

    >>> embed_initial_state({"a": 1, "b": 0}, {"a": (4, 0), "b": (7,)})
    {4: 1, 0: 1, 7: -1}
    """
    vartype = dimod.as_vartype(vartype)
    missing = [v for v in chains if v not in state]
    if missing:
        raise ValueError(f"the initial state has no value for the variable(s) {missing[:5]}")
    out = {}
    for v, chain in chains.items():
        x = int(state[v])
        allowed = (0, 1) if vartype is dimod.BINARY else (-1, 1)
        if x not in allowed:
            raise ValueError(f"the initial state of {v!r} is {x}, not one of {allowed}")
        spin = 2 * x - 1 if vartype is dimod.BINARY else x
        out.update({q: spin for q in chain})
    return out


class _WithParameters(_PassThrough):
    """Adds fixed parameters (a physical initial state) to every call of its child."""

    def __init__(self, child: dimod.Sampler, **extra):
        super().__init__(child)
        self.extra = extra

    def sample(self, bqm, **parameters):
        return self.child.sample(bqm, **parameters, **self.extra)


def reads_per_call(total: int, limit: int) -> list[int]:
    """``total`` reads as the fewest calls of at most ``limit`` reads each, as evenly as possible.

    >>> reads_per_call(10000, 10000), reads_per_call(25000, 10000)
    ([10000], [8334, 8333, 8333])
    """
    calls = max(1, math.ceil(total / limit))
    return [total // calls + (1 if i < total % calls else 0) for i in range(calls)]


class _SplitReads(_PassThrough):
    """Splits a call's ``num_reads`` over the fewest calls of at most ``max_reads`` each, submitted
    before any is awaited, and concatenates their samples."""

    def __init__(self, child: dimod.Sampler, *, max_reads: int):
        super().__init__(child)
        self.max_reads = max_reads

    def sample(self, bqm, *, num_reads: int = 1, **parameters):
        sets = [self.child.sample(bqm, num_reads=r, **parameters) for r in reads_per_call(num_reads, self.max_reads)]
        if len(sets) == 1:
            return sets[0]
        # unresolved, so that a gauge composite above submits its next gauge before this one's answers
        return dimod.SampleSet.from_future(_All(sets), lambda all_: dimod.concatenate(all_.sets))


class _All:
    """Done when all of its sample sets are (the future of their concatenation)."""

    def __init__(self, sets: list[dimod.SampleSet]):
        self.sets = sets

    def done(self) -> bool:
        return all(s.done() for s in self.sets)


@dataclass(frozen=True, eq=False)
class EmbeddedSamples:
    """Logical samples, the raw physical ones, and what each device call reported
    (:meth:`CallRecorder.calls`)."""

    logical: dimod.SampleSet
    raw: dimod.SampleSet
    calls: tuple[dict, ...] = ()
    emulator: dict | None = None


def sample_embedded(
    bqm: dimod.BinaryQuadraticModel,
    child: dimod.Sampler,
    *,
    chains: dict,
    chain_strength: float,
    chain_break: str,
    num_reads: int,
    num_gauges: int = 0,
    gauge_seed: int = 0,
    max_reads_per_call: int | None = None,
    device_parameters: dict | None = None,
    initial_state: Mapping | None = None,
) -> EmbeddedSamples:
    """Logical BINARY samples (with ``chain_break_fraction``), the raw physical ones, and the calls;
    ``device_parameters`` go to every device call, and so does ``initial_state`` (a logical BINARY
    state) on the chains (:func:`embed_initial_state`)."""
    from dwave.system import FixedEmbeddingComposite

    spin = bqm.spin if bqm.vartype is dimod.BINARY else bqm
    params = dict(device_parameters or {}, num_reads=num_reads)
    calls = CallRecorder(child)
    device: dimod.Sampler = calls
    if initial_state is not None:
        device = _WithParameters(device, initial_state=embed_initial_state(initial_state, chains))
    if max_reads_per_call is not None:
        device = _SplitReads(device, max_reads=max_reads_per_call)
    if num_gauges:
        device = _Gauged(device, num_gauges=num_gauges, seed=gauge_seed)
        params["num_reads"] = num_reads // num_gauges
    # Above the gauges, so that the raw samples kept are in the problem's own frame.
    recorder = RecordingComposite(device)
    composite = FixedEmbeddingComposite(recorder, embedding=chains)
    ss = composite.sample(
        spin,
        chain_strength=chain_strength,
        chain_break_method=chain_break_method(chain_break, spin, chains),
        chain_break_fraction=True,
        **params,
    )
    raw = dimod.concatenate(recorder.raw) if len(recorder.raw) > 1 else recorder.raw[0]
    return EmbeddedSamples(
        logical=ss.change_vartype(dimod.BINARY), raw=raw, calls=tuple(calls.calls()), emulator=calls.emulator_info()
    )


class _Gauged(_PassThrough):
    """Spin-reversal gauges with seeded transforms (True flips that variable in that gauge)."""

    def __init__(self, child, *, num_gauges: int, seed: int):
        super().__init__(child)
        self.num_gauges = num_gauges
        self.seed = seed

    def sample(self, bqm, **parameters):
        from dwave.preprocessing import SpinReversalTransformComposite

        rng = np.random.default_rng(self.seed)
        srts = rng.random((self.num_gauges, bqm.num_variables)) > 0.5
        return SpinReversalTransformComposite(self.child).sample(bqm, srts=srts, **parameters)


def reunembed(
    raw: dimod.SampleSet, bqm: dimod.BinaryQuadraticModel, chains: dict, *, chain_break: str
) -> dimod.SampleSet:
    """Logical samples from saved raw ones, with any chain-break method (for replay)."""
    from dwave.embedding import unembed_sampleset

    spin = bqm.spin if bqm.vartype is dimod.BINARY else bqm
    raw = raw.change_vartype(dimod.SPIN) if raw.vartype is not dimod.SPIN else raw
    ss = unembed_sampleset(
        raw, chains, spin, chain_break_method=chain_break_method(chain_break, spin, chains), chain_break_fraction=True
    )
    return ss.change_vartype(dimod.BINARY)


def intact_reads(raw: dimod.SampleSet, bqm: dimod.BinaryQuadraticModel, chains: dict) -> dimod.SampleSet:
    """The raw reads with every chain intact (all qubits of each chain agree), as logical BINARY
    samples with their ``num_occurrences``, nothing repaired: dwave-system's ``discard`` chain-break
    method keeps exactly those rows."""
    return reunembed(raw, bqm, chains, chain_break="discard")
