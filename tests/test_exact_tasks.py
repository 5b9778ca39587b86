"""task=discretization and task=validity_map end to end on a small trajectory day, checked against
enumeration of the same components (independent of the MaxSAT models)."""

from __future__ import annotations

import csv
import json

import pytest
from test_conflicts import random_day
from test_continuous import brute_force as brute_force_horizon
from test_continuous import grid_brute_force
from test_validity import BruteForce

from atmexp.conflicts.cluster import cluster_conflicts
from atmexp.conflicts.detect import detect_raw_conflicts
from atmexp.data.trajdata import read_trajdata, write_trajdata
from atmexp.instances.graph import components
from atmexp.qubo import DelayGrid

DAY_SEED = 11


@pytest.fixture(scope="module")
def day(tmp_path_factory):
    path = tmp_path_factory.mktemp("day") / "day.trajdata.gz"
    write_trajdata(random_day(DAY_SEED, d_max=18), path)
    traj, _ = read_trajdata(path)  # the file as the task reads it
    comps = {}
    for d_max in (18, 60):
        conflicts = cluster_conflicts(detect_raw_conflicts(traj, max_delay=d_max), rule="study")
        comps[d_max] = [
            c.instance
            for c in components(conflicts, num_flights=traj.num_flights, name_prefix="trajdata_")
            if not c.trivial
        ]
    return path, comps


def artifact(cli, run_id: str, name: str) -> str:
    return cli.client().download_artifacts(run_id, name, str(cli.tmp / "dl"))


def named(cli, run_id: str, instances):
    """The instance a run logged (instance.json), looked up among ``instances`` by its flights."""
    logged = json.load(open(artifact(cli, run_id, "instance.json")))
    (inst,) = [i for i in instances if list(i.flights) == logged["flights"]]
    assert [list(c) for c in inst.conflicts] == logged["conflicts"]
    return inst


def table(cli, run_id: str, name: str) -> list[dict]:
    with open(artifact(cli, run_id, name), newline="") as fh:
        return list(csv.DictReader(fh))


def assert_d0max_row(row: dict, inst) -> None:
    """A proven d0max.csv row: d0_max is the smallest horizon at which enumeration reaches
    tdc_min, and a larger horizon does no better."""
    h, tdc = int(row["d0_max"]), int(row["tdc_min"])
    assert row["status"] == "optimal"
    assert brute_force_horizon(inst, h) == tdc == brute_force_horizon(inst, h + 30)
    if h > 0:
        below = brute_force_horizon(inst, h - 1)
        assert below is None or below > tdc


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_discretization_task_equals_enumeration(cli, day):
    path, comps = day
    i18 = comps[18]
    big = max(i18, key=lambda i: (i.num_flights, i.num_conflicts))
    res = cli(
        "task=discretization",
        "dataset=trajdata",
        f"dataset.path={path}",
        "instance=component",
        "instance.max_delay=18",
        f"instance.num_flights={big.num_flights}",
        f"instance.num_conflicts={big.num_conflicts}",
        "task.delay_steps=[3,6]",
        "task.max_delays=[6,12]",
        "task.i60_delay_steps=[30,60]",
        "task.workers=1",
        "task.timeout_s=120",
    )
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    assert run.info.status == "FINISHED"
    client, rid, m = cli.client(), run.info.run_id, run.data.metrics

    target = named(cli, rid, i18)
    assert (target.num_flights, target.num_conflicts) == (big.num_flights, big.num_conflicts)
    assert m["num_flights"] == target.num_flights and m["num_conflicts"] == target.num_conflicts
    grid = table(cli, rid, "discretization_grid.csv")
    assert {(int(r["delay_step"]), int(r["d_max"])) for r in grid} == {(3, 6), (6, 6), (3, 12), (6, 12)}
    for r in grid:
        expected = grid_brute_force(
            target, DelayGrid(delay_step=int(r["delay_step"]), max_delay=int(r["d_max"])).values
        )
        if expected is None:
            assert r["status"] == "infeasible"
        else:
            assert r["status"] == "optimal" and int(r["total_delay"]) == expected, r

    d0 = table(cli, rid, "d0max.csv")
    assert sorted((int(r["flights"]), int(r["conflicts"])) for r in d0) == sorted(
        (i.num_flights, i.num_conflicts) for i in i18
    )
    for r in d0:
        assert_d0max_row(r, next(i for i in i18 if i.name == r["instance"]))

    i60 = table(cli, rid, "i60.csv")
    assert len(i60) == 2 * len(comps[60]) and m["i60_solves"] == len(i60)
    assert m["i60_timeouts"] == 0
    for r in i60:
        inst = next(i for i in comps[60] if i.name == r["instance"])
        expected = grid_brute_force(inst, DelayGrid(delay_step=int(r["delay_step"]), max_delay=60).values)
        if expected is None:
            assert r["status"] == "infeasible"
        else:
            assert r["status"] == "optimal" and int(r["total_delay"]) == expected, r
            assert float(r["lower_bound"]) == float(r["upper_bound"]) == expected
    assert m["i60_proven_optimal"] == sum(r["status"] == "optimal" for r in i60)

    figures = {a.path for a in client.list_artifacts(rid, "figures")}
    assert {
        "figures/fig08_delay_vs_step.png",
        "figures/fig08_d0max.png",
        "figures/fig09_delay_vs_step.png",
        "figures/fig10_delay_vs_flights.png",
    } <= figures


