"""Config composition and validation, with Hydra's real composition."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

from atmexp.config import config_dir, validate
from atmexp.errors import UserError

ROOT = Path(__file__).resolve().parents[1]
GROUPS = [
    "task",
    "dataset",
    "instance",
    "discretization",
    "encoding",
    "penalty",
    "embedding",
    "solver",
    "metrics",
    "tracking",
]


def yaml_options(group: str) -> str:
    """A group's options as the YAML files name them, sorted (the registries must list the same)."""
    return ", ".join(sorted(p.stem for p in (Path(config_dir()) / group).glob("*.yaml")))


def options():
    for group in GROUPS:
        for yaml in sorted((Path(config_dir()) / group).glob("*.yaml")):
            yield group, yaml.stem


NEEDS = {
    ("instance", "file"): lambda tmp: [f"instance.path={_instance_json(tmp)}"],
    ("embedding", "fixed"): lambda tmp: [f"embedding.path={tmp / 'embedding.json'}"],
    ("task", "replay"): lambda tmp: ["task.run_id=0123456789abcdef"],
    ("dataset", "trajdata"): lambda tmp: [f"dataset.path={ROOT / 'data' / 'synthetic_nat_day.trajdata.gz'}"],
}


def _instance_json(tmp: Path) -> Path:
    f = tmp / "i.json"
    f.write_text('{"flights": [0, 1], "conflicts": [[0, 1]], "time_limits": [[0, 0]]}')
    return f


@pytest.fixture
def no_dwave_credentials(monkeypatch, tmp_path):
    monkeypatch.delenv("DWAVE_API_TOKEN", raising=False)
    monkeypatch.setenv("DWAVE_CONFIG_FILE", str(tmp_path / "no-such-dwave.conf"))


@pytest.mark.parametrize("group,option", list(options()))
def test_every_group_option_composes(compose_cfg, group, option, tmp_path, no_dwave_credentials):
    overrides = [f"{group}={option}", *NEEDS.get((group, option), lambda tmp: [])(tmp_path)]
    cfg = compose_cfg(overrides)
    if (group, option) == ("solver", "dwave_qpu"):
        with pytest.raises(UserError, match="DWAVE_API_TOKEN"):
            validate(cfg)  # no QPU credentials here: it must stop before any work
    else:
        validate(cfg)
    assert OmegaConf.select(cfg, group) is not None
    # structured: the composed group is typed by its dataclass schema
    assert OmegaConf.get_type(cfg, group) is not dict


def test_groups_present_in_default(compose_cfg):
    cfg = compose_cfg()
    assert set(GROUPS) <= set(cfg.keys())
    assert cfg.tracking.uri.startswith("sqlite:////") and cfg.tracking.uri.endswith("outputs/mlflow.db")


def test_unknown_key_fails_at_composition(compose_cfg):
    with pytest.raises(ConfigCompositionException):
        compose_cfg(["solver.not_a_key=1"])


def test_wrong_type_fails_at_composition(compose_cfg):
    with pytest.raises(ConfigCompositionException):
        compose_cfg(["solver.num_reads=many"])


@pytest.mark.parametrize(
    "overrides,key,allowed",
    [
        (["discretization.delay_step=5", "discretization.max_delay=18"], "delay_step", "1, 2, 3, 6, 9, 18"),
        (["solver.num_reads=0"], "solver.num_reads", ">= 1"),
        (["solver.name=qbsolv"], "solver.name", yaml_options("solver")),
        (["encoding.name=unary"], "encoding.name", yaml_options("encoding")),
        (["task.name=sweep"], "task.name", yaml_options("task")),
        (["solver.noise_refresh=often"], "solver.noise_refresh", "programming, read, call"),
        (["solver.beta_range=[8.0,0.1]"], "solver.beta_range", "0 < start <= end"),
        (["penalty.strategy=smallest"], "penalty.strategy", yaml_options("penalty")),
        (["embedding.strategy=exact"], "embedding.strategy", yaml_options("embedding")),
        (["solver=sa", "solver.name=tabu"], "solver.name", "solver=tabu"),
        (["task=pipeline", "task.compare_targets=[chimera_c99]"], "task.compare_targets", "zephyr_z15"),
        (["solver=qpu_emulator", "solver.num_gauges=3"], "solver.num_gauges", "divide"),
        (["embedding=fixed"], "embedding.path", "embedding.path="),
        (["embedding.chain_strength=-1"], "embedding.chain_strength", "J_F = -chain_strength"),
        (["task=replay"], "task.run_id", "task.run_id="),
        (
            ["embedding.target=chimera_c99"],
            "embedding.target",
            "chimera_c12, chimera_c16, pegasus_p16, zephyr_z15, solver_properties",
        ),
        (["embedding.chain_break=vote"], "embedding.chain_break", "discard, majority_vote, minimize_energy"),
        (
            ["embedding.chain_strength_mode=scaled"],
            "embedding.chain_strength_mode",
            "absolute, relative, uniform_torque_compensation",
        ),
        (["penalty.delay_scale=hours"], "penalty.delay_scale", "normalized, minutes"),
        (["instance=file"], "instance.path", "instance.path="),
        (["instance=file", "instance.path=/no/such/file.h5"], "instance.path", "no such file"),
    ],
)
def test_semantic_validation_names_key_and_allowed(compose_cfg, overrides, key, allowed):
    cfg = compose_cfg(overrides)
    with pytest.raises(UserError) as err:
        validate(cfg)
    message = str(err.value)
    assert key in message and allowed in message
    assert "\n" not in message


