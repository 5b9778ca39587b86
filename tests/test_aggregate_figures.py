"""The J_F-sweep figures pick the best run per instance, and Fig. 15's fixed curve is J_F = -1
absolute only; checked on hand-made child rows whose answers are worked out below. A figure the
registry does not know stops a sweep before it starts."""

from __future__ import annotations

import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from atmexp.config import config_dir, validate
from atmexp.data.study import study_statistics
from atmexp.errors import UserError
from atmexp.plots.aggregate import FIGURES
from atmexp.plots.aggregate.annealing import fig15_t99_optimal_jf, fig16_success_vs_cmax


def _row(fp, mode, strength, p, t99, *, c_max=5.0, nf=4, nc=3, step=6):
    return {
        "status": "FINISHED",
        "instance_fingerprint": fp,
        "instance.index": "None",
        "discretization.delay_step": str(step),
        "embedding.chain_strength_mode": mode,
        "embedding.chain_strength": str(strength),
        "success_probability": p,
        "t99_us": t99,
        "c_max": c_max,
        "num_flights": float(nf),
        "num_conflicts": float(nc),
    }


# Three instances of a rank sweep: the params alone (instance.index=None) do not tell them apart.
ROWS = [
    _row("a", "relative", 0.5, 0.40, 100.0),
    _row("a", "relative", 1.0, 0.20, 300.0),
    _row("b", "relative", 0.5, 0.05, 900.0),
    _row("b", "relative", 1.0, 0.10, 500.0),
    _row("c", "relative", 0.5, 0.30, 200.0, nf=5),
    _row("c", "relative", 1.0, 0.01, 4000.0, nf=5),
    _row("a", "absolute", 1.0, 0.15, 700.0),
    _row("b", "absolute", 1.0, 0.02, 2000.0),
    _row("c", "absolute", 1.0, 0.50, 50.0, nf=5),  # the fixed J_F beats every relative one on c
    # absolute J_F = -0.5 is swept too, but it is not the study's fixed J_F = -1
    _row("a", "absolute", 0.5, 0.01, 9000.0),
    _row("b", "absolute", 0.5, 0.01, 9000.0),
]


def test_fig15_optimal_per_instance_and_fixed_is_jf_minus_one(tmp_path):
    out = fig15_t99_optimal_jf(ROWS, study=study_statistics(), options={}, fetch=None, out=tmp_path / "f.png")
    # best per instance by p over every J_F tried: a -> 100, b -> 500, c -> 50 (absolute); median 100
    assert out.metrics["t99_us_median_optimal_jf"] == pytest.approx(100.0)
    # fixed J_F = -1 absolute only: 700, 2000, 50; median 700 (with the J_F = -0.5 runs it would be 2000)
    assert out.metrics["t99_us_median_fixed_jf"] == pytest.approx(700.0)
    assert (tmp_path / "f.png").stat().st_size > 0


def test_fig16_one_point_per_instance(tmp_path):
    rows = [r for r in ROWS if r["embedding.chain_strength_mode"] == "relative"]
    rows[2]["c_max"] = rows[3]["c_max"] = 28.0  # instance b sits near the precision limit
    out = fig16_success_vs_cmax(
        rows, study=study_statistics(), options={"precision_limit": 30}, fetch=None, out=tmp_path / "g.png"
    )
    # below 15: a (best 0.40) and c (best 0.30) -> median 0.35; near the limit: b's best 0.10
    assert out.metrics["p_median_below_half_limit"] == pytest.approx(0.35)
    assert out.metrics["p_median_near_limit"] == pytest.approx(0.10)


def test_grouped_orders_numbers_and_logged_lists_numerically():
    from atmexp.metrics.aggregate import grouped

    rows = [{"k": v, "m": 1.0} for v in ["[12]", "[6]", "[9]", "x", "2.5", "[6, 12]", "60"]]
    assert [g["k"] for g in grouped(rows, by=["k"], metrics=["m"])] == [
        "2.5",
        "[6]",
        "[6, 12]",
        "[9]",
        "[12]",
        "60",
        "x",
    ]


def _experiment_figures() -> set[str]:
    return {OmegaConf.load(p).aggregate.figure for p in sorted((config_dir() / "experiment").glob("*.yaml"))}


def _allowed(message: str) -> list[str]:
    head, _, allowed = message.partition("; allowed values: ")
    assert head == "aggregate.figure='nonsense' is not allowed", message
    return allowed.split(", ")


def test_unknown_figure_fails_validation_naming_the_figures(compose_cfg):
    cfg = compose_cfg(["experiment=fig14_jf_sweep", "aggregate.figure=nonsense"])
    with pytest.raises(UserError) as err:
        validate(cfg)
    allowed = _allowed(str(err.value))
    assert allowed == list(FIGURES.names())
    assert _experiment_figures() <= set(allowed)


def test_unknown_figure_stops_the_sweep_before_any_run(cli):
    res = cli(
        "experiment=fig14_jf_sweep",
        "aggregate.figure=nonsense",
        "embedding.chain_strength=0.25,1.0",
        multirun=True,
        timeout=120,
    )
    assert res.returncode == 2, res.stderr[-2000:]
    assert "Traceback" not in res.stderr
    errors = [line for line in res.stderr.splitlines() if line.startswith("atmexp: error: ")]
    assert len(errors) == 1, res.stderr[-2000:]
    assert _experiment_figures() <= set(_allowed(errors[0].removeprefix("atmexp: error: ")))
    assert not (cli.tmp / "mlflow.db").exists() or cli.runs(experiment="fig14_jf_sweep") == []


