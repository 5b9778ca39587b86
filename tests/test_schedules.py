"""Anneal schedules (the ``schedule`` group, docs/qpu.md "Anneal schedules"): the validator, one
test per rule on hand-made schedules; each kind's points worked out by hand; the config-level
error through Hydra composition and through the real CLI; the refusal on logical solvers; the
initial state of a reverse anneal on the chains; and reverse and pause runs end to end on the
in-process emulator.
"""

from __future__ import annotations

import json
from pathlib import Path

import dimod
import pytest
from conftest import FAST, Cli, one_line_error

from atmexp.config import validate
from atmexp.errors import UserError
from atmexp.schedules import build
from atmexp.schedules.validate import ScheduleError, check_schedule
from atmexp.solvers.base import SOLVERS

#: A 2000Q's limits with fewer points, so that the point-count rule is quick to reach.
PROPS = {"annealing_time_range": [1.0, 2000.0], "max_anneal_schedule_points": 4}


def _flat(points) -> list[float]:
    return [float(x) for point in points for x in point]


def _rule(schedule, *, props=PROPS, **kw) -> str:
    with pytest.raises(ScheduleError) as info:
        check_schedule(schedule, properties=props, **kw)
    assert str(info.value).startswith(f"{info.value.rule}: ") and "\n" not in str(info.value)
    return info.value.rule


# ------------------------------------------------------------------------------------ the validator


def test_valid_schedules_pass():
    check_schedule([(0, 0), (8, 0.4), (18, 0.4), (30, 1)], properties=PROPS)  # a pause
    check_schedule([(0, 1), (11, 0.45), (16, 0.45), (27, 1)], properties=PROPS, initial_state=True)  # a reverse
    check_schedule([[0, 0], [20, 1]], properties={"annealing_time_range": [1, 2000]})  # 12 points by default


def test_rule_points():
    assert _rule([(0, 0), (10, 1.5)]) == "points"
    assert _rule([(0, 0), (10,)]) == "points"
    assert _rule([(0, 0), (float("nan"), 1)]) == "points"


def test_rule_min_points():
    assert _rule([(0, 0)]) == "min_points"
    assert _rule([]) == "min_points"


def test_rule_increasing_time():
    assert _rule([(0, 0), (10, 0.5), (10, 0.6), (20, 1)]) == "increasing_time"
    assert _rule([(0, 0), (10, 0.5), (9, 0.6), (20, 1)]) == "increasing_time"


def test_rule_min_time_step():
    assert _rule([(0, 0), (10, 0.5), (10.005, 0.5), (20, 1)]) == "min_time_step"
    check_schedule([(0, 0), (10, 0.5), (10.01, 0.5), (20, 1)], properties=PROPS)  # exactly 0.01 µs


def test_rule_forward_start():
    assert _rule([(1, 0), (20, 1)]) == "forward_start"  # Ocean's validator accepts this one
    assert _rule([(0, 0.2), (20, 1)]) == "forward_start"


def test_rule_reverse_start():
    assert _rule([(0, 0), (20, 1)], initial_state=True) == "reverse_start"
    assert _rule([(2, 1), (10, 0.5), (20, 1)], initial_state=True) == "reverse_start"


def test_rule_initial_state():
    """A schedule from s = 1 is a reverse anneal and needs an initial state."""
    assert _rule([(0, 1), (10, 0.5), (20, 1)]) == "initial_state"


def test_rule_final_s():
    assert _rule([(0, 0), (20, 0.9)]) == "final_s"
    assert _rule([(0, 1), (10, 0.5)], initial_state=True) == "final_s"


def test_rule_duration_range():
    assert _rule([(0, 0), (1000, 0.5), (2000.5, 1)]) == "duration_range"
    assert _rule([(0, 1), (0.1, 0.95), (0.2, 1)], initial_state=True) == "duration_range"  # 0.2 µs < 1 µs


def test_rule_max_points():
    """At most max_anneal_schedule_points (4 here), one more for a reverse anneal."""
    five = [(0, 0), (5, 0.2), (10, 0.4), (15, 0.6), (20, 1)]
    assert _rule(five) == "max_points"
    rev5 = [(0, 1), (5, 0.8), (10, 0.6), (15, 0.8), (20, 1)]
    check_schedule(rev5, properties=PROPS, initial_state=True)
    rev6 = [(0, 1), (5, 0.8), (10, 0.6), (12, 0.6), (15, 0.8), (20, 1)]
    assert _rule(rev6, initial_state=True) == "max_points"


