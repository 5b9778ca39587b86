"""Experiment configs compose and validate; a shrunk experiment leaves its aggregate and figure on
the parent run; task=report renders them into one self-contained page."""

from __future__ import annotations

import csv
import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from atmexp.config import config_dir, register_configs, register_resolvers, validate
from atmexp.plots.aggregate import FIGURES

EXPERIMENTS = sorted(p.stem for p in (config_dir() / "experiment").glob("*.yaml"))
STUDY = [
    "fig02_components",
    "fig03_size_histograms",
    "fig04_degree",
    "fig05_degree_exponent",
    "fig06_treewidth",
    "fig07_treewidth_slope",
    "fig08_discretization",
    "fig09_10_exact_vs_icm",
    "fig11_validity_map",
    "fig12_physical_vs_logical",
    "fig13_t99",
    "fig14_jf_sweep",
    "fig15_t99_optimal_jf",
    "fig16_success_vs_cmax",
    "table1_dw2x",
    "table2_dw2000q",
]


APPENDIX = ["encodings_compare", "models_compare"]  # beyond the study's figures: its appendix
BEYOND = ["tts_compare", "tune_chain_strength"]  # the study's questions asked of more solvers, or searched
SCHEDULES = ["pause_sweep", "reverse_anneal"]  # anneal schedules on the emulated devices


def test_one_experiment_per_study_result():
    assert EXPERIMENTS == sorted(STUDY + APPENDIX + BEYOND + SCHEDULES)


@pytest.mark.parametrize("name", SCHEDULES)
def test_schedule_experiments_pair_each_target_with_its_devices_functions(name):
    """The swept hardware target picks the emulator's A(s), B(s): C16 the 2000Q's, P16 Advantage's."""
    register_configs()
    register_resolvers()
    seen = {}
    for target in ("chimera_c16", "pegasus_p16"):
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            cfg = compose(config_name="config", overrides=[f"experiment={name}", f"embedding.target={target}"])
        GlobalHydra.instance().clear()
        validate(cfg)
        seen[target] = cfg.solver.annealing_functions
    assert seen == {"chimera_c16": "DW_2000Q_6", "pegasus_p16": "Advantage_system4.1"}


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_composes_declares_a_sweep_and_a_figure(name):
    register_configs()
    register_resolvers()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"experiment={name}"], return_hydra_config=True)
    GlobalHydra.instance().clear()
    validate(cfg)
    assert cfg.tracking.experiment == name
    assert cfg.hydra.sweeper.params, "an experiment declares its sweep"
    assert cfg.aggregate.figure in FIGURES
    assert cfg.hydra.launcher._target_.endswith("JoblibLauncher")
    # one launcher file holds every experiment's joblib settings (conf/hydra/launcher/atmexp_joblib.yaml)
    assert cfg.hydra.runtime.choices["hydra/launcher"] == "atmexp_joblib" and cfg.hydra.launcher.n_jobs == 2
    assert "\n  launcher:" not in (config_dir() / "experiment" / f"{name}.yaml").read_text()  # no own settings
    assert (config_dir() / "experiment" / f"{name}.yaml").read_text().startswith("# @package _global_")


def test_rank_sweeps_fit_the_shipped_day():
    """Every instance.rank=range(a,b) sweep names components that exist on the shipped day."""
    from atmexp.conflicts.dataset import dataset_conflicts
    from atmexp.instances.graph import components

    register_configs()
    register_resolvers()
    pools = {}
    for name in EXPERIMENTS:
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
            cfg = compose(config_name="config", overrides=[f"experiment={name}"], return_hydra_config=True)
        GlobalHydra.instance().clear()
        sweep = str(cfg.hydra.sweeper.params.get("instance.rank", ""))
        if not sweep:
            continue
        hi = int(re.fullmatch(r"range\((\d+),(\d+)\)", sweep).group(2))
        inst = cfg.instance
        if inst.max_delay not in pools:
            num_flights, conflicts = dataset_conflicts(cfg.dataset, inst.max_delay)
            pools[inst.max_delay] = components(conflicts, num_flights=num_flights)
        matching = [
            c
            for c in pools[inst.max_delay]
            if not c.trivial
            and (inst.max_flights is None or c.num_flights <= inst.max_flights)
            and (inst.max_conflicts is None or c.num_conflicts <= inst.max_conflicts)
        ]
        assert hi == len(matching), f"{name}: rank range ends at {hi}, the day has {len(matching)} matching"
    assert pools, "some experiment sweeps over instance.rank"


