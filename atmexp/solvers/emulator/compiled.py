"""The compiled path: a call's reads in batches and kernel calls on a thread pool, around the
numba kernels of :mod:`atmexp.solvers.emulator.kernel_numba` (*Implementation* in
:mod:`atmexp.solvers.emulator`).

A batch holds at most ``batch_size`` reads of one programming (they share their couplings),
padded to whole SIMD registers; about :data:`GROUP_BATCHES` consecutive batches share one kernel
call. Every read's random streams are its own, so neither the batching nor the thread count
changes a sample.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from atmexp.solvers.base import usable_cores
from atmexp.solvers.emulator.model import OrderedModel
from atmexp.solvers.emulator.settings import EmulatorSettings

_PAD_READ = 1 << 62  # generator ids of padding lanes, apart from every real read's

#: batches (programmings) annealed together in one kernel call; see :func:`_groups`
GROUP_BATCHES = 4


def _aligned(shape: tuple[int, ...], dtype=np.float32) -> np.ndarray:
    """An uninitialised C-contiguous array on cache lines of its own: it starts on a 64-byte
    boundary (numpy only promises 16), so with rows of a multiple of 16 floats no SIMD load
    straddles a line, and no other allocation shares a line with it. The second matters: two
    threads whose small generator arrays came out of numpy's cache next to each other would write
    to the same lines on every move (false sharing, ``docs/emulator.md``)."""
    nbytes = int(np.prod(shape)) * np.dtype(dtype).itemsize
    buf = np.empty(nbytes + 128, np.uint8)
    start = -buf.ctypes.data % 64
    return buf[start : start + nbytes].view(dtype).reshape(shape)


def _batches(num_reads: int, settings: EmulatorSettings) -> list[tuple[int, int, int]]:
    """(first read, reads, programming) of every batch; a batch never spans two programmings
    (except with ``noise_refresh="read"``, whose couplings are per read; programming −1)."""
    s = settings
    block = s.coupler_draw_reads(num_reads)
    if block is None:
        return [(f, min(s.batch_size, num_reads - f), -1) for f in range(0, num_reads, s.batch_size)]
    out = []
    for start in range(0, num_reads, block):
        stop = min(start + block, num_reads)
        out += [(f, min(s.batch_size, stop - f), start // block) for f in range(start, stop, s.batch_size)]
    return out


def _groups(batches: list[tuple[int, int, int]], *, threads: int, per_read: bool) -> list[list[tuple[int, int, int]]]:
    """Consecutive batches in groups of about :data:`GROUP_BATCHES`, one kernel call each, and a
    number of groups that is a multiple of ``threads`` where there are enough, so that the threads
    finish together. A move's latency is paid once per call whatever its lanes, so several
    programmings in one call anneal faster per read than one at a time (``docs/emulator.md``);
    more than four adds little, as the state then spills out of the core's cache. Per-read
    couplings (``noise_refresh="read"``) take one batch per call."""
    if per_read or len(batches) <= threads:
        return [[b] for b in batches]
    count = threads * max(1, round(len(batches) / (threads * GROUP_BATCHES)))
    return [[batches[k] for k in part] for part in np.array_split(np.arange(len(batches)), count)]


def anneal_compiled(
    model: OrderedModel,
    *,
    num_reads: int,
    betas: np.ndarray,
    settings: EmulatorSettings,
    seq: np.random.SeedSequence,
    num_threads: int | None,
    finish: Callable[[int, np.ndarray], None] | None = None,
    initial: np.ndarray | None = None,
    chained: bool = False,
    driver: np.ndarray | None = None,
) -> tuple[np.ndarray, int]:
    """Final states (num_reads × n, int8, internal order) from the compiled kernel, and the threads
    used. Batches of at most ``batch_size`` reads of one programming run on a thread pool; every
    read's random streams are its own (:mod:`atmexp.solvers.emulator.kernel_numba`), so neither
    the batching nor the thread count changes a sample. ``finish(first, rows)``, if given, is
    called in the worker thread on each kernel call's rows (a view of the result, which it may
    change in place) as soon as they are final: the GIL-bound work per read then overlaps the
    other threads' anneal instead of following it.

    ``initial`` (n ±1 spins, internal order), if given, is every read's starting state instead of
    random spins (their random streams are drawn as without it). With ``chained`` each read
    instead starts from the previous read's final state (the first from ``initial``): the reads
    then run one after another, one per kernel call, on one thread.

    With ``driver`` (H_d per sweep; ``betas`` are then H_p) the rotor dynamics of
    :mod:`atmexp.solvers.emulator.kernel_rotor` runs instead of the thermal one; it needs couplings
    shared per programming (not ``noise_refresh="read"``)."""
    # imported here: numba's import (and its CPU target set by atmexp._numba) only where it runs
    from atmexp._numba import SIMD_LANES
    from atmexp.solvers.emulator import kernel_numba as kern

    if driver is not None:  # the rotor kernel and its tables only where they run
        from atmexp.solvers.emulator import kernel_rotor as rotor

    s = settings
    n, E = len(model.h), len(model.j)
    packed = kern.pack(n, model.u, model.v, model.clusters)
    index = [packed[k] for k in ("ptr", "nbr", "eid", "deg", "cptr", "members", "iptr", "inbr", "ieid", "free")]
    key_reads, key_j, key_h = (np.uint64(k) for k in seq.generate_state(3, np.uint64))
    sigma_h, sigma_j = float(s.noise_h_sigma), float(s.noise_j_sigma)
    h_call = None
    if s.noise_refresh == "call":
        h_call = model.h + kern.coupler_errors(key_h, 0, sigma_h, n)

    def couplings(programming: int) -> np.ndarray:
        j = model.j if sigma_j == 0 else model.j + kern.coupler_errors(key_j, programming, sigma_j, E)
        return np.append(j, np.float32(0.0)).astype(np.float32)

    betas = np.ascontiguousarray(betas, dtype=np.float64)
    if driver is not None:
        driver = np.ascontiguousarray(driver, dtype=np.float64)
    out = np.empty((num_reads, n), dtype=np.int8)
    # the state the next read starts from when chained (``finish`` may change ``out`` in place)
    start = None if initial is None else np.asarray(initial, np.float32).copy()

    def run(group: list[tuple[int, int, int]]) -> None:
        # every batch's reads padded to whole SIMD registers (the padding lanes annealed and
        # discarded): a loop over the reads then has no scalar remainder
        lanes = [-(-reads // SIMD_LANES) * SIMD_LANES for _, reads, _ in group]
        seg = np.concatenate([[0], np.cumsum(lanes)]).astype(np.int64)
        R = int(seg[-1])
        S = _aligned((n + 1, R))
        H = _aligned((n, R))
        gens = list(_aligned((4, R), np.uint32))
        if h_call is not None:
            H[:] = h_call[:, None]
        for (first, reads, _), a, b in zip(group, seg[:-1], seg[1:]):
            for lo, hi, read0 in ((a, a + reads, first), (a + reads, b, _PAD_READ + first)):
                if hi > lo:
                    kern.start_batch(key_reads, read0, S, H, lo, hi, model.h, sigma_h, h_call is not None, *gens)
                    if start is not None:
                        S[:n, lo:hi] = start[:, None]
        scratch = _aligned((3, R))
        if group[0][2] >= 0:  # couplings shared per programming (settings refuse rotor otherwise)
            J = np.stack([couplings(programming) for _, _, programming in group])
        if driver is not None:
            K = np.empty((n, R), np.int32)
            rotor.start_angles(K, S, 0, R, start is None, *gens)
            rotor.anneal_rotor(S, K, H, J, seg, *index, betas, driver, *gens, scratch)
            for (first, reads, _), a in zip(group, seg[:-1]):
                rotor.spins_of(K, rotor.SPIN, out, first, a, reads)
            S[:n] = rotor.SPIN[K]  # the measured spins, where a chained read starts
        elif group[0][2] >= 0:
            kern.anneal_shared(S, H, J, seg, *index, betas, *gens, scratch)
        else:
            JR = np.zeros((E + 1, R), np.float32)
            ((first, reads, _),) = group
            for lane in range(R):
                JR[:, lane] = couplings(first + lane if lane < reads else _PAD_READ + first + lane)
            kern.anneal_per_read(S, H, JR, *index, betas, *gens, scratch)
        if driver is None:
            for (first, reads, _), a in zip(group, seg[:-1]):
                out[first : first + reads] = S[:n, a : a + reads].T
        if chained:
            start[:] = S[:n, seg[-2] + group[-1][1] - 1]
        if finish is not None:  # a group's batches are consecutive reads
            first, stop = group[0][0], group[-1][0] + group[-1][1]
            finish(first, out[first:stop])

    batches = _batches(num_reads, dataclasses.replace(s, batch_size=1) if chained else s)
    threads = 1 if chained else max(1, min(num_threads or usable_cores(), len(batches)))
    groups = _groups(batches, threads=threads, per_read=chained or s.noise_refresh == "read")
    if threads == 1:
        for group in groups:
            run(group)
    else:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            list(pool.map(run, groups))
    return out, threads