def test_study_slip_solves_the_studys_model(cli, day):
    """task.study_slip=true: every d0_max and tdc_min is that of the study's model, Δ_min in place
    of Δ_max (built here from the component, independently of Instance.with_study_slip), checked
    by enumeration; the run says it is not the correct model."""
    from atmexp.instances.instance import Instance

    path, comps = day
    res = cli(
        "task=discretization",
        "dataset=trajdata",
        f"dataset.path={path}",
        "task.parts=[d0max]",
        "task.study_slip=true",
        "task.workers=1",
        "task.timeout_s=120",
    )
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    assert run.info.status == "FINISHED" and run.data.tags["study_slip"] == "true"
    assert "not the correct model" in run.data.tags["model_note"]
    rows = table(cli, run.info.run_id, "d0max.csv")
    assert len(rows) == len(comps[18])
    differs = 0
    for r in rows:
        inst = next(i for i in comps[18] if f"{i.name} (study slip)" == r["instance"])
        slip = Instance(
            flights=inst.flights, conflicts=inst.conflicts, time_limits=tuple((lo, lo) for lo, _ in inst.time_limits)
        )
        assert_d0max_row(r, slip)
        # the slip forbids fewer differences, so it never needs more total delay than the real model
        assert int(r["tdc_min"]) <= brute_force_horizon(inst, int(r["d0_max"]) + 30)
        differs += any(lo != hi for lo, hi in inst.time_limits)
    assert differs  # the day has conflicts with Δ_min < Δ_max, so the slip is not a no-op here


def test_validity_map_task_equals_brute_force(cli, day):
    path, comps = day
    lambdas = [0.25, 0.5, 1.0, 2.0]
    res = cli(
        "task=validity_map",
        "dataset=trajdata",
        f"dataset.path={path}",
        "instance=component",
        "instance.max_delay=18",
        "instance.num_flights=2",
        "instance.num_conflicts=1",
        "discretization.delay_step=6",
        "task.delay_steps=[6,9]",
        "task.workers=1",
        f"penalty.map_lambdas=[{','.join(map(str, lambdas))}]",
        "penalty.map_refine_steps=2",
    )
    assert res.returncode == 0, res.stderr
    (run,) = cli.runs()
    assert run.info.status == "FINISHED"
    client, rid = cli.client(), run.info.run_id
    inst = named(cli, rid, comps[18])
    assert inst.num_flights == 2
    for step in (6, 9):
        vm = json.load(open(artifact(cli, rid, f"validity_map_dd{step}.json")))
        assert vm["lambdas_encoding"] == vm["lambdas_conflict"] == lambdas
        bf = BruteForce(inst, DelayGrid(delay_step=step, max_delay=18))
        assert vm["valid"] == [[bf.valid(le, lc) for lc in lambdas] for le in lambdas]
        assert vm["boundary"]
        for bp in vm["boundary"]:  # refined points: invalid on one side, valid on the other
            for side, ok in (("invalid", False), ("valid", True)):
                args = (bp[side], bp["fixed"]) if bp["axis"] == "encoding" else (bp["fixed"], bp[side])
                assert bf.valid(*args) == ok, bp
    figures = {a.path for a in client.list_artifacts(rid, "figures")}
    assert {"figures/validity_map_dd6.png", "figures/validity_map_dd9.png"} <= figures
    assert run.data.tags["thresholds_on_step_multiples"] in ("true", "false")
