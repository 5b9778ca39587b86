"""The embedding stage runs where the embedding is used: always for a solver that samples the
embedded problem, for a logical solver only with ``embedding.measure=true``
(docs/configuration.md, "Embedding sizes of a logical run")."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from conftest import one_line_error

from atmexp.config import validate
from atmexp.errors import UserError

# Four random flights on the delay grid {0, 3, 6, 9}: one-hot gives 4 bits per flight, 16 logical
# qubits and no ancillas.
SMALL = [
    "instance=random",
    "instance.num_flights=4",
    "instance.num_conflicts=4",
    "instance.seed=3",
    "discretization.delay_step=3",
    "discretization.max_delay=9",
    "metrics.bootstrap_resamples=50",
    "embedding.tries=1",
    "embedding.timeout_s=20",
]
LOGICAL = [*SMALL, "solver=sa", "solver.num_reads=50", "solver.num_sweeps=50"]
EMBEDDING_METRICS = {
    "physical_qubits",
    "max_chain_length",
    "mean_chain_length",
    "chain_strength",
    "c_max",
    "embedding_tries",
    "embedding_tries_failed",
    "time_embedding_s",
}
REPORTING = ["fig12_physical_vs_logical", "table1_dw2x", "table2_dw2000q", "encodings_compare", "models_compare"]


def _artifacts(cli, run) -> set[str]:
    return {a.path for a in cli.client().list_artifacts(run.info.run_id)}


def _embedding_json(cli, run) -> dict:
    dest = cli.tmp / "dl" / run.info.run_id
    dest.mkdir(parents=True, exist_ok=True)
    return json.loads(Path(cli.client().download_artifacts(run.info.run_id, "embedding.json", str(dest))).read_text())


def test_a_logical_run_embeds_only_when_asked(cli):
    res = cli(*LOGICAL)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "embedding skipped: solver=sa samples the logical QUBO" in res.stdout + res.stderr
    (plain,) = cli.runs()
    m = plain.data.metrics
    assert plain.info.status == "FINISHED" and plain.data.tags["embedding_status"] == "skipped"
    assert not EMBEDDING_METRICS & set(m), EMBEDDING_METRICS & set(m)
    assert "target" not in plain.data.tags and "embedding_cache" not in plain.data.tags
    assert "embedding.json" not in _artifacts(cli, plain) and "samples.json.gz" in _artifacts(cli, plain)
    assert m["logical_qubits"] == 16 and m["ancilla_qubits"] == 0
    assert {"success_probability", "time_sampling_s", "time_exact_s"} <= set(m)
    assert plain.data.params["embedding.measure"] == "False"

    res = cli(*LOGICAL, "embedding.measure=true")
    assert res.returncode == 0, res.stderr[-2000:]
    (measured,) = [r for r in cli.runs() if r.info.run_id != plain.info.run_id]
    m = measured.data.metrics
    assert measured.data.tags["embedding_status"] == "ok" and measured.data.tags["target"] == "chimera_c16"
    assert EMBEDDING_METRICS <= set(m), EMBEDDING_METRICS - set(m)
    emb = _embedding_json(cli, measured)
    chains = emb["chains"]
    # One chain per logical qubit, disjoint, on the 2048 qubits of C16; their sizes add up.
    assert len(chains) == 16 and m["embedding_tries"] == 1
    qubits = [q for chain in chains.values() for q in chain]
    assert len(qubits) == len(set(qubits)) == m["physical_qubits"] == emb["physical_qubits"]
    assert all(0 <= q < 2048 for q in qubits)
    assert m["max_chain_length"] == max(len(c) for c in chains.values())
    # The embedding does not change what SA samples: the same seed gives the same reads.
    for key in ("success_probability", "best_total_delay", "optimal_total_delay", "logical_qubits"):
        assert m[key] == plain.data.metrics[key], key


def test_a_sampling_run_still_embeds(cli):
    res = cli(*SMALL, "solver.num_reads=100")  # qpu_emulator, embedding.measure left false
    assert res.returncode == 0, res.stderr[-2000:]
    (run,) = cli.runs()
    m = run.data.metrics
    assert run.data.tags["device_kind"] == "simulated" and run.data.tags["embedding_status"] == "ok"
    assert EMBEDDING_METRICS <= set(m), EMBEDDING_METRICS - set(m)
    assert {"embedding.json", "raw_samples.json.gz"} <= _artifacts(cli, run)
    emb = _embedding_json(cli, run)
    assert sum(len(c) for c in emb["chains"].values()) == m["physical_qubits"] >= m["logical_qubits"] == 16


def test_the_manoeuvre_model_on_a_small_component_skips_the_embedding(cli):
    """Component 31 of I_18 (7 flights, 12 conflicts): 183 logical qubits under
    exclusive_avoidance, which the default five 60 s minorminer tries on C16 spent minutes on
    before SA's seconds of work."""
    t0 = time.perf_counter()
    res = cli("model=exclusive_avoidance", "solver=sa", "instance.num_flights=7", "instance.num_conflicts=12")
    elapsed = time.perf_counter() - t0
    assert res.returncode == 0, res.stderr[-2000:]
    (run,) = cli.runs()
    m = run.data.metrics
    assert m["num_flights"] == 7 and m["num_conflicts"] == 12 and m["logical_qubits"] == 183
    assert run.data.tags["embedding_status"] == "skipped" and not EMBEDDING_METRICS & set(m)
    assert "embedding.json" not in _artifacts(cli, run)
    assert elapsed < 120, elapsed  # one 60 s try alone would be half of that


@pytest.mark.parametrize("name", REPORTING)
def test_the_experiments_that_report_sizes_ask_for_them(compose_cfg, name):
    cfg = compose_cfg([f"experiment={name}", "solver=sa"])
    assert cfg.embedding.measure is True
    validate(cfg)  # compare_targets with a logical solver are accepted there
    assert compose_cfg([]).embedding.measure is False


def test_compare_targets_of_a_logical_run_need_measure(compose_cfg, cli):
    cfg = compose_cfg(["solver=sa", "task.compare_targets=[pegasus_p16]"])
    with pytest.raises(UserError) as err:
        validate(cfg)
    assert "embedding.measure=true" in str(err.value) and "\n" not in str(err.value)
    validate(compose_cfg(["solver=sa", "task.compare_targets=[pegasus_p16]", "embedding.measure=true"]))
    validate(compose_cfg(["solver=qpu_emulator", "task.compare_targets=[pegasus_p16]"]))
    one_line_error(cli("solver=sa", "task.compare_targets=[pegasus_p16]"), "solver=sa", "embedding.measure=true")
