r"""The exact minimum of a QUBO, whatever its penalty weights, as weighted MaxSAT (RC2).

For f(x) = c_0 + Σ_v c_v x_v + Σ_{uv} c_{uv} x_u x_v, every product gets a Boolean y_{uv} with
only the clauses the sign of its coefficient needs (the solver pushes y the other way):

- c_{uv} > 0: x_u ∧ x_v → y_{uv}, and a soft clause ¬y_{uv} of weight c_{uv};
- c_{uv} < 0: y_{uv} → x_u, y_{uv} → x_v, and a soft clause y_{uv} of weight −c_{uv}.

A linear term c_v x_v is a soft clause ¬x_v (weight c_v) or x_v (weight −c_v, constant c_v).
Weights must be integers, so the coefficients are read as exact fractions (the models here have
small denominators: d_max and the decimal penalty weights) and scaled by their common denominator;
a coefficient that is not such a fraction raises ``ValueError`` rather than being rounded.

RC2 proves optimality (under a deadline, :mod:`atmexp.exact.rc2`). Cost grows quickly with size;
meant for up to about 60 variables.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from fractions import Fraction

import dimod
from pysat.formula import WCNF

from atmexp.exact.rc2 import TimedRC2, run_within

MAX_DENOMINATOR = 10**6


@dataclass(frozen=True, eq=False)
class QuboMinimum:
    """``status``: optimal | timeout. ``sample`` is a minimiser when optimal."""

    status: str
    energy: float | None
    sample: dict | None
    lower_bound: float
    time_s: float


def _exact(c: float) -> Fraction:
    frac = Fraction(c).limit_denominator(MAX_DENOMINATOR)
    if abs(float(frac) - c) > 1e-12 * max(1.0, abs(c)):
        raise ValueError(f"coefficient {c!r} is not a fraction with denominator <= {MAX_DENOMINATOR}")
    return frac


def qubo_wcnf(bqm: dimod.BinaryQuadraticModel) -> tuple[WCNF, dict, Fraction, int]:
    """(formula, variable → literal id, constant, scale): energy = constant + cost / scale."""
    if bqm.vartype is not dimod.BINARY:
        bqm = bqm.binary
    lin = {v: _exact(c) for v, c in bqm.linear.items()}
    quad = {uv: _exact(c) for uv, c in bqm.quadratic.items()}
    scale = math.lcm(*(f.denominator for f in [*lin.values(), *quad.values()] if f), 1)
    ids = {v: k + 1 for k, v in enumerate(bqm.variables)}
    wcnf = WCNF()
    top = len(ids)
    constant = _exact(bqm.offset)
    for v, c in lin.items():
        w = int(c * scale)
        if w > 0:
            wcnf.append([-ids[v]], weight=w)
        elif w < 0:
            wcnf.append([ids[v]], weight=-w)
            constant += c
    for (u, v), c in quad.items():
        w = int(c * scale)
        if w == 0:
            continue
        top += 1
        y = top
        if w > 0:
            wcnf.append([-ids[u], -ids[v], y])
            wcnf.append([-y], weight=w)
        else:
            wcnf.append([-y, ids[u]])
            wcnf.append([-y, ids[v]])
            wcnf.append([y], weight=-w)
            constant += c
    return wcnf, ids, constant, scale


def qubo_minimum(bqm: dimod.BinaryQuadraticModel, *, timeout_s: float | None = None) -> QuboMinimum:
    """min_x f(x), proven by RC2; ``timeout`` carries the lower bound reached so far."""
    t0 = time.perf_counter()
    wcnf, ids, constant, scale = qubo_wcnf(bqm)
    with TimedRC2(wcnf) as rc2:
        model = run_within(rc2, timeout_s)
        cost = rc2.cost
    elapsed = time.perf_counter() - t0
    bound = float(constant + Fraction(cost, scale))
    if model is None:
        return QuboMinimum("timeout", None, None, bound, elapsed)
    true = {lit for lit in model if lit > 0}
    sample = {v: int(k in true) for v, k in ids.items()}
    binary = bqm if bqm.vartype is dimod.BINARY else bqm.binary
    return QuboMinimum("optimal", float(binary.energy(sample)), sample, bound, elapsed)
