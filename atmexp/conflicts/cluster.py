r"""Clustering raw conflicts into conflicts, each with its (Δ_min, Δ_max).

The raw conflicts of one flight pair i < j are rows (s, t): flight i at minute s is close to
flight j at minute t. A *conflict* k is a cluster of such rows and keeps

.. math::  Δ_{min} = \min_{(s,t)∈C_k} (s - t), \qquad Δ_{max} = \max_{(s,t)∈C_k} (s - t),

so that with departure delays d_i, d_j it becomes real iff −Δ_t − Δ_max < d_i − d_j < Δ_t − Δ_min.
A cluster of one row is a *point* conflict, a longer one a *parallel* conflict.

Two rules (docs/model.md §2):

``"study"`` (default; what produced the published counts)
    Sort the rows of each pair by (s, t). Consecutive rows belong to one cluster when both s and
    t advance by at most 2 minutes; a zero or negative step counts as "at most 2".

``"strict"`` (the paper's definition)
    The paper asks of every cluster C that for any two of its rows (s, t), (s', t'), every
    s'' ∈ [s ∧ s', s ∨ s'] has some t'' ∈ [t ∧ t', t ∨ t'] with (s'', t'') ∈ C, and vice versa.
    That property does not single out one partition, so this option builds one by a
    deterministic sweep, per flight pair, over s in increasing order:

    - the rows at one s are cut into maximal runs of consecutive t (a cluster's row must be an
      interval, so a run is the unit that is assigned);
    - each run, in increasing t, joins the earliest-opened cluster of the pair that has a run at
      s − 1 and still has the property with the run added; otherwise it opens a new cluster.
      A cluster with no run at s − 1 can never grow again and is closed.

    The property is tested in O(1) per run through an exact characterisation: a set C of lattice
    points has it iff its rows s ↦ [a_s, b_s] are intervals over a contiguous range of s with a
    quasi-convex (non-increasing, then non-decreasing) and b quasi-concave, and likewise for its
    columns. For a run [lo, hi] appended at s after row [A, B] at s − 1 with column range
    [t_lo, t_hi], that reduces to: lo ≤ B + 1 and hi ≥ A − 1 (the run touches the row before);
    [lo, hi] ∩ [t_lo, t_hi] ⊆ [A, B] (existing columns extend without a gap); and lo, hi keep a
    and b quasi-convex / quasi-concave. Strict clusters need not refine the study clusters.

Both rules number the conflicts by (i, j) and then by their first row in (s, t) order.

Time: ``"study"`` is vectorised (a few hundred ms for 5M rows); ``"strict"`` loops in Python
over runs (seconds for millions of rows).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from atmexp.conflicts.detect import RawConflicts
from atmexp.errors import check_choice

# Study rule: consecutive rows stay in one cluster while both minutes advance by at most this.
_STUDY_MAX_STEP = 2


@dataclass(frozen=True, eq=False)
class Conflicts:
    """One row per conflict: flights ``i`` < ``j``, ``delta_min`` ≤ ``delta_max`` (minutes),
    ``rows`` (raw conflicts in the cluster), ``parallel`` (True when rows > 1), and the span of
    minutes ``s_min``..``s_max`` of flight i and ``t_min``..``t_max`` of flight j.
    Sorted by (i, j, first row)."""

    i: np.ndarray
    j: np.ndarray
    delta_min: np.ndarray
    delta_max: np.ndarray
    rows: np.ndarray
    parallel: np.ndarray
    s_min: np.ndarray
    s_max: np.ndarray
    t_min: np.ndarray
    t_max: np.ndarray
    max_delay: int
    rule: str = "study"

    def __post_init__(self) -> None:
        n = len(self.i)
        for name in ("j", "delta_min", "delta_max", "rows", "parallel", "s_min", "s_max", "t_min", "t_max"):
            arr = getattr(self, name)
            if len(arr) != n:
                raise ValueError(f"column {name} has {len(arr)} rows, i has {n}")
            arr.setflags(write=False)
        self.i.setflags(write=False)

    @property
    def num_conflicts(self) -> int:
        return len(self.i)

    def __len__(self) -> int:
        return len(self.i)

    @property
    def num_point(self) -> int:
        return int(np.count_nonzero(~self.parallel))

    @property
    def num_parallel(self) -> int:
        return int(np.count_nonzero(self.parallel))


def _from_labels(raw: RawConflicts, starts: np.ndarray, rule: str) -> Conflicts:
    """Conflicts from rows already grouped contiguously, cluster k = rows starts[k]..starts[k+1]."""
    delta = raw.s - raw.t
    if len(starts) == 0:
        z = np.zeros(0, dtype=np.int64)
        return Conflicts(
            z,
            z.copy(),
            z.copy(),
            z.copy(),
            z.copy(),
            np.zeros(0, dtype=bool),
            z.copy(),
            z.copy(),
            z.copy(),
            z.copy(),
            raw.max_delay,
            rule,
        )
    rows = np.diff(np.r_[starts, len(delta)])
    return Conflicts(
        i=raw.i[starts].astype(np.int64),
        j=raw.j[starts].astype(np.int64),
        delta_min=np.minimum.reduceat(delta, starts).astype(np.int64),
        delta_max=np.maximum.reduceat(delta, starts).astype(np.int64),
        rows=rows.astype(np.int64),
        parallel=rows > 1,
        s_min=np.minimum.reduceat(raw.s, starts).astype(np.int64),
        s_max=np.maximum.reduceat(raw.s, starts).astype(np.int64),
        t_min=np.minimum.reduceat(raw.t, starts).astype(np.int64),
        t_max=np.maximum.reduceat(raw.t, starts).astype(np.int64),
        max_delay=raw.max_delay,
        rule=rule,
    )


def _study_starts(raw: RawConflicts) -> np.ndarray:
    i, j, s, t = raw.i, raw.j, raw.s, raw.t
    if len(i) == 0:
        return np.zeros(0, dtype=np.int64)
    new = np.empty(len(i), dtype=bool)
    new[0] = True
    new[1:] = (
        (i[1:] != i[:-1]) | (j[1:] != j[:-1]) | (s[1:] - s[:-1] > _STUDY_MAX_STEP) | (t[1:] - t[:-1] > _STUDY_MAX_STEP)
    )
    return np.flatnonzero(new)


def _strict_labels(raw: RawConflicts) -> np.ndarray:
    """Cluster label per row under the strict sweep (labels increase with creation order)."""
    i, j, s, t = raw.i, raw.j, raw.s, raw.t
    n = len(i)
    labels = np.empty(n, dtype=np.int64)
    if n == 0:
        return labels
    new_run = np.empty(n, dtype=bool)
    new_run[0] = True
    new_run[1:] = (i[1:] != i[:-1]) | (j[1:] != j[:-1]) | (s[1:] != s[:-1]) | (t[1:] - t[:-1] != 1)
    run_start = np.flatnonzero(new_run)
    run_end = np.r_[run_start[1:], n]
    new_pair = np.r_[True, (i[run_start[1:]] != i[run_start[:-1]]) | (j[run_start[1:]] != j[run_start[:-1]])]
    r_s = s[run_start].tolist()
    r_lo = t[run_start].tolist()
    r_hi = t[run_end - 1].tolist()
    r_pair = new_pair.tolist()

    run_label = [0] * len(r_s)
    next_label = 0
    # Open clusters of the current pair: [label, last_s, A, B, col_lo, col_hi, a_rose, b_fell].
    open_: list[list] = []
    for r in range(len(r_s)):
        sr, lo, hi = r_s[r], r_lo[r], r_hi[r]
        if r_pair[r]:
            open_ = []
        elif open_:
            open_ = [c for c in open_ if c[1] >= sr - 1]
        chosen = None
        for c in open_:
            if c[1] != sr - 1:
                continue  # already holds a run at s (a cluster row is one interval)
            a_prev, b_prev = c[2], c[3]
            if lo > b_prev + 1 or hi < a_prev - 1:
                continue
            ov_lo, ov_hi = max(lo, c[4]), min(hi, c[5])
            if ov_lo <= ov_hi and (ov_lo < a_prev or ov_hi > b_prev):
                continue
            if c[6] and lo < a_prev:
                continue
            if c[7] and hi > b_prev:
                continue
            chosen = c
            break
        if chosen is None:
            chosen = [next_label, sr, lo, hi, lo, hi, False, False]
            next_label += 1
            open_.append(chosen)
        else:
            chosen[6] = chosen[6] or lo > chosen[2]
            chosen[7] = chosen[7] or hi < chosen[3]
            chosen[1], chosen[2], chosen[3] = sr, lo, hi
            chosen[4], chosen[5] = min(chosen[4], lo), max(chosen[5], hi)
        run_label[r] = chosen[0]
    labels = np.repeat(np.asarray(run_label, dtype=np.int64), run_end - run_start)
    return labels


def _cluster_study(raw: RawConflicts) -> Conflicts:
    return _from_labels(raw, _study_starts(raw), "study")


def _cluster_strict(raw: RawConflicts) -> Conflicts:
    labels = _strict_labels(raw)
    # Labels are unique per pair and increase with (i, j), so a stable sort by label groups
    # each cluster contiguously and keeps the (i, j, first row) order.
    order = np.argsort(labels, kind="stable")
    grouped = RawConflicts(
        i=raw.i[order],
        j=raw.j[order],
        s=raw.s[order],
        t=raw.t[order],
        max_delay=raw.max_delay,
        delta_t=raw.delta_t,
    )
    lab = labels[order]
    starts = np.flatnonzero(np.r_[True, lab[1:] != lab[:-1]]) if len(lab) else lab
    return _from_labels(grouped, starts, "strict")


_CLUSTERERS: dict[str, Callable[[RawConflicts], Conflicts]] = {"study": _cluster_study, "strict": _cluster_strict}
RULES: tuple[str, ...] = tuple(_CLUSTERERS)


def cluster_conflicts(raw: RawConflicts, *, rule: str = "study") -> Conflicts:
    """Cluster the raw conflicts of each flight pair under ``rule`` ("study" or "strict").

    Raises ``ValueError`` for an unknown rule.

    >>> import numpy as np
    >>> a = lambda *v: np.array(v)
    >>> raw = RawConflicts(i=a(0, 0, 0), j=a(1, 1, 1), s=a(10, 12, 20), t=a(5, 7, 21), max_delay=6)
    >>> c = cluster_conflicts(raw)
    >>> c.delta_min.tolist(), c.delta_max.tolist(), c.parallel.tolist()
    ([5, -1], [5, -1], [True, False])
    """
    check_choice("rule", rule, RULES, error=ValueError)
    return _CLUSTERERS[rule](raw)


def check_dataset(cfg, root) -> None:
    """``dataset.cluster_rule`` names a rule: the dataset group's rule that the clustering owns
    (the composing layer, :mod:`atmexp.config`, runs it with the dataset's own checks)."""
    check_choice("dataset.cluster_rule", cfg.cluster_rule, RULES)
