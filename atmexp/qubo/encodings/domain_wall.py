r"""Domain wall (Chancellor 2019; Chen, Stollenwerk and Chancellor 2021): N_d bits per flight.

Bits y_{i,1..N_d} ("y[i,l]"), with the fixed virtual bits y_{i,0} = 1 and y_{i,N_d+1} = 0. A state
is valid when y is non-increasing (a single wall); then

.. math::

    a_i = \sum_{l=1}^{N_d} y_{i,l}, \qquad [a_i = l] = y_{i,l} - y_{i,l+1}, \qquad
    [b \le a_i \le c] = \sum_{l=b}^{c} (y_{i,l} - y_{i,l+1}) = y_{i,b} - y_{i,c+1}.

The number of up-steps (0 → 1 as l grows), P_i = Σ_{l=1}^{N_d−1} y_{i,l+1}(1 − y_{i,l}), is 0
exactly on valid states. Conflict k (flights i < j):

.. math::  f_{conflict,k} = \sum_{l} (y_{i,l} - y_{i,l+1})\,(y_{j,b_l} - y_{j,c_l+1}),
           \qquad [b_l, c_l] = F_k(l),

so each value l of flight i costs one product of two differences: at most 4 couplers (fewer where
a virtual bit is a constant), where one-hot needs one coupler per forbidden value of flight j.

**How negative f_conflict gets off the valid states.** Write δ^i_l = y_{i,l} − y_{i,l+1} ∈ {−1, 0, 1}
(l = 0..N_d); flight i has P_i + 1 entries +1 and P_i entries −1. Expanding the band,
f_{conflict,k} = Σ_{(l,m) forbidden} δ^i_l δ^j_m. For fixed m the l with (l, m) forbidden are an
interval, so Σ_l δ^i_l over it telescopes to a difference of two bits of flight i, in {−1, 0, 1};
hence f_{conflict,k} is a sum of 2P_j + 1 terms in {−1, 0, 1}, and by symmetry of 2P_i + 1. So

- P_i = P_j = 0: f_{conflict,k} = [conflict k real] ∈ {0, 1};
- one of P_i, P_j is 0: f_{conflict,k} ≥ −1 (one up-step of a flight can earn −1 at every one
  of its conflicts, which is why a penalty of 1 per up-step is not enough: measured, λ = 1 left the
  QUBO minimum invalid on all 40 random instances of 3–6 flights at Δ_d = 3, d_max = 18);
- otherwise f_{conflict,k} ≥ −(2 min(P_i, P_j) + 1) ≥ −(3/2)(P_i + P_j).

(Measured on every state of two flights with N_d ≤ 7 and every band, the worst case is
f_{conflict,k} = −(P_i + P_j), a broken flight beside a valid one; a proof of that bound would
allow w_i = 1 + deg_i below. The constant 3/2 is the one proven here.)

**The encoding penalty, weighted per flight.** Hence f_{conflict,k} ≥ −(3/2)(P_i + P_j) once either
flight is invalid, and with deg_i the number of conflicts of flight i (those with a term in f),

.. math::  f_{encoding} = \sum_i w_i P_i, \qquad w_i = 1 + \tfrac32 \deg_i,

so that an infeasible state either has every flight valid and some real conflict (f ≥ λ_conflict),
or some P_i ≥ 1, and then (f_delay ≥ 0)

.. math::  f \ge \sum_i P_i \big(λ_e w_i - \tfrac32 λ_c \deg_i\big)
             = \sum_i P_i \big(λ_e + \tfrac32 \deg_i (λ_e - λ_c)\big) \ge λ_e
           \quad\text{when } λ_e \ge λ_c.

So λ_encoding ≥ λ_conflict > E* certifies the weights, the one-hot condition plus λ_e ≥ λ_c; for
λ_e < λ_c the flight with the most conflicts (Δ) needs λ_e − (3/2) Δ (λ_c − λ_e) > E*
(:meth:`DomainWall.certifies`). f_conflict can be negative off the valid states, so validity is not
monotone in λ_conflict (a large λ_conflict rewards broken walls); it is in λ_encoding (P_i ≥ 0).

>>> enc = DomainWall()
>>> enc.bits(0, 3), enc.state(2, 3)
(('y[0,1]', 'y[0,2]', 'y[0,3]'), (1, 1, 0))
>>> enc.band(0, 0, 1, 3)  # y_0 − y_2 with y_0 = 1
{None: 1.0, 'y[0,2]': -1.0}
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from atmexp.qubo.encodings import ENCODINGS, Encoding, Part, conflict_degrees

#: The constant in f_conflict,k ≥ −CONFLICT_SLACK·(P_i + P_j) (module docstring).
CONFLICT_SLACK = Fraction(3, 2)


def label(i: int, l: int) -> str:
    """Variable label of y_{i,l}, 1 ≤ l ≤ N_d."""
    return f"y[{i},{l}]"


@ENCODINGS.register("domain_wall")
class DomainWall(Encoding):
    monotone_axes = frozenset({"encoding"})

    def num_bits(self, nd: int) -> int:
        return nd

    def bits(self, i, nd):
        return tuple(label(i, l) for l in range(1, nd + 1))

    def index(self, i, nd):
        return {label(i, l): 1 for l in range(1, nd + 1)}

    def _y(self, i, l, nd) -> dict:
        """y_{i,l} as a linear form (the virtual bits are constants)."""
        if l <= 0:
            return {None: 1.0}
        if l > nd:
            return {}
        return {label(i, l): 1.0}

    def band(self, i, lo, hi, nd):
        form = dict(self._y(i, lo, nd))
        for v, c in self._y(i, hi + 1, nd).items():
            form[v] = form.get(v, 0.0) - c
        return form

    def penalty(self, i, nd):
        part = Part()
        for l in range(1, nd):
            part.linear[label(i, l + 1)] = part.linear.get(label(i, l + 1), 0.0) + 1.0
            part.quadratic[(label(i, l), label(i, l + 1))] = -1.0
        return part

    def state(self, a, nd):
        return tuple(int(l <= a) for l in range(1, nd + 1))

    def decode(self, bits, nd):
        valid = np.all(bits[:, :-1] >= bits[:, 1:], axis=1)  # non-increasing (always so for N_d = 1)
        return valid, np.where(valid, bits.sum(axis=1), -1)

    def value_literals(self, i, l, nd):
        lits = []
        if l >= 1:
            lits.append((label(i, l), True))
        if l + 1 <= nd:
            lits.append((label(i, l + 1), False))
        return tuple(lits)

    def invalid_patterns(self, i, nd):
        return [((label(i, l), False), (label(i, l + 1), True)) for l in range(1, nd)]

    def penalty_weights(self, instance, grid, delta_t):
        return {i: float(1 + CONFLICT_SLACK * d) for i, d in conflict_degrees(instance, grid, delta_t).items()}

    def certifies(self, weights, optimum_energy, instance, grid, delta_t):
        lam_e, lam_c = weights.encoding, weights.conflict
        worst = max(conflict_degrees(instance, grid, delta_t).values(), default=0)
        floor = lam_e - CONFLICT_SLACK * worst * max(0.0, lam_c - lam_e)
        return lam_c > optimum_energy and floor > optimum_energy
