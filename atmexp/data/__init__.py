"""Trajectories: the TrajDataV2 reader and writer, the synthetic-day generator, the geometry of
points on the sphere (:mod:`.geodesy`) and the study's published numbers (:mod:`.study`)."""

from atmexp.data.trajdata import ReadReport, read_trajdata, write_trajdata
from atmexp.data.trajectories import Trajectories

__all__ = ["ReadReport", "Trajectories", "read_trajdata", "write_trajdata"]
