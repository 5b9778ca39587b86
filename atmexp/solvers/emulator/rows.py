"""The rows of an emulated sample set: each kernel call's final states finished as they come (vartype,
energies, histogram keys, label order) and the histogram of distinct rows."""

from __future__ import annotations

import dimod
import numpy as np


def histogram(states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(states, axis=0, return_index=True, return_counts=True)[1:]`` for rows of ±1 or
    0/1: the first row of each distinct one, and its count, in the same order as numpy's. Rows
    packed to bits (first variable the most significant) compare as bytes exactly as the rows
    compare lexicographically, and sorting them as opaque keys of 1/8 the size is far faster than
    numpy's sort of structured rows (``docs/emulator.md``)."""
    if states.shape[1] == 0:
        return np.zeros(1, np.int64), np.array([len(states)], np.int64)
    return histogram_of_keys(np.packbits(states > 0, axis=1))


def histogram_of_keys(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`histogram` of the rows whose ``np.packbits(rows > 0, axis=1)`` are ``keys``."""
    _, first, counts = np.unique(
        keys.view(np.dtype((np.void, keys.shape[1]))).ravel(), return_index=True, return_counts=True
    )
    return first, counts


class PerBatch:
    """The work per read that follows the anneal, done by :func:`~atmexp.solvers.emulator.compiled.anneal_compiled`'s worker on
    each kernel call's rows as soon as they are final, while the other threads anneal on: the
    rows in the model's vartype, their energies (dimod's), their histogram keys (of the rows in the
    model's order, so that the histogram lists distinct rows in :func:`histogram`'s order), and then
    the rows' columns in ``sorted_labels``' order, the order ``SampleSet.from_samples`` would
    otherwise gather them into on one thread (dimod 0.12 gathers even labels already sorted)."""

    def __init__(self, bqm: dimod.BinaryQuadraticModel, labels: list, *, num_reads: int, histogram: bool):
        self.bqm, self.labels = bqm, labels
        try:  # as from_samples sorts: stably, and not at all for labels Python cannot order
            perm = sorted(range(len(labels)), key=labels.__getitem__)
        except TypeError:
            perm = list(range(len(labels)))
        self.perm = None if perm == list(range(len(labels))) else np.array(perm, np.int64)
        self.sorted_labels = [labels[k] for k in perm]
        self.energies = np.empty(num_reads)
        self.keys = np.empty((num_reads, -(-len(labels) // 8)), np.uint8) if histogram else None

    def __call__(self, first: int, rows: np.ndarray) -> None:
        if self.bqm.vartype is dimod.BINARY:
            rows += 1
            rows //= 2
        stop = first + len(rows)
        self.energies[first:stop] = self.bqm.energies((rows, self.labels))
        if self.keys is not None:
            self.keys[first:stop] = np.packbits(rows > 0, axis=1)
        if self.perm is not None:
            rows[:] = rows[:, self.perm]
