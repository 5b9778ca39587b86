"""Certified optima: MaxSAT models of the delay problem and of the QUBO, the unbounded variant,
penalty-weight validity maps, and the pipeline's reference energy."""

from atmexp.exact.continuous import D0Max, UnboundedOptimum, d0_max, unbounded_optimum
from atmexp.exact.delay_maxsat import DelaySolution, solve_delays
from atmexp.exact.infeasible import infeasible_minimum
from atmexp.exact.validity import BoundaryPoint, CertifiedWeights, ValidityMap, certified_weights, validity_map

__all__ = [
    "BoundaryPoint",
    "CertifiedWeights",
    "D0Max",
    "DelaySolution",
    "UnboundedOptimum",
    "ValidityMap",
    "certified_weights",
    "d0_max",
    "infeasible_minimum",
    "solve_delays",
    "unbounded_optimum",
    "validity_map",
]
