"""Figures redrawn on a sweep's parent run from its children, one per ``aggregate.figure``.

A figure is a function registered in :data:`FIGURES` by the module of its family (``instances``:
the study's Figs. 2–7; ``exact``: Figs. 8–11; ``annealing``: Figs. 12–16 and Tables I–II;
``compare``: encodings, models and solvers side by side; ``schedules``: pauses and reverse
anneals). It takes the FINISHED child rows (params and metrics by name), keyword-only the study's
published statistics, the experiment's ``aggregate.options``, a ``fetch(run_id, path)`` for child
artifacts (None when missing) and the PNG path, and returns a :class:`FigureResult`. The numbers it
draws come from :mod:`atmexp.metrics.tables`.

The family modules import matplotlib in their functions, not at import: the registry imports them
to check ``aggregate.figure`` before a sweep starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from atmexp.registry import Registry

FIGURES = Registry("figure", key="aggregate.figure", packages=("atmexp.plots.aggregate",))


@dataclass(frozen=True)
class FigureResult:
    """The PNG, rows beside the study's numbers (``comparison_with_study.csv``), summary metrics for
    the parent run, and further tables (``<name>.csv``)."""

    png: Path
    comparison: list[dict] = field(default_factory=list)
    metrics: dict[str, float] = field(default_factory=dict)
    tables: dict[str, list[dict]] = field(default_factory=dict)
