"""Run names a person can read in the MLflow runs table.

A job is named after its own overrides in short form (``delay_step=3 num_reads=100``): each key
shortened to its last dotted part, or to as many trailing parts as keep it apart from the run's
other keys (``solver.seed=1 embedding.seed=2``). In a sweep only the swept keys name a job, so the
names differ exactly where the jobs do. A sweep's parent is named after its experiment, or else
after its swept overrides, and the time it started.

>>> job_run_name(["experiment=fig14", "embedding.chain_strength=0.5", "embedding.seed=3"],
...              swept=["embedding.chain_strength", "embedding.seed"])
'chain_strength=0.5 seed=3'
>>> short_overrides(["solver.seed=1", "embedding.seed=2", "solver.num_reads=100"])
'solver.seed=1 embedding.seed=2 num_reads=100'
>>> swept_keys(["solver.num_reads=100,200", "task.compare_targets=[a,b]", "experiment=x"], {"embedding.seed": "range(3)"})
['solver.num_reads', 'embedding.seed']
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from datetime import datetime

#: ``tracking.experiment`` when no experiment sets one (conf/schema); a sweep under it is named
#: after its overrides.
DEFAULT_EXPERIMENT = "atmexp"


def _split(override: str) -> tuple[str, str]:
    key, _, value = override.lstrip("+~").partition("=")
    return key, value


def _short_keys(keys: Sequence[str]) -> dict[str, str]:
    """{key: the shortest trailing dotted part that no other key of ``keys`` ends with}."""
    out = {}
    for key in keys:
        parts = key.split(".")
        for k in range(1, len(parts) + 1):
            short = ".".join(parts[-k:])
            if not any(other != key and (other == short or other.endswith("." + short)) for other in keys):
                break
        out[key] = short
    return out


def short_overrides(overrides: Iterable[str]) -> str:
    """Hydra overrides (``a.b=1``) in short form, space-separated, in the order given."""
    pairs = [_split(o) for o in overrides if not o.startswith("~")]
    short = _short_keys([k for k, _ in pairs])
    return " ".join(f"{short[k]}={v}" for k, v in pairs)


def _top_level_comma(value: str) -> bool:
    """A comma outside brackets and quotes: ``1,2`` sweeps, ``[1,2]`` is one list value."""
    depth, quote = 0, ""
    for ch in value:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == "," and depth == 0:
            return True
    return False


def swept_keys(overrides: Sequence[str], sweeper_params: dict | None) -> list[str]:
    """Keys whose override lists several values (``a=1,2``, ``range(…)``, ``choice(…)``), then the
    sweeper's declared parameters."""
    keys = []
    for o in overrides:
        key, value = _split(o)
        if _top_level_comma(value) or value.startswith(("range(", "choice(", "glob(", "interval(", "tag(")):
            keys.append(key)
    keys.extend(k for k in (sweeper_params or {}) if k not in keys)
    return keys


def job_run_name(overrides: Sequence[str], *, swept: Sequence[str] = (), fallback: str = "run") -> str:
    """A job's run name: its overrides of the ``swept`` keys (all its overrides when none of them
    is swept), or ``fallback`` when it has none."""
    chosen = [o for o in overrides if _split(o)[0] in set(swept)] if swept else []
    return short_overrides(chosen or overrides) or fallback


def experiment_override(overrides: Iterable[str]) -> str | None:
    """The name given by ``experiment=NAME`` (or ``+experiment=NAME``), if any."""
    for o in overrides:
        key, value = _split(o)
        if key == "experiment" and value:
            return value
    return None


def sweep_run_name(
    overrides: Sequence[str], *, swept: Sequence[str], experiment: str | None, started: datetime | None = None
) -> str:
    """A sweep parent's name: the experiment's (``experiment=``, else a tracking experiment other
    than the default), else its swept overrides, then the start time."""
    when = (started or datetime.now()).strftime("%Y-%m-%d %H:%M:%S")
    what = experiment_override(overrides) or experiment
    if not what:
        swept_overrides = [o for o in overrides if _split(o)[0] in set(swept)]
        what = short_overrides(swept_overrides or overrides) or "sweep"
    return f"{what} · {when}"
