"""``penalty=certified``: the smallest weights the encoding's sufficient bound proves valid, E* plus
``margin`` of one delay step's energy (:func:`atmexp.exact.validity.certified_weights`); the
configured λ_encoding and λ_conflict are ignored. When the grid has no conflict-free assignment
(or the delay optimum timed out) there is nothing to certify: the run keeps the configured weights,
says so in ``penalty_source``, and its reference is not certified (a sweep over instances goes on)."""

from __future__ import annotations

import logging

from atmexp.penalties import PENALTY_STRATEGIES

log = logging.getLogger(__name__)


@PENALTY_STRATEGIES.register("certified")
def certified(instance, *, grid, encoding, configured, cfg, cache=None):
    # imported on use: validating a config loads every strategy module, and needs no exact solver
    from atmexp.exact.validity import certified_weights

    cw = certified_weights(
        instance,
        grid=grid,
        encoding=encoding,
        delay_weight=configured.delay,
        delay_scale=configured.delay_scale,
        margin=cfg.margin,
    )
    if cw.weights is None:
        why = cw.status if cw.status.startswith("no bound") else f"delay optimum {cw.status}: nothing to certify"
        log.warning("penalty=certified: %s; the configured weights are used", why)
        return configured, {"penalty_source": f"configured ({why})"}
    return cw.weights, {
        "penalty_source": f"sufficient bound ({encoding.name}) E*={cw.optimum_energy:.6g} + margin {cfg.margin}"
    }
