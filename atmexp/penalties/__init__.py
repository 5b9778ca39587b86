"""The ``penalty`` config group: which (λ_encoding, λ_conflict) a run uses, one module per strategy.

- ``unit``: the weights as configured (the study's choice is λ = 1);
- ``certified``: the smallest weights the encoding's sufficient bound proves valid, E* plus a
  margin (:func:`~atmexp.exact.validity.certified_weights`);
- ``from_map``: the smallest valid weights the instance's validity map found in its encoding.

A strategy is a function ``(instance, grid=, encoding=, configured=, cfg=, cache=) → (weights,
notes)`` registered in :data:`PENALTY_STRATEGIES`; ``notes`` are tags saying what decided the
weights. Adding one is one module in this package and one YAML file ``conf/penalty/<name>.yaml``.

The package sits above :mod:`atmexp.exact` (two strategies solve exactly) and below the models and
tasks that use the weights.
"""

from __future__ import annotations

from dataclasses import MISSING as MISSING_FIELD
from dataclasses import dataclass, field, fields

from atmexp.errors import UserError, check_choice
from atmexp.qubo.model import DELAY_SCALES, PenaltyWeights
from atmexp.registry import Registry

PENALTY_STRATEGIES = Registry("penalty strategy", key="penalty.strategy", packages=("atmexp.penalties",))


@dataclass
class PenaltyConfig:
    """f = λ_delay·f_delay + λ_encoding·f_encoding + λ_conflict·f_conflict (docs/model.md §4).

    ``strategy``: unit (``encoding``/``conflict`` as given) | certified (smallest weights the
    encoding's sufficient bound proves valid, plus ``margin`` of one delay step's energy) | from_map
    (smallest valid weights of the instance's validity map over ``map_lambdas`` on both axes).
    ``delay_scale``: normalized (f_delay divided by d_max, as the study's code) | minutes.
    """

    strategy: str = "unit"
    encoding: float = 1.0
    conflict: float = 1.0
    delay: float = 1.0
    delay_scale: str = "normalized"
    margin: float = 0.01
    map_lambdas: list[float] = field(default_factory=lambda: [round(0.125 * k, 3) for k in range(1, 21)])
    map_refine_steps: int = 6


def check(cfg, root) -> None:
    """Weights > 0, a known delay scale, and strictly increasing map λs."""
    check_choice("penalty.delay_scale", cfg.delay_scale, DELAY_SCALES)
    for key in ("encoding", "conflict", "delay", "margin"):
        if not cfg[key] > 0:
            raise UserError(f"penalty.{key}={cfg[key]} must be > 0")
    lams = list(cfg.map_lambdas)
    if not lams or any(v <= 0 for v in lams) or lams != sorted(set(lams)):
        raise UserError(f"penalty.map_lambdas={lams} must be positive and strictly increasing")


def resolve_weights(instance, *, grid, encoding, cfg, cache=None):
    """(weights to use, what decided them) for the strategy ``cfg.strategy``. Keys ``cfg`` lacks (a
    run recorded before they existed, replayed) take :class:`PenaltyConfig`'s defaults."""
    if not isinstance(cfg, PenaltyConfig):
        cfg = PenaltyConfig(
            **{
                f.name: getattr(cfg, f.name, f.default if f.default is not MISSING_FIELD else f.default_factory())
                for f in fields(PenaltyConfig)
            }
        )
    configured = PenaltyWeights(
        encoding=cfg.encoding, conflict=cfg.conflict, delay=cfg.delay, delay_scale=cfg.delay_scale
    )
    strategy = PENALTY_STRATEGIES.get(cfg.strategy)
    return strategy(instance, grid=grid, encoding=encoding, configured=configured, cfg=cfg, cache=cache)
