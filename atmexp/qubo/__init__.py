"""The departure-delay QUBO in a chosen encoding, its Ising form and the precision measure C_max."""

from atmexp.qubo.ising import c_max
from atmexp.qubo.model import DelayGrid, PenaltyWeights, Qubo, build_qubo

__all__ = ["DelayGrid", "PenaltyWeights", "Qubo", "build_qubo", "c_max"]
