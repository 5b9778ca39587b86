"""Conflicts: raw detection of close trajectory-point pairs and their clustering."""

from atmexp.conflicts.cluster import RULES, Conflicts, cluster_conflicts
from atmexp.conflicts.detect import RawConflicts, detect_raw_conflicts

__all__ = ["RULES", "Conflicts", "RawConflicts", "cluster_conflicts", "detect_raw_conflicts"]
