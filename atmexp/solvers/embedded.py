"""Sampling the embedded problem through Ocean's own embedding path.

``FixedEmbeddingComposite`` over a structured child that sits where a QPU sits: the QPU emulator,
a real ``DWaveSampler``, or ``MockDWaveSampler`` with simulated annealing substituted. The logical
model is submitted in SPIN form, as a QPU is programmed; chains are resolved by the chosen
chain-break method; optional spin-reversal gauges (dwave-preprocessing's
``SpinReversalTransformComposite``) go between the embedding and the device. The child's raw
(physical) sample set is kept, so a run can be re-analysed later with another chain-break method.
"""

from __future__ import annotations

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


@dataclass(frozen=True, eq=False)
class EmbeddedSamples:
    logical: dimod.SampleSet
    raw: dimod.SampleSet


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
    **child_parameters,
) -> EmbeddedSamples:
    """Logical BINARY samples (with ``chain_break_fraction``) and the raw physical ones."""
    from dwave.system import FixedEmbeddingComposite

    spin = bqm.spin if bqm.vartype is dimod.BINARY else bqm
    params = dict(child_parameters, num_reads=num_reads)
    device: dimod.Sampler = child
    if num_gauges:
        device = _Gauged(child, num_gauges=num_gauges, seed=gauge_seed)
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
    return EmbeddedSamples(logical=ss.change_vartype(dimod.BINARY), raw=raw)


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


def reunembed(raw: dimod.SampleSet, bqm: dimod.BinaryQuadraticModel, chains: dict, *, chain_break: str) -> dimod.SampleSet:
    """Logical samples from saved raw ones, with any chain-break method (for replay)."""
    from dwave.embedding import unembed_sampleset

    spin = bqm.spin if bqm.vartype is dimod.BINARY else bqm
    raw = raw.change_vartype(dimod.SPIN) if raw.vartype is not dimod.SPIN else raw
    ss = unembed_sampleset(raw, chains, spin, chain_break_method=chain_break_method(chain_break, spin, chains),
                           chain_break_fraction=True)
    return ss.change_vartype(dimod.BINARY)


def intact_reads(raw: dimod.SampleSet, bqm: dimod.BinaryQuadraticModel, chains: dict) -> dimod.SampleSet:
    """The raw reads with every chain intact (all qubits of each chain agree), as logical BINARY
    samples with their ``num_occurrences``, nothing repaired: dwave-system's ``discard`` chain-break
    method keeps exactly those rows."""
    return reunembed(raw, bqm, chains, chain_break="discard")
