r"""Cross-check dynamics from dwave-samplers (*Schedules* in :mod:`atmexp.solvers.emulator`,
docs/emulator.md): spin-vector Monte Carlo (``svmc``; ``svmc_tf``, whose angle moves shrink with
the driver) and path-integral SQA (``sqa``), run on the programmed problem.

Each runs its sweeps with the fields of :func:`.schedule.uniform_sweeps`,
H_p = B(s)/(2 k_B T), H_d = A(s)/(2 k_B T): in units of k_B T,

.. math::  H/k_BT = H_p \Big(\sum_i \tilde h_i σ^z_i + \sum_{(i,j)} \tilde J_{ij} σ^z_i σ^z_j\Big)
                    - H_d \sum_i σ^x_i,

with σ a classical rotor (cos θ, sin θ) for SVMC and a quantum spin (imaginary-time worldlines)
for SQA. Auto-scaling and control errors are the emulator's; since these samplers anneal one model
per call, each programming (``reads_per_programming`` reads; every read with
``noise_refresh="read"``, the whole call with ``"call"``) draws one δh and one δJ for all its reads,
where the thermal kernels draw δh per read. They have no cluster moves.
"""

from __future__ import annotations

import dimod
import numpy as np

from atmexp.solvers.emulator.schedule import Sweeps
from atmexp.solvers.emulator.settings import EmulatorSettings

#: ``dynamics=`` → the rotor sampler's proposal rule, for the SVMC variants.
_ROTOR_CRITERIA = {"svmc": "MetropolisUniform", "svmc_tf": "MetropolisTF"}


def _sample(dynamics: str, bqm: dimod.BinaryQuadraticModel, sweeps: Sweeps, *, reads: int, seed: int, initial):
    from dwave.samplers import PathIntegralAnnealingSampler, RotorModelAnnealingSampler

    kwargs = dict(
        num_reads=reads,
        beta_schedule_type="custom",
        Hp_field=np.asarray(sweeps.hp, float),
        Hd_field=np.asarray(sweeps.hd, float),
        seed=seed,
    )
    if initial is not None:
        kwargs.update(initial_states=(initial, list(bqm.variables)), initial_states_generator="tile")
    if dynamics == "sqa":
        ss = PathIntegralAnnealingSampler().sample(bqm, **kwargs)
    else:
        ss = RotorModelAnnealingSampler().sample(bqm, proposal_acceptance_criteria=_ROTOR_CRITERIA[dynamics], **kwargs)
    return ss.record.sample[:, [ss.variables.index(v) for v in bqm.variables]].astype(np.int8)


def anneal_backend(
    h: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    j: np.ndarray,
    *,
    num_reads: int,
    sweeps: Sweeps,
    settings: EmulatorSettings,
    seq: np.random.SeedSequence,
    initial: np.ndarray | None,
    chained: bool,
) -> np.ndarray:
    """Final ±1 states (num_reads × n, int8, in the order of ``h``) of the scaled SPIN problem
    (h, couplers (u[e], v[e]) of j) under ``settings.dynamics``; each read starts from ``initial`` when
    given, from the previous read's final state with ``chained`` (its first read from
    ``initial``), else from random spins."""
    s = settings
    n = len(h)
    rng = np.random.Generator(np.random.SFC64(seq))
    block = s.coupler_draw_reads(num_reads) or 1
    if chained:
        block = 1
    out = np.empty((num_reads, n), np.int8)
    start_state = None if initial is None else np.asarray(initial, np.int8).reshape(1, n)
    for first in range(0, num_reads, block):
        reads = min(block, num_reads - first)
        hn = h + s.noise_h_sigma * rng.standard_normal(n)
        jn = j + s.noise_j_sigma * rng.standard_normal(len(j))
        bqm = dimod.BinaryQuadraticModel.from_numpy_vectors(hn, (u, v, jn), 0.0, dimod.SPIN)
        seed = int(rng.integers(0, 2**31 - 1))
        rows = _sample(s.dynamics, bqm, sweeps, reads=reads, seed=seed, initial=start_state)
        out[first : first + reads] = rows
        if chained:
            start_state = rows[-1:].copy()
    return out