def test_rule_max_slope():
    """|ds/dt| <= 1 / min(annealing_time_range): D-Wave's example with a 0.5 µs minimum (slope
    limit 2 /µs): 0.7 → 0.8 over 0.06 µs passes (5/3), over 0.04 µs fails (5/2); a slope of
    exactly 2 computed in floating point (0.2 / 0.0999999999999996 > 2) passes."""
    fast = {"annealing_time_range": [0.5, 2000.0], "max_anneal_schedule_points": 12}
    check_schedule([(0, 0), (30, 0.7), (30.06, 0.8), (40, 1)], properties=fast)
    assert _rule([(0, 0), (30, 0.7), (30.04, 0.8), (40, 1)], props=fast) == "max_slope"
    assert (0.4 - 0.2) / (10.1 - 10) > 2
    check_schedule([(0, 0), (10, 0.2), (10.1, 0.4), (20, 1)], properties=fast)
    assert _rule([(0, 0), (10, 0.2), (10.5, 1)]) == "max_slope"  # 1.6 /µs > 1 /µs


def test_rule_fast_anneal():
    """A fast anneal: the solver has fast_anneal_time_range; exactly (0, 0), (t, 1) with t in it;
    forward only; the 0.01 µs step and the slope rule do not apply."""
    fast = {**PROPS, "fast_anneal_time_range": [0.005, 83.0]}
    check_schedule([(0, 0), (0.005, 1)], properties=fast, fast_anneal=True)
    assert _rule([(0, 0), (0.05, 1)], fast_anneal=True) == "fast_anneal"  # no fast_anneal_time_range
    assert _rule([(0, 0), (0.003, 1)], props=fast, fast_anneal=True) == "fast_anneal"
    assert _rule([(0, 0), (10, 0.5), (20, 1)], props=fast, fast_anneal=True) == "fast_anneal"
    assert _rule([(0, 1), (20, 1)], props=fast, fast_anneal=True, initial_state=True) == "fast_anneal"


# ------------------------------------------------------------------------------------ the kinds


@pytest.mark.parametrize(
    "overrides, points",
    [
        ([], [(0, 0), (20, 1)]),
        # T = 20: to 0.3 at 6 µs, held 5 µs, on to 1 at 20 + 5
        (["schedule=pause", "schedule.s_p=0.3", "schedule.t_p=5"], [(0, 0), (6, 0.3), (11, 0.3), (25, 1)]),
        # to 0.6 at 12 µs, then 0.4 at 0.5 /µs: 0.8 µs
        (["schedule=quench", "schedule.s_q=0.6", "schedule.slope=0.5"], [(0, 0), (12, 0.6), (12.8, 1)]),
        # 1 → 0.45 at 1/20 per µs: 11 µs, held 5, back in 11
        (
            ["schedule=reverse", "schedule.s_star=0.45", "schedule.hold_us=5"],
            [(0, 1), (11, 0.45), (16, 0.45), (27, 1)],
        ),
        (["schedule=reverse", "schedule.s_star=0.5", "schedule.hold_us=0"], [(0, 1), (10, 0.5), (20, 1)]),
        (
            ["schedule=custom", "schedule.points=[[0,0],[10,0.5],[30,0.5],[40,1]]"],
            [(0, 0), (10, 0.5), (30, 0.5), (40, 1)],
        ),
        (
            ["schedule=pause", "solver.anneal_time_us=100", "schedule.s_p=0.25"],
            [(0, 0), (25, 0.25), (35, 0.25), (110, 1)],
        ),
    ],
    ids=["linear", "pause", "quench", "reverse", "reverse_no_hold", "custom", "pause_T100"],
)
def test_each_kind_builds_its_points(compose_cfg, overrides, points):
    cfg = compose_cfg(overrides)
    validate(cfg)
    assert _flat(build(cfg.schedule, anneal_time_us=cfg.solver.anneal_time_us)) == pytest.approx(_flat(points))


def test_linear_sends_annealing_time_and_a_schedule_never_with_it(compose_cfg):
    cfg = compose_cfg([])
    assert SOLVERS.get("qpu_emulator")(cfg.solver, schedule=cfg.schedule).parameters() == {"annealing_time": 20.0}
    cfg = compose_cfg(["schedule=pause", "schedule.s_p=0.4"])
    params = SOLVERS.get("qpu_emulator")(cfg.solver, schedule=cfg.schedule).parameters()
    assert params == {"anneal_schedule": [[0, 0], [8, 0.4], [18, 0.4], [30, 1]]}
    cfg = compose_cfg(["solver=dwave_qpu", "schedule=reverse", "schedule.reinitialize_state=false"])
    params = SOLVERS.get("dwave_qpu")(cfg.solver, schedule=cfg.schedule).parameters()
    assert "annealing_time" not in params and params["reinitialize_state"] is False
    assert params["anneal_schedule"] == [[0, 1], [10, 0.5], [20, 0.5], [30, 1]]