def test_figure_names_load_without_matplotlib():
    code = (
        "import sys; from atmexp.plots.aggregate import FIGURES; FIGURES.check('fig14_jf_sweep'); "
        "sys.exit('matplotlib' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], timeout=120).returncode == 0


def _schedule_row(fp, p, *, lo=None, hi=None, t99=None, **params):
    row = {
        "status": "FINISHED",
        "instance_fingerprint": fp,
        "solver.annealing_functions": "DW_2000Q_6",
        "embedding.target": "chimera_c16",
        "embedding.chain_strength": "0.5",
        "success_probability": p,
        "success_probability_ci_low": p - 0.01 if lo is None else lo,
        "success_probability_ci_high": p + 0.01 if hi is None else hi,
        "t99_us": t99 if t99 is not None else 100.0 / p,
        "num_flights": 5.0 if fp == "a" else 9.0,
    }
    row.update({k.replace("__", "."): str(v) for k, v in params.items()})
    return row


def test_pause_sweep_compares_each_instance_with_its_own_unpaused_anneal(tmp_path):
    from atmexp.plots.aggregate.schedules import pause_sweep

    rows = []
    for s_p in (0.3, 0.5):  # t_p = 0 is one schedule, whatever s_p: a's p0 = 0.2, b's 0.05
        rows += [_schedule_row("a", 0.2, schedule__t_p=0.0, schedule__s_p=s_p)]
        rows += [_schedule_row("b", 0.05, schedule__t_p=0.0, schedule__s_p=s_p)]
    rows += [
        _schedule_row("a", 0.4, t99=25.0, schedule__t_p=10.0, schedule__s_p=0.3),  # p x2, T99 x0.05
        _schedule_row("b", 0.05, t99=4000.0, schedule__t_p=10.0, schedule__s_p=0.3),  # p x1, T99 x2
        _schedule_row("a", 0.1, t99=1000.0, schedule__t_p=10.0, schedule__s_p=0.5),  # p x0.5, T99 x2
        _schedule_row("b", 0.10, t99=6000.0, schedule__t_p=10.0, schedule__s_p=0.5),  # p x2, T99 x3
    ]
    out = pause_sweep(rows, study=study_statistics(), options={}, fetch=None, out=tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 0
    by = {(e["t_p"], e["s_p"]): e for e in out.tables["pause_table"]}
    assert by[(0.0, 0.3)]["p_vs_unpaused_median"] == pytest.approx(1.0)
    assert by[(10.0, 0.3)]["p_vs_unpaused_median"] == pytest.approx(1.5)  # median of 2 and 1
    assert by[(10.0, 0.5)]["p_vs_unpaused_median"] == pytest.approx(1.25)  # median of 0.5 and 2
    assert by[(10.0, 0.3)]["t99_vs_unpaused_median"] == pytest.approx(1.025)  # median of 0.05 and 2
    # intervals apart: a at s_p = 0.3 is above its unpaused one, a at 0.5 below, b at 0.5 above
    assert (by[(10.0, 0.3)]["improved"], by[(10.0, 0.3)]["worse"]) == (1, 0)
    assert (by[(10.0, 0.5)]["improved"], by[(10.0, 0.5)]["worse"]) == (1, 1)
    (best,) = out.tables["pause_best"]
    assert (best["best_p_s_p"], best["best_p_t_p"], best["best_p_p_vs_unpaused"]) == (0.3, 10.0, 1.5)
    assert best["best_t99_s_p"] == 0.3 and best["unpaused_p_median"] == pytest.approx(0.125)
    assert out.metrics["DW_2000Q_6_jf0.5_best_p_p_vs_unpaused"] == pytest.approx(1.5)


def test_reverse_anneal_tells_optimal_from_excited_starts(tmp_path):
    from atmexp.plots.aggregate.schedules import reverse_anneal

    rows = []
    for source, energy, p_low, p_high in (("sa", 2.0, 0.2, 1.0), ("steepest_descent", 3.0, 0.25, 0.0)):
        for s_star, p in ((0.3, p_low), (0.9, p_high)):
            row = _schedule_row("a", p, t99=50.0, schedule__initial_state=source, schedule__s_star=s_star)
            row.update(initial_state_energy=energy, reference_energy=2.0, **{"instance.index": "28"})
            rows.append(row)
    out = reverse_anneal(rows, study=study_statistics(), options={}, fetch=None, out=tmp_path / "r.png")
    assert (tmp_path / "r.png").stat().st_size > 0
    by = {e["initial_state"]: e for e in out.tables["reverse_table"]}
    assert by["sa"]["start_optimal"] and by["sa"]["initial_gap"] == 0.0
    assert not by["steepest_descent"]["start_optimal"] and by["steepest_descent"]["initial_gap"] == 1.0
    assert (by["sa"]["p_s0.3"], by["sa"]["p_s0.9"], by["sa"]["best_s_star"]) == (0.2, 1.0, 0.9)
    assert (by["steepest_descent"]["best_s_star"], by["steepest_descent"]["best_p"]) == (0.3, 0.25)
    summary = {(e["initial_state"], e["start_optimal"]): e for e in out.tables["reverse_summary"]}
    assert summary[("steepest_descent", False)]["instances"] == 1
    assert out.metrics["DW_2000Q_6_sa_optimal_start_p_s0.9"] == 1.0
