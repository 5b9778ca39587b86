"""Chain strength and the embedded Ising model.

The study's chain coupling J_F < 0 is given as a magnitude, ``chain_strength`` = −J_F, either in
absolute Ising units or *relative* to the largest |coefficient| of the embedded Ising model
without its chains (the study's units for its J_F sweep). The embedded model is what a QPU is
programmed with: h_i spread evenly over a chain, J_ij split evenly over the couplers between two
chains (dwave.embedding.embed_bqm), and J = −chain_strength on every edge inside a chain.
A third mode, uniform torque compensation (dwave-system's default), sets the magnitude from the
problem's couplings: prefactor · RMS(J) · sqrt(average degree).
"""

from __future__ import annotations

import dimod
import networkx as nx

from atmexp.qubo.ising import max_abs_coefficient
from atmexp.registry import Registry

#: ``embedding.chain_strength_mode``: how ``embedding.chain_strength`` becomes |J_F| in Ising units.
CHAIN_STRENGTH_MODES = Registry(
    "chain-strength mode", key="embedding.chain_strength_mode", packages=("atmexp.embedding",)
)


def embedded_ising(
    bqm: dimod.BinaryQuadraticModel, chains: dict, target: nx.Graph, *, chain_strength: float
) -> dimod.BinaryQuadraticModel:
    """The SPIN model on the target's qubits, chains coupled with J = −chain_strength."""
    from dwave.embedding import embed_bqm

    spin = bqm.spin if bqm.vartype is dimod.BINARY else bqm
    return embed_bqm(spin, chains, target.adj, chain_strength=chain_strength)


@CHAIN_STRENGTH_MODES.register("absolute")
def absolute(bqm, chains, target, value: float) -> float:
    """|J_F| = value, in Ising units (the study's J_F = −1)."""
    return float(value)


@CHAIN_STRENGTH_MODES.register("relative")
def relative(bqm, chains, target, value: float) -> float:
    """|J_F| = value · the largest |coefficient| of the embedded Ising model without its chains."""
    return float(value) * max_abs_coefficient(embedded_ising(bqm, chains, target, chain_strength=0.0))


@CHAIN_STRENGTH_MODES.register("uniform_torque_compensation")
def uniform_torque_compensation(bqm, chains, target, value: float) -> float:
    """dwave-system's default: value (the prefactor) · RMS(J) · sqrt(average degree)."""
    from dwave.embedding.chain_strength import uniform_torque_compensation as utc

    spin = bqm.spin if bqm.vartype is dimod.BINARY else bqm
    return float(utc(spin, embedding=chains, prefactor=value))


def resolve_chain_strength(
    bqm: dimod.BinaryQuadraticModel, chains: dict, target: nx.Graph, *, mode: str, value: float
) -> float:
    """Chain strength in absolute Ising units for ``mode`` (a :data:`CHAIN_STRENGTH_MODES` option)."""
    return CHAIN_STRENGTH_MODES.get(mode)(bqm, chains, target, value)