# ------------------------------------------------------------------------------------ config errors


@pytest.mark.parametrize(
    "overrides, needles",
    [
        (["schedule=pause", "schedule.t_p=1990"], ["schedule.t_p=1990", "rule duration_range", "solver=qpu_emulator"]),
        (["schedule=quench", "schedule.slope=2"], ["schedule.slope=2", "rule max_slope", "= 1 /µs"]),
        (
            [
                "schedule=custom",
                "schedule.points=[[0,0],[10,0.1],[20,0.2],[30,0.3],[40,0.4],[50,0.5],[60,0.6],"
                "[70,0.7],[80,0.8],[90,0.85],[100,0.9],[110,0.95],[120,1]]",
            ],
            ["schedule.points=", "rule max_points", "at most 12 points"],
        ),
        (["schedule=custom", "schedule.points=[[0,0.1],[20,1]]"], ["schedule.points=", "rule forward_start"]),
        (["schedule=pause", "schedule.s_p=1.2"], ["schedule.s_p=1.2 must be in (0, 1)"]),
        (["schedule=quench", "schedule.slope=0"], ["schedule.slope=0.0 must be > 0"]),
        (
            ["schedule=reverse", "schedule.initial_state=best"],
            ["schedule.initial_state='best' is not allowed", "steepest_descent"],
        ),
        (["schedule=reverse", "schedule.initial_state=run"], ["schedule.run_id is missing"]),
        (["schedule=reverse", "solver.num_gauges=2"], ["takes no spin-reversal gauges", "solver.num_gauges=0"]),
    ],
    ids=[
        "pause_duration",
        "quench_slope",
        "custom_points",
        "custom_start",
        "s_p",
        "slope",
        "source",
        "run_id",
        "gauges",
    ],
)
def test_bad_schedule_is_one_user_error_naming_the_key_and_rule(compose_cfg, overrides, needles):
    with pytest.raises(UserError) as info:
        validate(compose_cfg(overrides))
    message = str(info.value)
    assert "\n" not in message
    for needle in needles:
        assert needle in message, message


def test_custom_points_from_s_1_are_a_reverse_anneal(compose_cfg):
    cfg = compose_cfg(["schedule=custom", "schedule.points=[[0,1],[10,0.5],[20,1]]"])
    validate(cfg)
    solver = SOLVERS.get("qpu_emulator")(cfg.solver, schedule=cfg.schedule)
    assert solver.reverse() and solver.parameters()["reinitialize_state"] is True


@pytest.mark.parametrize("solver", ["sa", "tabu", "steepest_descent", "pt_icm", "embedded_sa"])
def test_a_solver_that_is_not_qpu_shaped_refuses_a_schedule(compose_cfg, solver):
    with pytest.raises(UserError) as info:
        validate(compose_cfg([f"solver={solver}", "schedule=pause"]))
    assert str(info.value) == (
        f"schedule=pause needs a QPU-shaped solver (dwave_qpu, qpu_emulator): solver={solver} samples no "
        "anneal schedule; use schedule=linear"
    )
    validate(compose_cfg([f"solver={solver}", "schedule=linear"]))


def test_bad_schedule_through_the_cli_exits_2_before_any_run(cli: Cli):
    one_line_error(cli("schedule=quench", "schedule.slope=2"), "schedule.slope=2", "rule max_slope")
    one_line_error(cli("solver=sa", "schedule=reverse"), "schedule=reverse needs a QPU-shaped solver")
    assert cli.runs() == []


# ------------------------------------------------------------------------------------ initial state on chains


def test_initial_state_goes_to_every_qubit_of_its_chain():
    """Logical BINARY a=1, b=0, c=1 on chains a: (0, 4), b: (5,), c: (1, 6, 2) gives the spins
    +1 on 0, 4; −1 on 5; +1 on 1, 6, 2, sent with each call (a tracking composite records it)."""
    from atmexp.solvers.embedded import embed_initial_state, sample_embedded

    chains = {"a": (0, 4), "b": (5,), "c": (1, 6, 2)}
    want = {0: 1, 4: 1, 5: -1, 1: 1, 6: 1, 2: 1}
    assert embed_initial_state({"a": 1, "b": 0, "c": 1}, chains) == want
    assert embed_initial_state({"a": 1, "b": -1, "c": 1}, chains, vartype="SPIN") == want
    with pytest.raises(ValueError, match="no value for the variable"):
        embed_initial_state({"a": 1}, chains)

    edges = [(0, 4), (4, 5), (0, 5), (1, 6), (6, 2), (5, 6), (0, 1)]
    child = dimod.TrackingComposite(dimod.StructureComposite(dimod.RandomSampler(), list(range(7)), edges))
    bqm = dimod.BinaryQuadraticModel({"a": 1.0, "c": -1.0}, {("a", "b"): -1.0, ("b", "c"): 0.5}, 0.0, "BINARY")
    with pytest.warns(Warning, match="initial_state"):  # RandomSampler ignores it; the call carries it
        sample_embedded(
            bqm,
            child,
            chains=chains,
            chain_strength=2.0,
            chain_break="majority_vote",
            num_reads=3,
            initial_state={"a": 1, "b": 0, "c": 1},
        )
    assert child.input["initial_state"] == want


