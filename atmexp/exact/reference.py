r"""The pipeline's reference energy, and whether the penalty weights are certified valid.

The reference energy is the QUBO energy of an optimal delay assignment. It is the exact QUBO
minimum when the penalty weights are *valid*. Each encoding proves a sufficient test (used here to
*certify*, :meth:`~atmexp.qubo.encodings.Encoding.certifies`). In one-hot and binary every
assignment that breaks a constraint has f_encoding ≥ 1 or f_conflict ≥ 1 (integers, and no part is
negative), so its energy is at least min(λ_encoding, λ_conflict); hence, if

.. math::  λ_{encoding} > E^* \quad\text{and}\quad λ_{conflict} > E^*, \qquad E^* = λ_{delay} f_{delay}(d^*)

the minimum is feasible and equals E^*. Domain wall, whose broken walls can lower f_conflict, weights
its encoding penalty per flight and also needs λ_encoding ≥ λ_conflict
(:mod:`atmexp.qubo.encodings.domain_wall`). Otherwise, :func:`resolve_reference` computes the exact
QUBO minimum (weighted MaxSAT, :mod:`atmexp.exact.qubo_maxsat`) when the model is small enough and
uses that as the reference (label ``exact_qubo``, with ``penalty_valid`` saying whether the minimum
is a valid assignment). Beyond that size the run is recorded as ``uncertified`` and success is not
claimed against a guess; the weights are never silently assumed valid.
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.exact.delay_maxsat import DelaySolution
from atmexp.qubo.model import Qubo


@dataclass(frozen=True)
class Reference:
    """``status`` mirrors the delay solve; ``energy`` is the exact QUBO minimum, or None when it
    is not known (then success is not measured). ``label``: certified | exact_qubo | uncertified.
    ``penalty_valid``: true | false | unknown."""

    status: str
    energy: float | None
    total_delay: int | None
    delays: dict[int, int] | None
    certified: bool
    solution: DelaySolution
    label: str = "uncertified"
    penalty_valid: str = "unknown"


def certify(qubo: Qubo, optimum_energy: float) -> bool:
    """The encoding's sufficient validity test (module docstring)."""
    return qubo.certifies(optimum_energy)


def reference_from_delays(qubo: Qubo, solution: DelaySolution) -> Reference:
    """The reference for ``qubo`` given the exact delay optimum ``solution``."""
    if solution.status != "optimal":
        return Reference(solution.status, None, None, None, False, solution)
    energy = float(qubo.bqm.energy(qubo.assignment(solution.delays)))
    ok = certify(qubo, energy)
    return Reference(
        "optimal",
        energy,
        solution.total_delay,
        solution.delays,
        ok,
        solution,
        label="certified" if ok else "uncertified",
        penalty_valid="true" if ok else "unknown",
    )


def resolve_reference(
    qubo: Qubo, solution: DelaySolution, *, max_qubo_variables: int, timeout_s: float | None = None, cache=None
) -> Reference:
    """The reference energy the pipeline measures success against (see the module docstring)."""
    ref = reference_from_delays(qubo, solution)
    if ref.certified or qubo.num_logical_qubits > max_qubo_variables:
        return ref
    from dataclasses import replace

    from atmexp.exact.qubo_maxsat import qubo_minimum

    key = {"qubo": qubo.fingerprint, "timeout_s": timeout_s}
    compute = lambda: qubo_minimum(qubo.bqm, timeout_s=timeout_s)  # noqa: E731
    minimum = cache.get_or_compute("qubo_minimum", key, compute)[0] if cache is not None else compute()
    if minimum.status != "optimal":
        return ref
    if ref.energy is None:
        valid = "false"  # no feasible assignment exists, so no minimum can be one
    else:
        # Valid when no constraint-breaking assignment is below the feasible optimum E*.
        valid = "true" if minimum.energy >= ref.energy - 1e-9 * max(1.0, abs(ref.energy)) else "false"
    return replace(ref, energy=minimum.energy, label="exact_qubo", penalty_valid=valid)
