"""What every figure shares: matplotlib's Agg backend, the style of the study's published numbers,
and writing a PNG atomically."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from atmexp.atomic import atomic_path  # noqa: E402

STUDY_STYLE = dict(color="0.45", linestyle="--", marker="s", markersize=4, label="study (published)")


def save(fig, path: Path) -> Path:
    """Write ``fig`` to ``path`` via a temporary file, so no half-written PNG is left behind."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_path(path, what="figure") as tmp:
            fig.savefig(tmp, dpi=130, bbox_inches="tight", format="png")
    finally:
        plt.close(fig)
    return path