# ------------------------------------------------------------------------------------ end to end (emulator)


def _artifact(cli: Cli, run, path: str):
    local = Path(cli.client().download_artifacts(run.info.run_id, path, str(cli.tmp / "dl" / run.info.run_id)))
    return json.loads(local.read_bytes())


def test_pause_sweep_and_reverse_runs_on_the_emulator(cli: Cli):
    """``-m schedule=pause schedule.s_p=0.3,0.5`` is one sweep of two runs, each recording its
    points and its total time T + t_p, which is the anneal time per read T99 is charged; a reverse
    anneal from the exact optimum starts at the reference energy; one from that sweep's run starts
    at its best read's energy."""
    res = cli("schedule=pause", "schedule.s_p=0.3,0.5", "schedule.t_p=5", *FAST, multirun=True)
    assert res.returncode == 0, res.stderr[-3000:]
    children = [r for r in cli.runs() if r.data.params.get("schedule.kind") == "pause"]
    assert sorted(float(r.data.params["schedule.s_p"]) for r in children) == [0.3, 0.5]
    for run in children:
        s_p = float(run.data.params["schedule.s_p"])
        points = [[0, 0], [20 * s_p, s_p], [20 * s_p + 5, s_p], [25, 1]]
        assert _flat(json.loads(run.data.params["schedule_points"])) == pytest.approx(_flat(points))
        recorded = _artifact(cli, run, "schedule.json")
        assert recorded["kind"] == "pause" and recorded["duration_us"] == 25.0
        assert _flat(recorded["points"]) == pytest.approx(_flat(points))
        assert run.data.metrics["schedule_duration_us"] == 25.0 and run.data.tags["schedule"] == "pause"
        assert run.data.metrics["qpu_anneal_time_per_sample_us"] == pytest.approx(25.0)

    res = cli("schedule=reverse", "schedule.s_star=0.7", "tracking.run_name=from_exact", *FAST)
    assert res.returncode == 0, res.stderr[-3000:]
    (rev,) = [r for r in cli.runs() if r.info.run_name == "from_exact"]
    assert rev.data.tags["initial_state"] == "exact"
    assert rev.data.metrics["initial_state_energy"] == pytest.approx(rev.data.metrics["reference_energy"])
    # 1 → 0.7 in 6 µs, hold 10, back in 6
    assert rev.data.metrics["schedule_duration_us"] == 22.0

    source = children[0]
    res = cli(
        "schedule=reverse",
        "schedule.initial_state=run",
        f"schedule.run_id={source.info.run_id}",
        "tracking.run_name=from_run",
        *FAST,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    (rev,) = [r for r in cli.runs() if r.info.run_name == "from_run"]
    assert rev.data.metrics["initial_state_energy"] == pytest.approx(source.data.metrics["best_energy"])


@pytest.mark.parametrize("source", ["sa", "steepest_descent"])
def test_sa_and_steepest_descent_sources_are_their_best_read(compose_cfg, source, tmp_path):
    """The state is dwave-samplers' lowest-energy read of 100 on the logical QUBO with solver.seed."""
    from dwave.samplers import SimulatedAnnealingSampler, SteepestDescentSolver

    from atmexp.cache import DiskCache
    from atmexp.instances.sources import make_instance
    from atmexp.tasks.stages import make_initial_state, make_qubo

    cfg = compose_cfg(["schedule=reverse", f"schedule.initial_state={source}", "solver.seed=3"])
    cache = DiskCache(str(tmp_path))
    qubo, _ = make_qubo(make_instance(cfg.instance, cfg.dataset, cache), cfg, cache)
    state = make_initial_state(qubo, None, cfg)
    assert set(state) == set(qubo.bqm.variables) and set(state.values()) <= {0, 1}
    sampler = SimulatedAnnealingSampler() if source == "sa" else SteepestDescentSolver()
    best = sampler.sample(qubo.bqm, num_reads=100, seed=3).first.energy
    assert qubo.bqm.energy(state) == pytest.approx(best)
