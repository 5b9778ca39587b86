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
