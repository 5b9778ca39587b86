"""Benchmark: how soon a cached single run starts its first stage.

Usage::

    python bench/bench_startup.py [--repeat 5] [--json] [-- extra overrides ...]

Runs ``atmexp`` on the default instance once to fill the stage cache, then ``--repeat`` times more,
each a fresh process, and reads the time from just before the process is started to

- the first stage's start (the pipeline's ``stage instance started`` debug line, enabled with
  ``hydra.verbose=atmexp.tasks.pipeline``; Hydra's log lines carry millisecond timestamps),
- the run's end (``run … FINISHED``) and the process's exit.

For scale, in the same run: a bare ``python -c pass`` and ``python -c "import atmexp.cli"``
(the command's own imports), each the fastest of ``--repeat``. Reported: the medians and the
minima, the machine, the overrides used (default ``solver.num_reads=1000``: the sampling is not
what this measures). Goal: first stage within 2 s on 2 cores.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from bench_emulator import cpu_model  # noqa: E402  (one way to name the CPU in every bench)

BIN = Path(sys.executable).parent
LINE = re.compile(r"\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3})\]\[([^\]]+)\]\[(\w+)\] - (.*)")


def timed(cmd: list[str]) -> tuple[float, str, float]:
    t0 = time.time()
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({res.returncode}):\n{res.stderr[-2000:]}")
    return t0, res.stdout + res.stderr, time.time() - t0


def offsets(t0: float, output: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for line in output.splitlines():
        m = LINE.match(line)
        if not m:
            continue
        at = datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S,%f").timestamp() - t0
        text = m.group(4)
        if "first_stage_s" not in out and text.startswith("stage ") and text.endswith(" started"):
            out["first_stage_s"] = at
        if text.startswith("run ") and text.endswith(" FINISHED"):
            out["finished_s"] = at
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("overrides", nargs="*", default=["solver.num_reads=1000"])
    args = ap.parse_args()
    cmd = [str(BIN / "atmexp"), "hydra.verbose=atmexp.tasks.pipeline", *args.overrides]
    timed(cmd)  # fills the stage cache (and numba's)
    runs = []
    for _ in range(args.repeat):
        t0, output, wall = timed(cmd)
        got = offsets(t0, output)
        if "first_stage_s" not in got:
            raise SystemExit("no 'stage … started' line in the run's log: is hydra.verbose honoured?")
        runs.append({**got, "exit_s": wall})
    bare = min(timed([sys.executable, "-c", "pass"])[2] for _ in range(args.repeat))
    imports = min(timed([sys.executable, "-c", "import atmexp.cli"])[2] for _ in range(args.repeat))
    summary = {
        k: {"median": statistics.median(r[k] for r in runs), "min": min(r[k] for r in runs)}
        for k in ("first_stage_s", "finished_s", "exit_s")
        if all(k in r for r in runs)
    }
    out = {
        "overrides": args.overrides,
        "repeat": args.repeat,
        "runs": runs,
        **summary,
        "python_bare_s": bare,
        "import_atmexp_cli_s": imports,
        "machine": {"cpu": cpu_model(), "cores": os.cpu_count(), "python": platform.python_version()},
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"machine: {out['machine']}; overrides {' '.join(args.overrides)}; {args.repeat} cached runs")
    for k, v in summary.items():
        print(f"  {k:<14} median {v['median']:.2f} s  (min {v['min']:.2f} s)")
    print(f"  for scale: python -c pass {bare:.2f} s; python -c 'import atmexp.cli' {imports:.2f} s")
    print(f"first stage within 2 s: {summary['first_stage_s']['median'] <= 2.0}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