def test_cli_validation_error_exit_code_2_one_line(cli):
    res = cli("discretization.delay_step=5", "discretization.max_delay=18")
    assert res.returncode == 2
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "delay_step" in lines[0]
    assert "Traceback" not in res.stderr + res.stdout
    assert cli.runs() == []  # nothing recorded for a config that never ran


def test_registries_and_yaml_options_agree():
    """Each option of a group is one registered module and one YAML file that selects it by name
    and extends its own schema: nothing else lists the names."""
    from atmexp.config import GROUPS as SPECS

    for group in SPECS:
        files = sorted(p.stem for p in (Path(config_dir()) / group.name).glob("*.yaml"))
        if group.options is None:
            assert files, group.name
            continue
        assert files == sorted(group.options.names()), group.name
        for name in files:
            text = (Path(config_dir()) / group.name / f"{name}.yaml").read_text()
            assert f"  - /{group.schema_name(name)}\n" in text, (group.name, name)
            assert f"\n{group.selector}: {name}\n" in text, (group.name, name)


def test_schemas_are_not_options_in_help_or_errors(cli):
    res = cli("--help")
    assert res.returncode == 0
    assert res.stdout.startswith("atmexp: an experiment engine")
    assert "powered by Hydra" not in res.stdout
    listing = res.stdout.split("== Config groups")[1].split("== Config (")[0]
    assert "schema" not in listing
    groups = dict(line.split(": ", 1) for line in listing.splitlines()[1:] if ": " in line)
    for group in GROUPS:
        assert groups[group] == yaml_options(group), group
    assert groups["encoding"] == "binary, domain_wall, one_hot"
    assert "replay" in groups["task"] and "encodings_compare" in groups["experiment"]
    bad = cli("solver=qbsolv")
    assert bad.returncode != 0
    offered = bad.stderr.split("Available options in 'solver':")[1].split("Config search path")[0].split()
    assert offered == yaml_options("solver").split(", ")


def test_emulator_settings_have_one_source(compose_cfg):
    """The solver=qpu_emulator config is made of EmulatorSettings' fields, with their defaults."""
    import dataclasses

    from atmexp.solvers.emulator import EmulatorSettings

    cfg = compose_cfg(["solver=qpu_emulator"])
    for f in dataclasses.fields(EmulatorSettings):
        value = cfg.solver[f.name]
        assert (list(value) if isinstance(f.default, tuple) else value) == (
            list(f.default) if isinstance(f.default, tuple) else f.default
        ), f.name
    yaml = (Path(config_dir()) / "solver" / "qpu_emulator.yaml").read_text()
    assert not any(f"\n{f.name}:" in yaml for f in dataclasses.fields(EmulatorSettings))


def test_option_yamls_set_only_what_differs_from_their_schema():
    """An option's YAML states its selector and the keys whose value differs from its schema's
    default, nothing more: a default has one place, the schema."""
    import yaml as pyyaml

    from atmexp.config import GROUPS as SPECS

    for group in SPECS:
        for path in sorted((Path(config_dir()) / group.name).glob("*.yaml")):
            data = pyyaml.safe_load(path.read_text())
            schema = OmegaConf.to_container(OmegaConf.structured(group.schema_of(data.get(group.selector))))
            restated = [k for k, v in data.items() if k not in ("defaults", group.selector) and schema.get(k) == v]
            assert not restated, f"{group.name}/{path.name} restates its schema's defaults: {restated}"


def test_experiment_is_a_declared_group(compose_cfg):
    """experiment=NAME selects conf/experiment/NAME.yaml; the default run has none."""
    from hydra.errors import MissingConfigException

    assert compose_cfg().tracking.experiment == "atmexp"
    assert compose_cfg(["experiment=fig04_degree"]).tracking.experiment == "fig04_degree"
    with pytest.raises(MissingConfigException, match="experiment/nonsense"):
        compose_cfg(["experiment=nonsense"])


def test_older_experiment_spelling_becomes_the_group_override():
    from atmexp.cli import experiment_as_group

    argv = ["-m", "+experiment=fig14_jf_sweep,fig13_t99", "experiment_x=1", "tag=+experiment=x", "--cfg", "job"]
    assert experiment_as_group(argv) == ["-m", "experiment=fig14_jf_sweep,fig13_t99", *argv[2:]]


def test_cli_takes_experiment_either_way_and_names_the_options_of_a_typo(cli):
    new = cli("experiment=fig04_degree", "--cfg", "job")
    old = cli("+experiment=fig04_degree", "--cfg", "job")
    assert new.returncode == 0 and old.returncode == 0, old.stderr[-2000:]
    assert new.stdout == old.stdout and "experiment: fig04_degree" in new.stdout
    bad = cli("experiment=nonsense")
    assert bad.returncode != 0
    offered = bad.stderr.split("Available options in 'experiment':")[1].split("Config search path")[0].split()
    assert offered == sorted(p.stem for p in (Path(config_dir()) / "experiment").glob("*.yaml"))
