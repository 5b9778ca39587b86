"""The study's HDF5 instance files: export and import (docs/model.md §3).

Current layout, group ``Instance``:

=================  ===========  ==================================================
dataset            shape        content
=================  ===========  ==================================================
``flights``        (N_f,)       global flight indices
``conflicts``      (N_c, 2)     flight pairs (i, j)
``timeLimits``     (N_c, 2)     (Δ_min, Δ_max) of each conflict, minutes
``delays``         (N_d + 1,)   the delay values 0, Δ_d, …, d_max
=================  ===========  ==================================================

with attributes ``Number of flights`` and ``Number of conflicts`` (all integers). atmexp also
writes an attribute ``name``, which readers of the study's layout ignore.

Older layout, group ``atm-instance``: the same datasets, except that each ``timeLimits`` row is
the pair of arrival times (t_i, t_j) of one point conflict, so Δ_min = Δ_max = t_i − t_j.

On import a conflict listed as (i, j) with i > j is turned round to (j, i) with
(Δ_min, Δ_max) → (−Δ_max, −Δ_min), the same constraint on d_i − d_j seen from the other side.
Any problem (missing file, not HDF5, missing group or dataset, wrong shape, non-integer values,
unknown flights, Δ_min > Δ_max, attributes that disagree) raises one :class:`UserError` naming
the file and the dataset.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np

from atmexp.atomic import atomic_path
from atmexp.errors import UserError
from atmexp.instances.instance import Instance

GROUP = "Instance"
OLD_GROUP = "atm-instance"


def write_instance_hdf5(instance: Instance, path: str | Path, *, delays: Sequence[int]) -> Path:
    """Write ``instance`` in the study's current layout; atomic, no timestamps (equal bytes
    for equal instances). Raises ``ValueError`` for non-integer or decreasing delays."""
    path = Path(path)
    d = np.asarray(list(delays))
    if d.ndim != 1 or (d.size and not np.all(np.equal(np.mod(d, 1), 0))):
        raise ValueError(f"delays must be a 1-D sequence of integers, got {list(delays)!r}")
    d = d.astype(np.int64)
    if np.any(np.diff(d) <= 0):
        raise ValueError(f"delays must be strictly increasing, got {d.tolist()}")
    flights = np.asarray(instance.flights, dtype=np.int64).reshape(-1)
    conflicts = np.asarray(instance.conflicts, dtype=np.int64).reshape(-1, 2)
    limits = np.asarray(instance.time_limits, dtype=np.int64).reshape(-1, 2)
    with atomic_path(path, what="instance file") as tmp:
        with h5py.File(tmp, "w", track_order=True) as fh:
            g = fh.create_group(GROUP, track_order=True)
            for name, arr in (("flights", flights), ("conflicts", conflicts), ("timeLimits", limits), ("delays", d)):
                g.create_dataset(name, data=arr, track_times=False)
            g.attrs["Number of flights"] = np.int64(len(flights))
            g.attrs["Number of conflicts"] = np.int64(len(conflicts))
            if instance.name:
                g.attrs["name"] = instance.name
    return path


def _int_array(g: h5py.Group, name: str, ndim: int, where: str) -> np.ndarray:
    if name not in g:
        raise UserError(f"{where}: missing dataset '{g.name}/{name}'")
    obj = g[name]
    if not isinstance(obj, h5py.Dataset):
        raise UserError(f"{where}: '{g.name}/{name}' is not a dataset")
    arr = obj[()]
    arr = np.asarray(arr)
    if ndim == 1 and arr.ndim == 0:
        arr = arr.reshape(1)
    if ndim == 2 and arr.size == 0:
        arr = arr.reshape(0, 2)
    if arr.ndim != ndim or (ndim == 2 and arr.shape[1] != 2):
        want = "(N,)" if ndim == 1 else "(N, 2)"
        raise UserError(f"{where}: dataset '{g.name}/{name}' has shape {arr.shape}, expected {want}")
    if arr.dtype.kind in "iu":
        return arr.astype(np.int64)
    if arr.dtype.kind == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)):
        return arr.astype(np.int64)
    raise UserError(f"{where}: dataset '{g.name}/{name}' must hold integers (dtype {arr.dtype})")


def _check_attr(g: h5py.Group, attr: str, value: int, where: str) -> None:
    if attr in g.attrs and int(np.asarray(g.attrs[attr]).reshape(-1)[0]) != value:
        raise UserError(
            f"{where}: attribute '{g.name}' '{attr}' is {int(np.asarray(g.attrs[attr]).reshape(-1)[0])}, "
            f"but the datasets hold {value}"
        )


def read_instance_hdf5(path: str | Path) -> tuple[Instance, tuple[int, ...] | None]:
    """Read an instance in either layout; returns it with its delays (None when absent)."""
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise UserError(f"{where}: cannot read instance file (no such file)")
    try:
        fh = h5py.File(path, "r")
    except OSError as exc:
        raise UserError(f"{where}: not an HDF5 file ({exc})") from None
    with fh:
        if GROUP in fh:
            g, old = fh[GROUP], False
        elif OLD_GROUP in fh:
            g, old = fh[OLD_GROUP], True
        else:
            raise UserError(f"{where}: no group '{GROUP}' (or older '{OLD_GROUP}'); found {sorted(fh.keys())}")
        if not isinstance(g, h5py.Group):
            raise UserError(f"{where}: '{g.name}' is not a group")
        flights = _int_array(g, "flights", 1, where)
        conflicts = _int_array(g, "conflicts", 2, where)
        limits = _int_array(g, "timeLimits", 2, where)
        delays = tuple(_int_array(g, "delays", 1, where).tolist()) if "delays" in g else None
        if len(limits) != len(conflicts):
            raise UserError(
                f"{where}: dataset '{g.name}/timeLimits' has {len(limits)} rows, "
                f"'{g.name}/conflicts' has {len(conflicts)}"
            )
        _check_attr(g, "Number of flights", len(flights), where)
        _check_attr(g, "Number of conflicts", len(conflicts), where)
        name = g.attrs.get("name", path.name.split(".")[0])
        name = name.decode() if isinstance(name, bytes) else str(name)
        gname = g.name

    if old:
        lo = hi = limits[:, 0] - limits[:, 1]
    else:
        lo, hi = limits[:, 0], limits[:, 1]
    i, j = conflicts[:, 0], conflicts[:, 1]
    if np.any(i == j):
        raise UserError(f"{where}: dataset '{gname}/conflicts' pairs a flight with itself")
    swap = i > j
    i, j = np.where(swap, j, i), np.where(swap, i, j)
    lo, hi = np.where(swap, -hi, lo), np.where(swap, -lo, hi)
    if np.any(lo > hi):
        k = int(np.flatnonzero(lo > hi)[0])
        raise UserError(f"{where}: dataset '{gname}/timeLimits' row {k} has Δ_min > Δ_max")
    known = set(flights.tolist())
    unknown = sorted((set(i.tolist()) | set(j.tolist())) - known)
    if unknown:
        raise UserError(f"{where}: dataset '{gname}/conflicts' names flights not in 'flights': {unknown[:5]}")
    if len(known) != len(flights):
        raise UserError(f"{where}: dataset '{gname}/flights' repeats a flight")
    inst = Instance(
        flights=tuple(sorted(flights.tolist())),
        conflicts=tuple(zip(i.tolist(), j.tolist())),
        time_limits=tuple(zip(lo.tolist(), hi.tolist())),
        name=name,
        source=where,
    )
    return inst, delays
