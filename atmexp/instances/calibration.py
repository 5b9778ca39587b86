"""The synthetic day's calibration targets: what ``task=dataset_stats`` and
``bench/calibrate_synthetic.py`` check a day against.

- **The 45 cells**: at each of the study's nine d_max, raw and clustered conflicts, flights in the
  conflict graph, isolated flights and components, each within ±25 % of the study's value.
- **The largest component at d_max = 60**: its flights and its conflicts, each within ±25 % of the
  study's 257 and 4,068.
- **γ**, the treewidth–size slope (:func:`atmexp.instances.stats.treewidth_slope`), above the
  baseline day's at every d_max ≥ 9. The baseline (``data/calibration_baseline.json``) is the day
  shipped before the calibration (``docs/synthetic-day.md``), whose components were thinner than
  the study's.

>>> t = Target("isolated_flights", 60, value=40, reference=45, low=33.75, high=56.25)
>>> t.met, round(t.relative_error, 3)
(True, -0.111)
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass

from atmexp.paths import project_root

TOLERANCE = 0.25
GAMMA_FROM = 9
BASELINE = "data/calibration_baseline.json"
#: the study's statistic (data/paper_statistics.json) → the day's (:class:`atmexp.instances.summary.DmaxSummary`)
CELLS: dict[str, str] = {
    "raw_point_conflicts": "raw_conflicts",
    "clustered_conflicts": "clustered_conflicts",
    "flights_in_conflict_graph": "flights_in_graph",
    "isolated_flights": "isolated_flights",
    "connected_components_excluding_isolated": "components",
}
LARGEST_AT = 60


@dataclass(frozen=True)
class Target:
    """One target: ``value`` must lie in [low, high] (γ: above ``low``, ``strict``)."""

    name: str
    d_max: int
    value: float
    reference: float
    low: float
    high: float = float("inf")
    strict: bool = False

    @property
    def met(self) -> bool:
        return (self.value > self.low if self.strict else self.value >= self.low) and self.value <= self.high

    @property
    def relative_error(self) -> float:
        return (self.value - self.reference) / self.reference

    def row(self) -> dict:
        return {
            "target": self.name,
            "d_max": self.d_max,
            "value": self.value,
            "reference": self.reference,
            "low": self.low,
            "high": self.high,
            "relative_error": self.relative_error,
            "met": self.met,
        }


def baseline_gamma(path=None) -> dict[int, float] | None:
    """γ per d_max of the baseline day, or None where the file is missing."""
    path = project_root() / BASELINE if path is None else path
    if not path.exists():
        return None
    return {int(d): float(g) for d, g in json.loads(path.read_text())["gamma"].items()}


def _band(name: str, d_max: int, value: float, reference: float) -> Target:
    return Target(name, d_max, value, reference, low=reference * (1 - TOLERANCE), high=reference * (1 + TOLERANCE))


def targets(
    counts: Mapping[int, Mapping[str, float]],
    gamma: Mapping[int, float],
    *,
    study: dict,
    baseline: Mapping[int, float] | None,
) -> list[Target]:
    """Every target for the day whose per-d_max counts (the :class:`DmaxSummary` fields by name)
    and γ are given; d_max values the day lacks are left out, as is γ without a baseline."""
    out = []
    for k, d in enumerate(study["d_max"]):
        if d not in counts:
            continue
        for theirs, ours in CELLS.items():
            out.append(_band(ours, d, counts[d][ours], study[theirs][k]))
    if LARGEST_AT in counts:
        ref = study["largest_component_d_max_60"]
        out.append(
            _band(
                "largest_component_flights", LARGEST_AT, counts[LARGEST_AT]["largest_component_flights"], ref["flights"]
            )
        )
        out.append(
            _band(
                "largest_component_conflicts",
                LARGEST_AT,
                counts[LARGEST_AT]["largest_component_conflicts"],
                ref["conflicts"],
            )
        )
    for d, g in sorted(gamma.items()):
        if baseline and d >= GAMMA_FROM and d in baseline:
            out.append(Target("gamma", d, g, baseline[d], low=baseline[d], strict=True))
    return out
