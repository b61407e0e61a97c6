"""Exact planning for curvature-bounded (Dubins) vehicles."""
from .pose import Pose
from .path import Path, Segment
from .dubins import dubins_paths, shortest_path, shortest_length
from .verify import verify_path
from .feasible import FeasibleLengths, feasible_lengths
from .elongation import InfeasibleLengthError, elongate
