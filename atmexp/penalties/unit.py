"""``penalty=unit`` (the default): the configured weights, the study's λ_encoding = λ_conflict = 1."""

from __future__ import annotations

from atmexp.penalties import PENALTY_STRATEGIES


@PENALTY_STRATEGIES.register("unit")
def unit(instance, *, grid, encoding, configured, cfg, cache=None):
    return configured, {"penalty_source": "configured"}
