r"""SAPI's ``qp`` encoding of a structured problem and of its answer, with numpy.

The wire format, as dwave-cloud-client writes and reads it (``dwave.cloud.coders``):

Problem data ``{"format": "qp", "lin": …, "quad": …, "offset": …}``:

- ``lin``: base64 of little-endian float64, one per qubit of the solver's ``qubits`` property, in
  that order; NaN marks an inactive qubit;
- ``quad``: base64 of little-endian float64, one per coupler of the ``couplers`` property whose
  two qubits are both active, in that order;
- ``offset``: carried by the client, not used by the solver.

Answer ``{"format": "qp", …}``:

- ``active_variables``: base64 little-endian int32, the active qubits (ascending);
- ``energies``: base64 float64 per solution, the energy *without* the offset (the client adds it);
- ``num_occurrences``: base64 int32 per solution;
- ``solutions``: each solution's values on the active qubits as bits (+1 or 1 → 1, −1 or 0 → 0),
  most significant bit first, every solution padded to whole bytes;
- ``num_variables``: the solver's nominal qubit count; ``timing``: a dict of µs values.

>>> import numpy as np
>>> qubits, couplers = [0, 1, 2], [(0, 1), (1, 2)]
>>> data = {"format": "qp", "lin": _b64(np.array([0.5, np.nan, -1.0])), "quad": _b64(np.array([]))}
>>> p = decode_problem(data, qubits=qubits, couplers=couplers)
>>> p.active.tolist(), p.h.tolist(), p.u.tolist()
([0, 2], [0.5, -1.0], [])
>>> a = encode_answer(solutions=np.array([[-1, 1]]), active=p.active, energies=np.array([-1.5]),
...                   num_occurrences=np.array([7]), num_variables=3, timing={})
>>> np.frombuffer(base64.b64decode(a["solutions"]), np.uint8).tolist()  # bits 0, 1 → 0b01000000
[64]
"""

from __future__ import annotations

import base64
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

F64 = np.dtype("<f8")
I32 = np.dtype("<i4")


class ProblemDataError(ValueError):
    """Problem data that does not decode against the solver's qubits and couplers."""


@dataclass(frozen=True, eq=False)
class QuadraticProblem:
    """A decoded problem on the solver's active qubits: h on ``active``, J on couplers (u, v)."""

    active: np.ndarray
    h: np.ndarray
    u: np.ndarray
    v: np.ndarray
    j: np.ndarray
    offset: float


def _b64(values: np.ndarray, dtype: np.dtype = F64) -> str:
    return base64.b64encode(np.ascontiguousarray(values, dtype=dtype).tobytes()).decode("ascii")


def _array(text: str, dtype: np.dtype, field: str) -> np.ndarray:
    try:
        raw = base64.b64decode(text, validate=True)
    except (TypeError, ValueError) as exc:
        raise ProblemDataError(f"data.{field} is not base64 ({exc})") from None
    if len(raw) % dtype.itemsize:
        raise ProblemDataError(f"data.{field} has {len(raw)} bytes, not a multiple of {dtype.itemsize}")
    return np.frombuffer(raw, dtype=dtype)


def decode_problem(data: Mapping, *, qubits: Sequence[int], couplers: Sequence[Sequence[int]]) -> QuadraticProblem:
    """The problem ``data`` (``qp`` format) on a solver with these ``qubits`` and ``couplers``
    properties; raises :class:`ProblemDataError` naming the field that does not fit."""
    if data.get("format") != "qp":
        raise ProblemDataError(f"data.format={data.get('format')!r} is not supported; allowed values: qp")
    for field in ("lin", "quad"):
        if not isinstance(data.get(field), str):
            raise ProblemDataError(f"data.{field} is missing")
    lin = _array(data["lin"], F64, "lin")
    if len(lin) != len(qubits):
        raise ProblemDataError(f"data.lin has {len(lin)} values; this solver has {len(qubits)} qubits")
    qubits_arr = np.asarray(qubits, dtype=np.int64)
    on = ~np.isnan(lin)
    if not np.all(np.isfinite(lin[on])):
        raise ProblemDataError("data.lin has an infinite value")
    active = qubits_arr[on]
    pairs = np.asarray(couplers, dtype=np.int64).reshape(-1, 2)
    is_active = np.zeros(int(qubits_arr.max(initial=-1)) + 2, dtype=bool)
    is_active[active] = True
    live = pairs[is_active[pairs[:, 0]] & is_active[pairs[:, 1]]]
    quad = _array(data["quad"], F64, "quad")
    if len(quad) != len(live):
        raise ProblemDataError(f"data.quad has {len(quad)} values; the active qubits have {len(live)} couplers")
    if not np.all(np.isfinite(quad)):
        raise ProblemDataError("data.quad has a non-finite value")
    order = np.argsort(active, kind="stable")
    return QuadraticProblem(
        active=active[order],
        h=lin[on][order],
        u=live[:, 0],
        v=live[:, 1],
        j=quad,
        offset=float(data.get("offset") or 0.0),
    )


def encode_answer(
    *,
    solutions: np.ndarray,
    active: np.ndarray,
    energies: np.ndarray,
    num_occurrences: np.ndarray,
    num_variables: int,
    timing: Mapping[str, float],
) -> dict:
    """The ``qp`` answer of ``solutions`` (one row per solution, columns in ``active`` order, values
    ±1 or 0/1)."""
    bits = (np.asarray(solutions) > 0).astype(np.uint8).reshape(len(energies), len(active))
    return {
        "format": "qp",
        "num_variables": int(num_variables),
        "active_variables": _b64(np.asarray(active), I32),
        "energies": _b64(np.asarray(energies, dtype=float)),
        "num_occurrences": _b64(np.asarray(num_occurrences), I32),
        "solutions": base64.b64encode(np.packbits(bits, axis=1).tobytes()).decode("ascii"),
        "timing": dict(timing),
    }
