"""Numbers every planner shares: 2 pi, the region names and the tolerances of ties.

The words' own snapping (``SNAP``, ``STRAIGHT_SNAP``) is described with them, in
:mod:`planners.words`; the length tolerances of answers live here so that the scalar and
batched code, and the tests, cannot drift apart.
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi
REGIONS = ("CCC", "O1", "O2", "O3", "O4", "O5", "nablaO")  # feasible-set regions, the paper's names
SHORTEST_TIE = 1e-12  # relative to 1 + length (radii): two words this close are equally short
# relative to 1 + lm (radii): a CSC this close to lm is the shortest path's twin (snapped sliver),
# and l1, l2 this close are equal
TWIN_TIE = 1e-9
# radians: a CCC solution with an arc this small and a length within TWIN_TIE of lm + 2 pi
# is the shortest path plus a full loop (circles a hair from tangent or coincident leave
# arcs of about half their distance from it: up to ~5e-7 at the 1e-6 where this was seen)
LOOP_ARC = 1e-6
MEMBER_TOL = 1e-12  # relative to max(s, r): a length this close to an interval end is in the set
LENGTH_TOL = 1e-12  # relative to max(length, r): what counts as "exactly" a requested length
# the longest path elongate (scalar and batched, and the schedules through it) builds, as a
# multiple of the problem's scale max(radius, |x|, |y|) (planners.pose.problem_scale). Its
# extra length goes into straights (two anti-parallel ones of L/2 each, around a
# semicircle), which float64 holds only to their ulp: the end misses the goal by about
# 5.7e-16 L (measured on 1,200 random pairs over scales 1e-3..1e6: worst 5.7e-11 of the
# scale at L = 1e5 scale, 5.7e-10 at 1e6, 5.5e-9 at 1e7), past verify_path's 1e-9 of the
# scale from L ~ 1.8e6 scale on. 1e5 keeps a margin of 18 below it.
MAX_LENGTH_RATIO = 1e5