@pytest.fixture(scope="module")
def shrunk_report(module_cli):
    """A shrunk fig14 sweep and the report of it (fig13 left unrun): (cli, report path)."""
    cli = module_cli
    # the older spelling, +experiment=NAME: the CLI still accepts it (atmexp.cli.experiment_as_group)
    res = cli(
        "+experiment=fig14_jf_sweep",
        "embedding.chain_strength=0.25,1.0",
        "embedding.seed=0",
        "solver.num_reads=500",
        "metrics.bootstrap_resamples=100",
        multirun=True,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    out = cli.tmp / "report.html"
    res = cli("task=report", "task.experiments=[fig14_jf_sweep,fig13_t99]", f"task.output={out}")
    assert res.returncode == 0, res.stderr[-2000:]
    return cli, out


def test_shrunk_experiment_aggregates_on_parent_and_report_renders(shrunk_report):
    cli, out = shrunk_report
    client = cli.client()
    exp = client.get_experiment_by_name("fig14_jf_sweep")
    runs = client.search_runs([exp.experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert len(kids) == 2
    names = {a.path for a in client.list_artifacts(parent.info.run_id)}
    assert {"summary.csv", "aggregate.csv", "figures"} <= names
    assert "figures/fig14_jf_sweep.png" in {a.path for a in client.list_artifacts(parent.info.run_id, "figures")}
    best = max(k.data.metrics["success_probability"] for k in kids)
    assert parent.data.metrics["p_at_jf_opt"] == pytest.approx(best)

    page = out.read_text()
    assert page.startswith("<!doctype html>") and page.rstrip().endswith("</html>")
    assert len(re.findall(r"src='data:image/png;base64,", page)) >= 1  # images inline, nothing external
    assert "atmexp -m experiment=fig14_jf_sweep" in page and "Not run yet" in page  # fig13 was not run
    assert not re.search(r"(src|href)=['\"]https?://", page)


BROWSER = next((b for b in ("chromium-headless-shell", "chromium", "google-chrome") if shutil.which(b)), None)


@pytest.mark.skipif(BROWSER is None, reason="no headless Chromium on PATH (apt install chromium-headless-shell)")
def test_report_renders_in_headless_browser(shrunk_report, tmp_path):
    """The page as a browser parses it: one section per experiment, every inline image kept."""
    _, out = shrunk_report
    flags = ["--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run(
        [BROWSER, *flags, "--dump-dom", out.as_uri()], capture_output=True, text=True, timeout=120, check=True
    ).stdout
    assert len(re.findall(r"<h2", dom)) == 2
    assert len(re.findall(r"<img[^>]+src=\"data:image/png;base64,", dom)) == out.read_text().count(
        "src='data:image/png"
    )
    shot = tmp_path / "report.png"
    subprocess.run(
        [BROWSER, *flags, "--window-size=1200,2000", f"--screenshot={shot}", out.as_uri()],
        capture_output=True,
        timeout=120,
        check=True,
        cwd=tmp_path,
    )
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 20_000


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_shrunk_encodings_compare_leaves_table_and_figure(module_cli):
    """Two instances, one Δ_d, the three encodings: every child logs its sizes on the three targets,
    the parent the per-encoding table, the grouped aggregate and the figure."""
    cli = module_cli
    res = cli(
        "experiment=encodings_compare",
        "instance.rank=18,19",
        "discretization.delay_step=9",
        "solver.num_reads=300",
        "embedding.tries=1",
        "metrics.bootstrap_resamples=50",
        multirun=True,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    client = cli.client()
    exp = client.get_experiment_by_name("encodings_compare")
    runs = client.search_runs([exp.experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert len(kids) == 6 and all(k.info.status == "FINISHED" for k in kids)
    assert {k.data.tags["encoding"] for k in kids} == {"one_hot", "domain_wall", "binary"}
    for k in kids:
        for target in ("chimera_c16", "pegasus_p16", "zephyr_z15"):
            assert f"physical_qubits_{target}" in k.data.metrics and f"c_max_{target}" in k.data.metrics
        assert k.data.metrics["physical_qubits_chimera_c16"] == k.data.metrics["physical_qubits"]
    names = {a.path for a in client.list_artifacts(parent.info.run_id)}
    assert {"summary.csv", "aggregate.csv", "encodings_table.csv", "figures"} <= names
    assert "figures/encodings_compare.png" in {a.path for a in client.list_artifacts(parent.info.run_id, "figures")}
    table = list(
        csv.DictReader(
            io.StringIO(
                Path(client.download_artifacts(parent.info.run_id, "encodings_table.csv", str(cli.tmp))).read_text()
            )
        )
    )
    assert [row["encoding"] for row in table] == ["one_hot", "binary", "domain_wall"]  # the baseline first
    by = {row["encoding"]: row for row in table}
    logical = {e: sorted(k.data.metrics["logical_qubits"] for k in kids if k.data.tags["encoding"] == e) for e in by}
    assert float(by["domain_wall"]["logical_qubits_median"]) == pytest.approx(np.median(logical["domain_wall"]))
    assert "one_hot_dd9_logical_qubits_median" in parent.data.metrics


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_shrunk_models_compare_leaves_table_and_figure(module_cli):
    """Two 2-flight components, every model: the children log the model and its optimum, the parent
    the per-model table (baseline first, counts of feasible instances), the aggregate and the figure."""
    from atmexp.models import MODELS

    cli = module_cli
    res = cli(
        "experiment=models_compare",
        "instance.rank=0,1",
        "solver.num_reads=300",
        "embedding.tries=1",
        "embedding.timeout_s=5",
        "metrics.bootstrap_resamples=50",
        multirun=True,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    client = cli.client()
    exp = client.get_experiment_by_name("models_compare")
    runs = client.search_runs([exp.experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert len(kids) == 2 * len(MODELS.names()) and all(k.info.status == "FINISHED" for k in kids)
    assert {k.data.tags["model"] for k in kids} == set(MODELS.names())
    names = {a.path for a in client.list_artifacts(parent.info.run_id)}
    assert {"summary.csv", "aggregate.csv", "models_table.csv", "figures"} <= names
    assert "figures/models_compare.png" in {a.path for a in client.list_artifacts(parent.info.run_id, "figures")}
    table = list(
        csv.DictReader(
            io.StringIO(
                Path(client.download_artifacts(parent.info.run_id, "models_table.csv", str(cli.tmp))).read_text()
            )
        )
    )
    assert table[0]["model"] == "departure_delay" and len(table) == len(MODELS.names())
    for row in table:
        mine = [k for k in kids if k.data.tags["model"] == row["model"]]
        assert int(row["feasible"]) == sum(np.isfinite(k.data.metrics.get("optimal_total_delay", np.nan)) for k in mine)


@pytest.mark.slow  # 35 s: the fast suite keeps within its 10 minutes (make test-all runs it)
def test_shrunk_tts_compare_leaves_table_and_figure(module_cli):
    """Three components, every solver: each child's TTS99 in sweeps is R99 times its sweeps per read
    (tabu does not sweep: NaN), its wall-clock TTS99 lies in its interval, and the parent holds the
    per-series table and the figure."""
    from atmexp.solvers.emulator import QpuEmulatorSampler

    cli = module_cli
    res = cli(
        "experiment=tts_compare",
        "instance.rank=0,8,16",
        "discretization.delay_step=9",
        "solver.num_reads=200",
        "embedding.tries=1",
        "embedding.timeout_s=5",
        "metrics.bootstrap_resamples=50",
        multirun=True,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    client = cli.client()
    exp = client.get_experiment_by_name("tts_compare")
    runs = client.search_runs([exp.experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert len(kids) == 12 and all(k.info.status == "FINISHED" for k in kids)
    sweeps = {"qpu_emulator": QpuEmulatorSampler(nx.path_graph(2)).num_sweeps(20.0), "sa": 1000, "pt_icm": 100 * 2 * 16}
    for k in kids:
        m, name = k.data.metrics, k.data.params["solver.name"]
        if name == "tabu":
            assert np.isnan(m["tts99_sweeps"]) and np.isnan(m["sweeps_per_read"])
        else:
            assert m["sweeps_per_read"] == sweeps[name]
            assert m["tts99_sweeps"] == pytest.approx(m["r99"] * sweeps[name])
        assert m["tts99_wall_s_ci_low"] <= m["tts99_wall_s"] <= m["tts99_wall_s_ci_high"]
    names = {a.path for a in client.list_artifacts(parent.info.run_id)}
    assert {"aggregate.csv", "tts_table.csv", "figures"} <= names
    assert "figures/tts_compare.png" in {a.path for a in client.list_artifacts(parent.info.run_id, "figures")}
    table = list(
        csv.DictReader(
            io.StringIO(Path(client.download_artifacts(parent.info.run_id, "tts_table.csv", str(cli.tmp))).read_text())
        )
    )
    assert {r["series"] for r in table if r["unit"] == "s"} == {
        "emulator, anneal basis",
        "emulator, wall clock",
        "sa",
        "tabu",
        "pt_icm",
    }
    assert all(int(r["runs"]) == 3 for r in table)


def _parent_and_table(cli, experiment: str, table: str):
    client = cli.client()
    exp = client.get_experiment_by_name(experiment)
    runs = client.search_runs([exp.experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get("atmexp.role") == "sweep"]
    kids = [r for r in runs if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    names = {a.path for a in client.list_artifacts(parent.info.run_id)}
    assert {"summary.csv", "aggregate.csv", f"{table}.csv", "figures"} <= names
    figures = {a.path for a in client.list_artifacts(parent.info.run_id, "figures")}
    assert f"figures/{experiment}.png" in figures
    path = client.download_artifacts(parent.info.run_id, f"{table}.csv", str(cli.tmp))
    return parent, kids, list(csv.DictReader(io.StringIO(Path(path).read_text())))


def test_shrunk_pause_sweep_leaves_table_and_figure(module_cli):
    """Fig. 14's instance on both devices, the unpaused anneal (t_p = 0) and one pause at two s_p:
    the children carry the device's functions and the schedule, the parent the per-point table
    (the unpaused rows at ratio 1) and the figure."""
    cli = module_cli
    res = cli(
        "experiment=pause_sweep",
        "instance.index=28",
        "embedding.chain_strength=0.5",
        "schedule.t_p=0,10",
        "schedule.s_p=0.3,0.5",
        "solver.num_reads=300",
        "metrics.bootstrap_resamples=50",
        multirun=True,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    parent, kids, table = _parent_and_table(cli, "pause_sweep", "pause_table")
    assert len(kids) == 8 and all(k.info.status == "FINISHED" for k in kids)
    assert {(k.data.params["embedding.target"], k.data.params["solver.annealing_functions"]) for k in kids} == {
        ("chimera_c16", "DW_2000Q_6"),
        ("pegasus_p16", "Advantage_system4.1"),
    }
    for k in kids:
        assert k.data.tags["schedule"] == "pause"
        t_p = float(k.data.params["schedule.t_p"])
        assert k.data.metrics["schedule_duration_us"] == pytest.approx(20.0 + t_p)
        # t_p = 0: the linear anneal, given explicitly (3 collinear points), so through A(s), B(s)
        assert len(json.loads(k.data.params["schedule_points"])) == (3 if t_p == 0 else 4)
    assert len(table) == 8
    for row in table:
        if float(row["t_p"]) == 0:
            assert float(row["p_vs_unpaused_median"]) == pytest.approx(1.0)
    assert any(name.endswith("_best_p_p_vs_unpaused") for name in parent.data.metrics)


def test_shrunk_reverse_anneal_leaves_table_and_figure(module_cli):
    """Fig. 14's instance on the 2000Q from both sources at two s*: every child records its
    source and the initial state's energy, the parent the table and the figure; from s* = 0.9
    (past the freeze-out) the reads keep the initial state, so p is 1 exactly when it is optimal."""
    cli = module_cli
    res = cli(
        "experiment=reverse_anneal",
        "instance.index=28",
        "embedding.target=chimera_c16",
        "schedule.s_star=0.3,0.9",
        "solver.num_reads=300",
        "metrics.bootstrap_resamples=50",
        multirun=True,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    parent, kids, table = _parent_and_table(cli, "reverse_anneal", "reverse_table")
    assert len(kids) == 4 and all(k.info.status == "FINISHED" for k in kids)
    assert {k.data.tags["initial_state"] for k in kids} == {"sa", "steepest_descent"}
    for k in kids:
        m = k.data.metrics
        assert k.data.tags["schedule"] == "reverse" and "initial_state_energy" in m
        if k.data.params["schedule.s_star"] == "0.9":
            optimal = abs(m["initial_state_energy"] - m["reference_energy"]) < 1e-9
            assert m["success_probability"] == (1.0 if optimal else 0.0)
    assert {row["initial_state"] for row in table} == {"sa", "steepest_descent"}
    assert all("p_s0.3" in row and "p_s0.9" in row for row in table)
