r"""One-hot: the study's encoding (docs/model.md §4). N_d + 1 bits x_{i,l} ("d[i,l]" in the paper).

.. math::

    a_i = \sum_l l\, x_{i,l}, \qquad [lo \le a_i \le hi] = \sum_{l=lo}^{hi} x_{i,l}, \qquad
    f_{encoding,i} = \Big(\sum_l x_{i,l} - 1\Big)^2 = 1 - \sum_l x_{i,l} + 2 \sum_{l<m} x_{i,l} x_{i,m}.

A state is valid when exactly one bit is set. f_conflict,k = Σ_l x_{i,l} Σ_{m ∈ F_k(l)} x_{j,m} has one
coupler per forbidden pair of values. Every part is ≥ 0 on every state and f_encoding, f_conflict
are integers, so an infeasible state costs at least min(λ_encoding, λ_conflict): λ_e, λ_c > E*
certifies the weights (the default test of :class:`~atmexp.qubo.encodings.Encoding`).

>>> enc = OneHot()
>>> enc.bits(0, 2), enc.state(1, 2)
(('d[0,0]', 'd[0,1]', 'd[0,2]'), (0, 1, 0))
>>> enc.band(0, 1, 2, 2)
{'d[0,1]': 1.0, 'd[0,2]': 1.0}
"""

from __future__ import annotations

import numpy as np

from atmexp.qubo.encodings import ENCODINGS, Encoding, Part


def label(i: int, l: int) -> str:
    """Variable label of x_{i,l}."""
    return f"d[{i},{l}]"


@ENCODINGS.register("one_hot")
class OneHot(Encoding):
    def num_bits(self, nd: int) -> int:
        return nd + 1

    def bits(self, i, nd):
        return tuple(label(i, l) for l in range(nd + 1))

    def index(self, i, nd):
        return {label(i, l): l for l in range(nd + 1)}

    def band(self, i, lo, hi, nd):
        return {label(i, m): 1.0 for m in range(lo, hi + 1)}

    def penalty(self, i, nd):
        part = Part(offset=1.0)
        for l in range(nd + 1):
            part.linear[label(i, l)] = -1.0
        for l in range(nd + 1):
            for m in range(l + 1, nd + 1):
                part.quadratic[(label(i, l), label(i, m))] = 2.0
        return part

    def state(self, a, nd):
        return tuple(int(l == a) for l in range(nd + 1))

    def decode(self, bits, nd):
        ones = bits.sum(axis=1)
        valid = ones == 1
        return valid, np.where(valid, bits.argmax(axis=1), -1)

    def value_literals(self, i, l, nd):
        return ((label(i, l), True),)

    def invalid_patterns(self, i, nd):
        # No bit set, or some two bits set.
        none = tuple((label(i, l), False) for l in range(nd + 1))
        two = [((label(i, l), True), (label(i, m), True)) for l in range(nd + 1) for m in range(l + 1, nd + 1)]
        return [none, *two]

    def infeasible_floor(self, weights):
        if min(weights.encoding, weights.conflict, weights.delay) < 0:
            return None
        return min(weights.encoding, weights.conflict)

    def infeasible_candidates(self, qubo):
        """All flights at zero delay, and the same with one flight's bits cleared."""
        base = qubo.assignment({i: 0 for i in qubo.instance.flights})
        out = [base]
        for i in qubo.instance.flights:
            x = dict(base)
            x[label(i, 0)] = 0
            out.append(x)
        return out
