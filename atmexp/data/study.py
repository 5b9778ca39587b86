"""The study's published numbers for its day (``data/paper_statistics.json``): its flights, raw
and clustered conflicts and conflict graph by d_max, its embedding tables and annealing set-up.
The synthetic day is calibrated against them and the figures draw them beside ours.

>>> study_statistics()["flights"]
984
"""

from __future__ import annotations

import json
from functools import lru_cache

from atmexp.paths import project_root

#: Where the numbers are, relative to the project root.
STUDY_STATISTICS = "data/paper_statistics.json"


@lru_cache(maxsize=1)
def study_statistics() -> dict:
    """The study's published statistics, as stored in ``data/paper_statistics.json``."""
    return json.loads((project_root() / STUDY_STATISTICS).read_text())
