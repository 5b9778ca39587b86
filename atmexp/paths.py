"""Where atmexp finds its configs and writes its outputs."""

from __future__ import annotations

import os
from pathlib import Path


def project_root() -> Path:
    """The checkout that holds ``conf/`` (``ATMEXP_HOME`` overrides); outputs live under it."""
    env = os.environ.get("ATMEXP_HOME")
    if env:
        return Path(env).resolve()
    here = Path(__file__).resolve().parents[1]
    if (here / "conf").is_dir():
        return here
    return Path.cwd().resolve()


def config_dir() -> Path:
    return project_root() / "conf"
