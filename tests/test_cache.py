"""The stage cache: a repeated run reuses its embedding; concurrent writers and killed writers
never leave an entry that is partial or wrong."""

from __future__ import annotations

import multiprocessing as mp
import os
import pickle

import numpy as np
import pytest
from conftest import FAST
from mlflow.tracking import MlflowClient

from atmexp.cache import DiskCache

KEY = {"what": "a large value", "n": 200_000}


def _expected() -> np.ndarray:
    return np.arange(KEY["n"], dtype=np.int64) * 7


def _writer(root: str, barrier) -> None:
    barrier.wait()  # every writer computes and stores the same key at once
    DiskCache(root).get_or_compute("test", KEY, _expected)


def _killed_writer(root: str) -> None:
    import atmexp.cache as cache_module

    def dump_half_then_die(value, fh, protocol=None):
        fh.write(pickle.dumps(value, protocol=protocol)[:1000])
        fh.flush()
        os._exit(9)  # as a SIGKILL would: no cleanup runs

    cache_module.pickle.dump = dump_half_then_die
    DiskCache(root).put("test", DiskCache(root).key("test", KEY), _expected())


def test_concurrent_writers_leave_one_complete_entry(tmp_path):
    ctx = mp.get_context("spawn")
    barrier = ctx.Barrier(4)
    procs = [ctx.Process(target=_writer, args=(str(tmp_path), barrier)) for _ in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
        assert p.exitcode == 0
    cache = DiskCache(tmp_path)
    value, hit = cache.get_or_compute("test", KEY, lambda: None)
    assert hit and np.array_equal(value, _expected())
    entries = list((tmp_path / "test").rglob("*"))
    assert [e.name for e in entries if e.is_file()] == [f"{cache.key('test', KEY)}.pkl"]


def test_killed_writer_leaves_no_entry(tmp_path):
    proc = mp.get_context("spawn").Process(target=_killed_writer, args=(str(tmp_path),))
    proc.start()
    proc.join(120)
    assert proc.exitcode == 9
    cache = DiskCache(tmp_path)
    assert cache.get("test", cache.key("test", KEY)) is None
    # The half-written temporary file is not an entry; the next run computes and stores it.
    value, hit = cache.get_or_compute("test", KEY, _expected)
    assert not hit and np.array_equal(value, _expected())
    assert cache.get("test", cache.key("test", KEY)) is not None


@pytest.mark.slow  # over 25 s on 2 cores; run by make test-all
def test_repeated_run_hits_the_embedding_cache(cli, tmp_path):
    cache = tmp_path / "cache"
    for _ in range(2):
        res = cli(*FAST, f"cache_dir={cache}", "embedding.tries=3")
        assert res.returncode == 0, res.stderr[-2000:]
    client = MlflowClient(cli.uri)
    first, second = sorted(cli.runs(), key=lambda r: r.info.start_time)
    assert first.data.tags["embedding_cache"] == "miss"
    assert second.data.tags["embedding_cache"] == "hit"
    assert second.data.metrics["physical_qubits"] == first.data.metrics["physical_qubits"]

    def embedding(run):
        return open(
            client.download_artifacts(run.info.run_id, "embedding.json", str(tmp_path / run.info.run_id))
        ).read()

    (tmp_path / first.info.run_id).mkdir()
    (tmp_path / second.info.run_id).mkdir()
    assert embedding(first) == embedding(second)
