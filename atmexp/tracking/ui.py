"""``make ui``: print the address of every experiment's runs table, then serve the MLflow UI.

MLflow's own ``mlflow ui`` prints only the server's address, and MLflow 3 opens an experiment on
its GenAI overview ("Send your first trace") until the browser is switched to *Model training*
(the switch at the top of the left sidebar; tagging the experiment ``mlflow.experimentKind`` does
not change that, checked in headless Chromium). A runs-table address opens the runs table in
either mode, so this prints ``<name>: http://host:port/#/experiments/<id>/runs`` for every
experiment of the store and then hands over to ``mlflow ui`` with the same store, host and port.

    python -m atmexp.tracking.ui --backend-store-uri sqlite:////abs/outputs/mlflow.db [--host H] [--port P]
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def runs_urls(uri: str, base: str) -> list[tuple[str, str]]:
    """(experiment name, runs-table URL) for every active experiment of the store."""
    from mlflow.tracking import MlflowClient

    from atmexp.tracking.store import retry

    client = MlflowClient(tracking_uri=uri)
    return [
        (exp.name, f"{base.rstrip('/')}/#/experiments/{exp.experiment_id}/runs")
        for exp in retry(client.search_experiments)
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m atmexp.tracking.ui", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--backend-store-uri", required=True)
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=5000)
    args = ap.parse_args(argv)
    from atmexp.tracking.store import sqlite_path

    db = sqlite_path(args.backend_store_uri)
    base = f"http://{args.host}:{args.port}"
    if db is not None and not db.is_file():
        print(f"no runs yet: {db} does not exist (make run records the first)", flush=True)
    else:
        print(f"MLflow UI at {base}; the runs table of each experiment:", flush=True)
        for name, url in runs_urls(args.backend_store_uri, base):
            print(f"  {name}: {url}", flush=True)
    mlflow = Path(sys.executable).with_name("mlflow")
    cmd = [
        str(mlflow),
        "ui",
        "--backend-store-uri",
        args.backend_store_uri,
        "--host",
        args.host,
        "--port",
        str(args.port),
    ]
    os.execv(cmd[0], cmd)
    return 0  # not reached


if __name__ == "__main__":
    raise SystemExit(main())
