"""The delay grid d_i ∈ {0, Δ_d, …, d_max}, and the ``discretization`` config group that sets it.

A flight's delay is written as its index a ∈ {0, …, N_d} on the grid, d = Δ_d·a, N_d = d_max/Δ_d.
A conflict's forbidden band B_k = [lo, hi] of differences d_i − d_j becomes, for each index l of
flight i, the band of indices of flight j that it forbids:

.. math::  \\{m : lo \\le Δ_d (l - m) \\le hi\\} = [\\lceil (Δ_d l - hi)/Δ_d \\rceil,\\ \\lfloor (Δ_d l - lo)/Δ_d \\rfloor] ∩ [0, N_d].

>>> grid = DelayGrid(delay_step=3, max_delay=9)
>>> grid.num_steps, grid.values
(3, (0, 3, 6, 9))
>>> grid.forbidden_band(1, -2, 2)  # d_i = 3: d_j with |3 − d_j| ≤ 2 is only d_j = 3
(1, 1)
>>> grid.forbidden_band(0, -7, 0)  # d_i = 0: d_j ∈ [0, 7], so indices 0..2
(0, 2)
>>> grid.forbidden_band(0, 1, 2) is None  # d_i − d_j ∈ [1, 2] needs d_j < 0
True
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.errors import UserError


@dataclass(frozen=True)
class DelayGrid:
    """d_i ∈ {0, Δ_d, …, d_max}; N_d = d_max / Δ_d."""

    delay_step: int
    max_delay: int

    def __post_init__(self) -> None:
        if self.delay_step < 1 or self.max_delay < 1 or self.max_delay % self.delay_step:
            raise ValueError(f"delay_step={self.delay_step} must divide max_delay={self.max_delay}")

    @property
    def num_steps(self) -> int:
        """N_d."""
        return self.max_delay // self.delay_step

    @property
    def values(self) -> tuple[int, ...]:
        return tuple(range(0, self.max_delay + 1, self.delay_step))

    def forbidden_band(self, l: int, lo: int, hi: int) -> tuple[int, int] | None:
        """The indices m of the other flight with Δ_d (l − m) ∈ [lo, hi], as an interval, or None."""
        step = self.delay_step
        first = max(0, -((hi - step * l) // step))  # ceil((step·l − hi)/step)
        last = min(self.num_steps, (step * l - lo) // step)
        return (first, last) if first <= last else None

    def forbidden_pairs(self, lo: int, hi: int) -> list[tuple[int, int]]:
        """All (l, m) with Δ_d (l − m) ∈ [lo, hi], l-major."""
        pairs = []
        for l in range(self.num_steps + 1):
            band = self.forbidden_band(l, lo, hi)
            if band is not None:
                pairs.extend((l, m) for m in range(band[0], band[1] + 1))
        return pairs


@dataclass
class DiscretizationConfig:
    """Departure delays d_i ∈ {0, Δ_d, …, d_max}: ``delay_step`` = Δ_d, ``max_delay`` = d_max."""

    delay_step: int = 6
    max_delay: int = 18


def check(cfg, root) -> None:
    """``delay_step`` ≥ 1 divides ``max_delay`` ≥ 1."""
    if cfg.delay_step < 1:
        raise UserError(f"discretization.delay_step={cfg.delay_step} must be >= 1")
    if cfg.max_delay < 1:
        raise UserError(f"discretization.max_delay={cfg.max_delay} must be >= 1")
    if cfg.max_delay % cfg.delay_step:
        divisors = [d for d in range(1, cfg.max_delay + 1) if cfg.max_delay % d == 0]
        raise UserError(
            f"discretization.delay_step={cfg.delay_step} must divide discretization.max_delay="
            f"{cfg.max_delay}; allowed delay_step values: {', '.join(map(str, divisors))}"
        )
