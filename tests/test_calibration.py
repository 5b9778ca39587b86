"""The calibration targets of the synthetic day (atmexp.instances.calibration)."""

from __future__ import annotations

import json

from atmexp.instances import calibration
from atmexp.paths import project_root

STUDY = json.loads((project_root() / "data" / "paper_statistics.json").read_text())


def _counts(scale: float = 1.0) -> dict[int, dict]:
    out = {}
    for k, d in enumerate(STUDY["d_max"]):
        out[d] = {ours: STUDY[theirs][k] * scale for theirs, ours in calibration.CELLS.items()}
    out[60].update(largest_component_flights=257, largest_component_conflicts=4068)
    return out


def test_the_study_itself_meets_every_band_and_gamma_must_rise():
    baseline = {d: 0.1 for d in STUDY["d_max"]}
    checks = calibration.targets(_counts(), {d: 0.11 for d in STUDY["d_max"]}, study=STUDY, baseline=baseline)
    # 45 cells, 2 for the largest component, γ at the eight d_max >= 9 (6 has no γ target)
    assert len(checks) == 45 + 2 + 8
    assert all(t.met for t in checks)
    equal = calibration.targets(_counts(), {9: 0.1}, study=STUDY, baseline=baseline)
    assert [t.met for t in equal if t.name == "gamma"] == [False]  # equal is not a rise


def test_a_cell_off_by_more_than_25_percent_is_missed_and_24_is_not():
    counts = _counts()
    counts[36]["isolated_flights"] = 56 * 1.26
    counts[48]["isolated_flights"] = 51 * 0.76
    checks = {(t.name, t.d_max): t for t in calibration.targets(counts, {}, study=STUDY, baseline=None)}
    assert not checks[("isolated_flights", 36)].met and checks[("isolated_flights", 48)].met
    assert round(checks[("isolated_flights", 36)].relative_error, 6) == 0.26
    assert not any(name == "gamma" for name, _ in checks)  # no baseline, no γ target


def test_the_baseline_file_is_the_day_before_issue_17():
    base = calibration.baseline_gamma()
    assert base is not None and sorted(base) == STUDY["d_max"]
    assert json.loads((project_root() / calibration.BASELINE).read_text())["day_sha256"].startswith("432d403c")
