"""The ``metrics`` config group: seeded percentile-bootstrap intervals over reads for p, R99, T99."""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.errors import UserError


@dataclass
class MetricsConfig:
    """Bootstrap intervals over reads: percentile, at ``ci_level``, ``bootstrap_resamples`` resamples."""

    ci_level: float = 0.95
    bootstrap_resamples: int = 2000
    seed: int = 0


def check(cfg, root) -> None:
    if not 0.0 < cfg.ci_level < 1.0:
        raise UserError(f"metrics.ci_level={cfg.ci_level} must be in (0, 1)")
    if cfg.bootstrap_resamples < 1:
        raise UserError(f"metrics.bootstrap_resamples={cfg.bootstrap_resamples} must be >= 1")
