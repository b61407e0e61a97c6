"""The exact set of lengths that a curvature-bounded path between two poses can have.

Chen, Wang and Lu, *Elongation of Curvature-Bounded Path*, Theorem 1: with ``lm`` the
shortest length, the set is ``[lm, inf)`` unless the pair lies in nabla-O (shortest path
CSC, and none of O1..O5 holds), where it is ``[lm, l1] U [l2, inf)`` with

- ``l1 = max(len RLR^s, len LRL^s)`` (the shorter solutions of the CCC words), and
- ``l2 = min(lm + 2*pi*r, len RLR^l, len LRL^l, the other CSC lengths)``.

Three facts go beyond the paper's lemmas and are checked by this package's tests:

- in part of nabla-O the computed ``l1`` is not below ``l2`` (seen for LSL/RSR shortest
  paths, some with ``lm > 2*pi*r``, whose "short" CCC words then have an arc of at least
  pi, against the paper's Lemma 3); the gap is then empty and the set is ``[lm, inf)``.
  This is not proved here: it rests on [lm, l1] being reached by the arc family, and it
  is tested by construction. In 20,000 random pairs (goals within 4 radii) it fires on
  LSL and RSR shortest paths only (about 1.6% of pairs), and every length tried in
  ``(lm, l2)`` is built and verified (``test_no_gap_when_l1_is_not_below_l2``); on LSR/RSL
  it fired only inside the snapping window of tangent circles, where it was wrong (the set
  jumped to ``[lm, inf)`` and most of it could not be flown) until the goal was snapped to
  exact tangency (``planners.words.snap_centres``); the threshold sweep of
  ``tests/test_snapping.py`` builds every length of every set near every threshold;
- for coincident poses (which the paper excludes) the set is ``{0} U [2*pi*r, inf)``:
  ``lm = l1 = 0``, ``l2 = 2*pi*r``, region ``"nablaO"``;
- when ``l1`` and ``l2`` agree to ``1e-9 (1 + lm/r)`` relative, both short CCC words are
  the shortest path plus a loop (near-coincident poses, a few 1e-10 radii apart): ``lm`` is
  isolated and the set is ``{lm} U [l2, inf)``; the gap-free case needs ``l1 > l2`` beyond
  that tolerance (in random pairs it exceeds it by at least 3e-3 radii).

Membership (``s in fs``) allows ``MEMBER_TOL = 1e-12`` relative (to ``max(s, r)``) at
interval ends, to absorb the rounding of a length the caller computed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Optional, Sequence, Tuple

from .constants import MEMBER_TOL, REGIONS, TWIN_TIE, TWO_PI  # noqa: F401  (REGIONS: the names of FeasibleLengths.region)
from .dubins import best, candidates
from .pose import Pose, as_pose, check_radius
from .words import CCC_LABELS, CSC_LABELS, SNAP, centre_distances, relative



@dataclass(frozen=True)
class FeasibleLengths:
    """The feasible path lengths between two poses, in distance units.

    ``lm``, ``l1``, ``l2`` are the paper's quantities (``l1 = l2 = inf`` outside
    nabla-O, as the paper's Table 4 prints them). ``region`` is ``"CCC"`` (the shortest
    path is CCC), the first of ``"O1"``..``"O5"`` that holds, or ``"nablaO"``.
    ``intervals`` is the set as a sorted tuple of disjoint closed ``(lo, hi)`` pairs;
    the last ``hi`` is ``math.inf``.
    """

    lm: float
    l1: float
    l2: float
    region: str
    intervals: Tuple[Tuple[float, float], ...]
    radius: float

    @property
    def has_gap(self) -> bool:
        """True when some lengths above ``lm`` are infeasible."""
        return len(self.intervals) > 1

    def _tol(self, s: float) -> float:
        return MEMBER_TOL * max(abs(s), self.radius)

    def __contains__(self, s: object) -> bool:
        try:
            value = float(s)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            return False
        if math.isnan(value):
            return False
        tol = self._tol(value)
        return any(lo - tol <= value <= hi + tol for lo, hi in self.intervals)

    def clamp(self, s: float) -> float:
        """``s`` (a member, ``s in self``) moved onto the interval it belongs to: a length the
        membership tolerance accepts just outside an interval becomes that interval's end."""
        value = float(s)
        tol = self._tol(value)
        for lo, hi in self.intervals:
            if lo - tol <= value <= hi + tol:
                return min(max(value, lo), hi)
        raise ValueError(f"{value!r} is not a feasible length: the feasible lengths are {self.intervals}")

    def next_feasible(self, s: float) -> float:
        """The smallest feasible length ``>= s`` (``s`` itself when feasible)."""
        value = float(s)
        if math.isnan(value):
            raise ValueError("s must be a number, got NaN")
        tol = self._tol(value)
        for lo, hi in self.intervals:
            if value <= hi + tol:
                return lo if value < lo - tol else value
        raise AssertionError("the last interval is unbounded")  # pragma: no cover

    def prev_feasible(self, s: float) -> Optional[float]:
        """The largest feasible length ``<= s``, or ``None`` when ``s < lm``."""
        value = float(s)
        if math.isnan(value):
            raise ValueError("s must be a number, got NaN")
        tol = self._tol(value)
        below = None
        for lo, hi in self.intervals:
            if value >= lo - tol:
                below = value if value <= hi + tol else hi
        return below


