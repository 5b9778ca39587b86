"""hydra/sweeper=optuna: real Hydra, a real MLflow store and a real Optuna study, on a tiny instance.

Every trial is a child run of one parent, the study sits beside the tracking store with one trial
per job, a failing trial is FAILED in both while the others finish, and the same config asks for
the same trials again.
"""

from __future__ import annotations

import json

import optuna
import pytest
from conftest import Cli
from test_sweeps import QUICK, sweep_runs

# λ_conflict ≤ 0 fails atmexp's validation: with this seed the last of the 4 trials does, the others finish.
TUNE = [
    *QUICK,
    "hydra/sweeper=optuna",
    "hydra.sweeper.n_trials=4",
    "hydra.sweeper.n_startup_trials=2",
    "hydra.sweeper.seed=3",
    "embedding.chain_strength=interval(0.1,1.5)",
    "penalty.conflict=interval(-1,2)",
]


def _trials(cli: Cli) -> tuple[str, list[optuna.trial.FrozenTrial]]:
    storage = f"sqlite:///{cli.tmp / 'optuna.db'}"  # the default: beside the SQLite tracking store
    (name,) = optuna.get_all_study_names(storage)
    return name, optuna.load_study(study_name=name, storage=storage).get_trials()


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> list[Cli]:
    """The same tuning sweep run twice, each with its own stores."""
    clis = [Cli(tmp_path_factory.mktemp(f"tune{k}")) for k in range(2)]
    for cli in clis:
        res = cli(*TUNE, multirun=True)
        assert res.returncode == 1, res.stderr[-3000:]  # a trial failed: the sweep says so
        assert "sweep finished with failures: 1 FAILED, 3 FINISHED" in res.stderr
    return clis


def test_trials_are_children_and_the_study_holds_them(tuned):
    cli = tuned[0]
    parents, kids = sweep_runs(cli)
    assert len(parents) == 1 and len(kids) == 4
    parent = parents[0]
    assert all(k.data.tags["mlflow.parentRunId"] == parent.info.run_id for k in kids)
    name, trials = _trials(cli)
    assert len(trials) == 4
    by_job = {int(k.data.tags["hydra_job_num"]): k for k in kids}
    for t in trials:
        kid = by_job[t.user_attrs["hydra_job_num"]]
        assert float(kid.data.params["penalty.conflict"]) == pytest.approx(t.params["penalty.conflict"])
        expected = "FINISHED" if t.params["penalty.conflict"] > 0 else "FAILED"
        assert kid.info.status == expected
        assert t.state.name == ("COMPLETE" if expected == "FINISHED" else "FAIL")
        if t.state.name == "COMPLETE":
            assert t.value == pytest.approx(kid.data.metrics["success_probability"])
    best = max((t for t in trials if t.state.name == "COMPLETE"), key=lambda t: t.value)
    assert parent.data.metrics["best_success_probability"] == pytest.approx(best.value)
    assert parent.data.metrics["best_chain_strength"] == pytest.approx(best.params["embedding.chain_strength"])
    path = cli.client().download_artifacts(parent.info.run_id, "optuna_best.json", str(cli.tmp))
    summary = json.loads(open(path).read())
    assert summary["study_name"] == name and summary["best"]["number"] == best.number
    assert summary["best"]["run_id"] == by_job[best.number].info.run_id


def test_the_same_config_asks_for_the_same_trials(tuned):
    first, second = ([(t.params, t.state.name) for t in _trials(cli)[1]] for cli in tuned)
    assert first == second


def test_bad_sweeper_config_names_the_key():
    from atmexp.errors import UserError
    from hydra_plugins.atmexp_optuna_sweeper._study import search_space
    from hydra_plugins.atmexp_optuna_sweeper.optuna_sweeper import OptunaSweeper

    space, fixed = search_space(
        ["a=interval(0,1)", "b=range(1,7,2)", "c=choice(x,y)", "d=3", "a=tag(log,interval(1,9))"]
    )
    assert space["a"] == optuna.distributions.FloatDistribution(1, 9, log=True)  # the later override wins
    assert space["b"] == optuna.distributions.CategoricalDistribution([1, 3, 5])
    assert space["c"] == optuna.distributions.CategoricalDistribution(["x", "y"])
    assert fixed == ["d=3"]
    kw = dict(
        objective="p", n_trials=3, n_jobs=None, seed=0, n_startup_trials=1, study_name=None, storage=None, params={}
    )
    with pytest.raises(UserError, match="hydra.sweeper.direction='max' is not allowed; allowed values: maximize"):
        OptunaSweeper(direction="max", **kw)
    with pytest.raises(UserError, match="hydra.sweeper.n_trials=0"):
        OptunaSweeper(direction="maximize", **{**kw, "n_trials": 0})


def test_hydra_discovers_the_plugin():
    from hydra.core.plugins import Plugins
    from hydra.plugins.sweeper import Sweeper

    names = {f"{p.__module__}.{p.__name__}" for p in Plugins.instance().discover(Sweeper)}
    assert "hydra_plugins.atmexp_optuna_sweeper.optuna_sweeper.OptunaSweeper" in names
