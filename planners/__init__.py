"""Exact planning for curvature-bounded (Dubins) vehicles.

Lengths are in distance units, angles in radians counter-clockwise from +x; a pose is
``(x, y, theta)``; ``radius`` is the minimum turning radius.
"""

from .assignment import Assignment, assign_slots
from .dubins import dubins_paths, shortest_length, shortest_path
from .elongation import elongate
from .errors import InfeasibleLengthError
from .feasible import FeasibleLengths, feasible_lengths
from .path import Path, Segment
from .pose import Pose
from .schedule import Schedule, schedule_arrival, schedule_at
from .separation import Separation, min_separation
from .verify import verify_path

__all__ = [
    "Assignment",
    "Schedule",
    "Separation",
    "assign_slots",
    "schedule_arrival",
    "schedule_at",
    "FeasibleLengths",
    "InfeasibleLengthError",
    "Path",
    "Pose",
    "Segment",
    "dubins_paths",
    "elongate",
    "feasible_lengths",
    "min_separation",
    "shortest_length",
    "shortest_path",
    "verify_path",
]