class Analysis(NamedTuple):
    """A pose pair as the elongation needs it: its feasible set, the validated poses and
    radius, the goal in the start's frame at unit radius, the candidate words and the
    label of the shortest."""

    feasible: FeasibleLengths
    start: Pose
    goal: Pose
    radius: float
    normalised: Tuple[float, float, float]
    candidates: list
    shortest: str


def _analyse(start, goal, radius) -> Analysis:
    """Feasible set plus the normalised problem, for the elongation code."""
    s = as_pose(start, "start")
    g = as_pose(goal, "goal")
    r = check_radius(radius)
    X, Y, b = relative(s, g, r)
    cands = candidates(X, Y, b)
    label, (t, d, q) = best(cands)
    lm = t + d + q
    if lm == 0.0:  # coincident poses (to the words' SNAP)
        fs = FeasibleLengths(0.0, 0.0, TWO_PI * r, "nablaO", ((0.0, 0.0), (TWO_PI * r, math.inf)), r)
        return Analysis(fs, s, g, r, (X, Y, b), cands, label)
    lengths = {lab: sum(tpq) for lab, tpq in cands}
    # O1..O5 are closed sets; SNAP keeps a semicircle or a 4r straight that rounding left a
    # hair short inside them (the elongation strategies absorb that hair)
    if label in CCC_LABELS:
        region = "CCC"
    elif t >= math.pi - SNAP:
        region = "O1"
    elif q >= math.pi - SNAP:
        region = "O2"
    elif d >= 4.0 - SNAP:
        region = "O3"
    else:
        dr, dl = centre_distances(X, Y, b)
        region = "O4" if dr >= 4.0 - SNAP else "O5" if dl >= 4.0 - SNAP else "nablaO"
    if region != "nablaO":
        fs = FeasibleLengths(r * lm, math.inf, math.inf, region, ((r * lm, math.inf),), r)
        return Analysis(fs, s, g, r, (X, Y, b), cands, label)
    inf = math.inf

    def ccc(word: str, pick):
        pair = [lengths[word + sign] for sign in "+-" if word + sign in lengths]
        return pick(pair) if pair else inf

    l1 = max(ccc("LRL", min), ccc("RLR", min), lm)  # never below lm (rounding of equal lengths)
    # "the other CSC lengths" leave out lm itself; 1e-9 covers the SNAP of the words, so a
    # twin of the shortest path that differs only by a snapped sliver is not taken for l2
    tie = TWIN_TIE * (1.0 + lm)
    others = [lengths[lab] for lab in CSC_LABELS if lab in lengths and lengths[lab] > lm + tie]
    l2 = min([lm + TWO_PI, ccc("LRL", max), ccc("RLR", max)] + others)
    if l1 < l2 - tie:
        intervals = ((r * lm, r * l1), (r * l2, inf))
    elif l1 <= l2 + tie:
        # Both "short" CCC words are the shortest path plus a loop (seen for near-tangent
        # pairs a few 1e-7 radii apart): there is no pocket to deform in, lm is isolated.
        intervals = ((r * lm, r * lm), (r * l2, inf))
    else:
        intervals = ((r * lm, inf),)
    fs = FeasibleLengths(r * lm, r * l1, r * l2, "nablaO", intervals, r)
    return Analysis(fs, s, g, r, (X, Y, b), cands, label)


def feasible_lengths(start: Sequence[float], goal: Sequence[float], radius: float = 1.0) -> FeasibleLengths:
    """The set of lengths of curvature-bounded paths from ``start`` to ``goal``.

    Poses are ``(x, y, theta)`` in distance units and radians; ``radius`` is the minimum
    turning radius. See the module docstring for the theory and its two extensions.
    """
    return _analyse(start, goal, radius).feasible

