r"""dwave-system's ``MinimizeEnergy`` chain-break resolution, compiled (numba), with the same results.

The method (``dwave.embedding.chain_breaks.MinimizeEnergy``): per sample, each intact chain takes
its qubits' value; each broken chain c starts from its local field given the intact chains,

.. math::  e_c = h_c + \sum_{d\ \text{intact}} J_{cd}\, s_d ,

and, largest |e_c| first (ties: the smaller e_c, then the lower chain index, as its heap orders
them), takes s_c = −1 if e_c > 0 else +1 (0 for BINARY), after which every other broken
neighbour's e gains J_{cd} s_c. dwave-system runs this as a Python loop per sample, which on
10^4-read emulator calls with many broken chains takes longer than the anneal itself; here it is a
compiled loop. The sums run over each chain's neighbours in the BQM's own adjacency order, in
float64, so the energies, the ties and hence the samples are the same as dwave-system's
(``tests/test_embedding.py`` compares them on random samples).
"""

from __future__ import annotations

from functools import cache

import dimod
import numpy as np


@cache
def _compiled():
    """The compiled loop; numba is imported on first use, not when the chain-break registry is
    scanned at start-up."""
    from atmexp._numba import numba

    return numba.njit(cache=True, nogil=True)(_resolve)


def _resolve(samples, cptr, cqubits, h, aptr, anbr, aval, zero, out):
    num_chains = cptr.shape[0] - 1
    e = np.empty(num_chains, np.float64)
    broken = np.empty(num_chains, np.bool_)
    for s in range(samples.shape[0]):
        row = samples[s]
        for c in range(num_chains):
            first = row[cqubits[cptr[c]]]
            ones = 0
            for k in range(cptr[c], cptr[c + 1]):
                ones += row[cqubits[k]] == 1
            size = cptr[c + 1] - cptr[c]
            broken[c] = 0 < ones < size
            out[s, c] = 0 if broken[c] else first
        for c in range(num_chains):
            if broken[c]:
                acc = 0.0
                for k in range(aptr[c], aptr[c + 1]):
                    acc += out[s, anbr[k]] * aval[k]
                e[c] = h[c] + acc
        while True:
            best = -1
            for c in range(num_chains):
                if broken[c]:
                    if best < 0:
                        best = c
                    else:
                        a, b = abs(e[c]), abs(e[best])
                        if a > b or (a == b and e[c] < e[best]):
                            best = c
            if best < 0:
                break
            val = zero if e[best] > 0 else 1
            out[s, best] = val
            broken[best] = False
            for k in range(aptr[best], aptr[best + 1]):
                d = anbr[k]
                if broken[d]:
                    e[d] += val * aval[k]
    return out


class MinimizeEnergy:
    """A chain-break method with dwave-system's ``MinimizeEnergy`` interface and results."""

    def __init__(self, bqm: dimod.BinaryQuadraticModel, embedding):
        self.chain_to_var = {frozenset(chain): v for v, chain in embedding.items()}
        self.bqm = bqm

    def __call__(self, samples, chains):
        samples, labels = dimod.as_samples(samples)
        if labels != range(len(labels)):
            relabel = {v: idx for idx, v in enumerate(labels)}
            chains = [[relabel[v] for v in chain] for chain in chains]
        else:
            chains = [list(chain) for chain in chains]
        variables = [self.chain_to_var[frozenset(labels[c] for c in chain)] for chain in chains]
        # by chain index, in the adjacency order dwave-system's loop sums in
        bqm = self.bqm.relabel_variables({v: idx for idx, v in enumerate(variables)}, inplace=False)
        n = len(chains)
        h = np.array([bqm.linear[c] for c in range(n)], dtype=np.float64)
        nbrs = [list(bqm.adj[c].items()) for c in range(n)]
        aptr = np.concatenate([[0], np.cumsum([len(x) for x in nbrs])]).astype(np.int64)
        anbr = np.array([d for x in nbrs for d, _ in x], dtype=np.int64)
        aval = np.array([j for x in nbrs for _, j in x], dtype=np.float64)
        cptr = np.concatenate([[0], np.cumsum([len(c) for c in chains])]).astype(np.int64)
        cqubits = np.array([q for c in chains for q in c], dtype=np.int64)
        zero = -1 if bqm.vartype is dimod.SPIN else 0
        out = np.empty((samples.shape[0], n), dtype=np.int8)
        _compiled()(np.ascontiguousarray(samples, dtype=np.int8), cptr, cqubits, h, aptr, anbr, aval, zero, out)
        return out, np.arange(samples.shape[0])
