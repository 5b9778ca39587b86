r"""Binary: a_i = Σ_k 2^k b_{i,k} with K = ⌈log2(N_d + 1)⌉ bits per flight; indices above N_d penalised.

Every function g of flight i's K bits is one multilinear polynomial, g = Σ_S c_S u_{i,S} with
u_{i,S} = Π_{k∈S} b_{i,k} and the Möbius coefficients c_S = Σ_{T⊆S} (−1)^{|S∖T|} g(T) (integers
for a 0/1 table). So, over the *product basis* u_{i,S}, the value and band indicators are linear:

.. math::  [lo \le a_i \le hi] = \sum_S c_S^{[lo, hi]}\, u_{i,S}, \qquad
           f_{encoding,i} = [a_i > N_d] = \sum_S c_S^{(N_d, 2^K)}\, u_{i,S},

and every conflict term is quadratic in the u's, as in the other encodings. Labels: "b[i,k]" for a
bit, "b[i,0*2]" for u_{i,{0,2}}. Each product with |S| ≥ 2 is an auxiliary (ancilla) qubit, defined
as u_{i,S} = u_{i,S∖{max S}} · b_{i,max S} and enforced by dimod's AND-gate penalty
(:func:`dimod.generators.and_gate`: 3p + uv − 2up − 2vp, 0 when p = uv and ≥ 1 otherwise). That
is the substitution dimod's ``make_quadratic`` performs; its pair order comes from Python sets and
changes between processes (dimod issue #1327), so the products here are built flight by flight in
a fixed order, which also lets every conflict of a flight share them.

**Strength of the AND gates.** Let A_i (B_i) be the sum of |c| over the terms of f_conflict
(f_encoding) that contain an auxiliary of flight i, and give every gate of flight i the strength
(A_i + 1) in f_conflict and (B_i + 1) in f_encoding (a part with no such term gets none). If the
auxiliaries of a set W of flights are wrong, each flight in W breaks at least one of its own gates
(a wrong product with a satisfied gate has a wrong factor), so each part rises by more than its
terms can fall: f_encoding(x, z) ≥ [a > N_d]-count(x) and f_conflict(x, z) ≥ f_conflict(x, z*(x)),
one of them strictly. Hence both parts are ≥ 0 on every state, infeasible index bits cost at least
min(λ_e, λ_c) as in one-hot, and wrong auxiliaries cost more than the same bits with the right
ones: λ_e, λ_c > E* certifies the weights (the default test). The auxiliaries count in
``logical_qubits`` and are reported as ``ancilla_qubits``.

>>> enc = Binary()
>>> enc.bits(0, 2), enc.state(2, 2)
(('b[0,0]', 'b[0,1]'), (0, 1))
>>> enc.penalty(0, 2).linear  # [a > 2] = [a = 3] = b0·b1
{'b[0,0*1]': 1.0}
>>> enc.band(0, 1, 1, 2)  # [a = 1] = b0 − b0·b1
{'b[0,0]': 1.0, 'b[0,0*1]': -1.0}
"""

from __future__ import annotations

import re
from functools import lru_cache

import dimod
import numpy as np

from atmexp.qubo.encodings import ENCODINGS, Encoding, Part, Terms, bit_width

_PRODUCT = re.compile(r"^b\[([^,\]]+),(\d+(?:\*\d+)+)\]$")


def _key(text: str):
    """A variable's key in a label: a flight's int, or a model variable's string key."""
    return int(text) if text.isdigit() else text


def label(i: int, ks) -> str:
    """Label of u_{i,S} for S = ``ks`` (a bit when |S| = 1)."""
    return f"b[{i},{'*'.join(str(k) for k in sorted(ks))}]"


@lru_cache(maxsize=4096)
def mobius(width: int, values: frozenset[int]) -> tuple[tuple[int, int], ...]:
    """(subset mask, coefficient ≠ 0) of the indicator of ``values`` ⊆ [0, 2^width) as a
    multilinear polynomial in the bits.

    >>> mobius(2, frozenset({3}))  # [a = 3] = b0 b1
    ((3, 1),)
    >>> mobius(2, frozenset({1, 2}))  # b0 + b1 − 2 b0 b1
    ((1, 1), (2, 1), (3, -2))
    """
    c = np.array([int(v in values) for v in range(1 << width)], dtype=np.int64)
    for k in range(width):
        bit = 1 << k
        for mask in range(1 << width):
            if mask & bit:
                c[mask] -= c[mask ^ bit]
    return tuple((mask, int(v)) for mask, v in enumerate(c) if v)


@ENCODINGS.register("binary")
class Binary(Encoding):
    def num_bits(self, nd: int) -> int:
        return bit_width(nd)

    def bits(self, i, nd):
        return tuple(label(i, (k,)) for k in range(bit_width(nd)))

    def index(self, i, nd):
        return {label(i, (k,)): 1 << k for k in range(bit_width(nd))}

    def _form(self, i: int, values: frozenset[int], nd: int) -> dict:
        width = bit_width(nd)
        form: dict = {}
        for mask, c in mobius(width, values):
            key = None if mask == 0 else label(i, [k for k in range(width) if mask >> k & 1])
            form[key] = float(c)
        return form

    def band(self, i, lo, hi, nd):
        return self._form(i, frozenset(range(lo, min(hi, nd) + 1)), nd)

    def penalty(self, i, nd):
        part = Part()
        part.add_linear(self._form(i, frozenset(range(nd + 1, 1 << bit_width(nd))), nd))
        return part

    def state(self, a, nd):
        return tuple(a >> k & 1 for k in range(bit_width(nd)))

    def decode(self, bits, nd):
        a = bits.astype(np.int64) @ (1 << np.arange(bits.shape[1], dtype=np.int64))
        valid = a <= nd
        return valid, np.where(valid, a, -1)

    def value_literals(self, i, l, nd):
        return tuple((label(i, (k,)), bool(l >> k & 1)) for k in range(bit_width(nd)))

    def invalid_patterns(self, i, nd):
        # a > N_d: at the highest bit where a and N_d differ, a has 1 and N_d has 0.
        width = bit_width(nd)
        out = []
        for k in range(width):
            if not nd >> k & 1:
                higher = tuple((label(i, (m,)), bool(nd >> m & 1)) for m in range(k + 1, width))
                out.append(((label(i, (k,)), True), *higher))
        return out

    def products(self, used, nd):
        wanted: set[tuple[int, tuple[int, ...]]] = set()
        for v in used:
            m = _PRODUCT.match(v)
            if m is None:
                raise ValueError(f"{v!r} is not a binary product variable")
            i, ks = _key(m.group(1)), tuple(int(k) for k in m.group(2).split("*"))
            while len(ks) >= 2:
                wanted.add((i, ks))
                ks = ks[:-1]
        out = []
        for i, ks in sorted(wanted, key=lambda t: (t[0], len(t[1]), t[1])):
            out.append((label(i, ks), label(i, ks[:-1]), label(i, ks[-1:])))
        return out

    def reinforce(self, terms: Terms, instance, nd) -> Terms:
        flight_of = {p: _key(_PRODUCT.match(p).group(1)) for p, _, _ in terms.products}
        strength = {}
        for name, part in (("encoding", terms.encoding), ("conflict", terms.conflict)):
            touched = {f: 0.0 for f in instance.flights}
            for v, c in part.linear.items():
                if v in flight_of:
                    touched[flight_of[v]] += abs(c)
            for (u, v), c in part.quadratic.items():
                for f in {flight_of[w] for w in (u, v) if w in flight_of}:
                    touched[f] += abs(c)
            strength[name] = {f: s + 1.0 for f, s in touched.items() if s > 0}
        for p, u, v in terms.products:
            for name, part in (("encoding", terms.encoding), ("conflict", terms.conflict)):
                s = strength[name].get(flight_of[p])
                if s is None:
                    continue
                gate = dimod.generators.and_gate(u, v, p, strength=s)
                part.add_linear(dict(gate.linear))
                for (a, b), c in gate.quadratic.items():
                    part.add_quadratic(a, b, c)
                part.offset += gate.offset
        return terms
