"""The exact set of lengths that a curvature-bounded path between two poses can have.

Chen, Wang and Lu, *Elongation of Curvature-Bounded Path*, Theorem 1: with ``lm`` the
shortest length, the set is ``[lm, inf)`` unless the pair lies in nabla-O (shortest path
CSC, and none of O1..O5 holds), where it is ``[lm, l1] U [l2, inf)`` with

- ``l1 = max(len RLR^s, len LRL^s)`` (the shorter solutions of the CCC words), and
- ``l2 = min(lm + 2*pi*r, len RLR^l, len LRL^l, the other CSC lengths)``.

Four facts go beyond the paper's lemmas and are checked by this package's tests:

- an LSL or RSR shortest path whose two arcs add up to at least pi (neither of them a
  major arc, so the pair is in the paper's nabla-O) turns its heading monotonically through
  pi: it has anti-parallel tangents, and by the paper's own Lemma 1 every length ``>= lm``
  is feasible. The set is ``[lm, inf)``, not the gap of Theorem 1 (for these pairs the
  computed ``l1`` is not below ``l2``, against the paper's Lemma 3). In 40,000 random pairs
  (goals within 4 radii) the computed ``l1 >= l2`` holds exactly for these pairs, and
  ``test_no_gap_when_l1_is_not_below_l2`` builds lengths spread over ``(lm, l2)``. Where
  ``l1 >= l2`` (to ``1e-9 (1 + lm/r)``) in any other pair, ``[lm, l1] U [l2, inf)`` is
  ``[lm, inf)`` too;
- a CCC solution with an arc of at most ``LOOP_ARC = 1e-6`` rad and a length within
  ``1e-9 (1 + lm/r)`` of ``lm + 2*pi*r`` is the shortest path plus a full loop (goal
  circles a hair, 2e-10 .. 1e-6 radii, from tangent or coincident, outside the snapping
  window: a zero arc of the shortest path became 2 pi). It stands for ``lm`` as its word's
  short solution, and the word's long one is its other solution (or ``lm + 2*pi*r``):
  taken for ``l1`` it set ``l1 ~ lm + 2*pi*r >= l2``, and the set read ``[lm, inf)`` where
  nothing in ``(lm, l2)`` but a sliver at ``lm`` can be flown. So the first interval of
  such pairs is ``[lm, lm]`` (a sliver of about 1e-10 radii is lost); the sweeps of
  ``tests/test_snapping.py`` build every length of every set near every threshold;
- for coincident poses (which the paper excludes) the set is ``{0} U [2*pi*r, inf)``:
  ``lm = l1 = 0``, ``l2 = 2*pi*r``, region ``"nablaO"``;
- near-coincident poses (a few 1e-10 radii apart) have both short CCC solutions loops of
  the shortest path: ``l1 = lm``, ``lm`` is isolated and the set is ``{lm} U [l2, inf)``.

Membership (``s in fs``) allows ``MEMBER_TOL = 1e-12`` relative (to ``max(s, r)``) at
interval ends, to absorb the rounding of a length the caller computed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Optional, Sequence, Tuple

from .constants import LOOP_ARC, MEMBER_TOL, REGIONS, TWIN_TIE, TWO_PI  # noqa: F401  (REGIONS: the names of FeasibleLengths.region)
from .dubins import best, candidates
from .pose import Pose, as_pose, check_radius, check_reach, is_real, real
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
        # anything but a real number within the float range (a string, None, 10**400) is
        # not a length of the set
        if not is_real(s):
            return False
        value = float(s)  # type: ignore[arg-type]
        if math.isnan(value):
            return False
        tol = self._tol(value)
        return any(lo - tol <= value <= hi + tol for lo, hi in self.intervals)

    def clamp(self, s: float) -> float:
        """``s`` (a member, ``s in self``) moved onto the interval it belongs to: a length the
        membership tolerance accepts just outside an interval becomes that interval's end."""
        value = real(s, "s")
        tol = self._tol(value)
        for lo, hi in self.intervals:
            if lo - tol <= value <= hi + tol:
                return min(max(value, lo), hi)
        raise ValueError(f"{value!r} is not a feasible length: the feasible lengths are {self.intervals}")

    def next_feasible(self, s: float) -> float:
        """The smallest feasible length ``>= s`` (``s`` itself when feasible)."""
        value = real(s, "s")
        if math.isnan(value):
            raise ValueError("s must be a number, got NaN")
        tol = self._tol(value)
        for lo, hi in self.intervals:
            if value <= hi + tol:
                return lo if value < lo - tol else value
        raise AssertionError("the last interval is unbounded")  # pragma: no cover

    def prev_feasible(self, s: float) -> Optional[float]:
        """The largest feasible length ``<= s``, or ``None`` when ``s < lm``."""
        value = real(s, "s")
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


def analyse(start: Sequence[float], goal: Sequence[float], radius: float = 1.0) -> Analysis:
    """The pair as :mod:`planners.elongation` needs it (:class:`Analysis`): the feasible set
    of :func:`feasible_lengths` plus the checked poses and radius, the goal in the start's
    frame at unit radius and the candidate words. Raises ``ValueError`` as
    :func:`feasible_lengths` does."""
    s = as_pose(start, "start")
    g = as_pose(goal, "goal")
    r = check_radius(radius)
    check_reach(s, g, r)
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

    # "the other CSC lengths" leave out lm itself; 1e-9 covers the SNAP of the words, so a
    # twin of the shortest path that differs only by a snapped sliver is not taken for l2
    tie = TWIN_TIE * (1.0 + lm)
    loop = lm + TWO_PI

    words = dict(cands)

    def is_loop(label: str) -> bool:
        # an arc of ~0 and a length of lm + 2 pi: the shortest path plus a full loop
        return min(words[label]) <= LOOP_ARC and abs(lengths[label] - loop) <= tie

    def ccc(word: str) -> Tuple[float, float]:
        """The word's short and long lengths. At circles a hair from tangent or coincident
        a solution can be the shortest path plus a full loop (an arc of ~0, the length
        lm + 2 pi: a zero arc of the shortest path became 2 pi, or the middle circle's loop
        shows). In the exact geometry that solution is the shortest path itself (the short
        one) or its loop (the long one), so it stands for lm as the short one, and the long
        one is the other solution if that is not lm too, else lm + 2 pi. Taken for a
        pocket's end it set l1 to lm + 2 pi (the paper's Lemma 3 has l1 < lm + 2 pi) and
        the gap vanished, although no path between lm and l2 could be flown."""
        labels = [word + sign for sign in "+-" if word + sign in lengths]
        if not labels:
            return inf, inf
        pair = [lengths[label] for label in labels]
        if not any(is_loop(label) for label in labels):
            return min(pair), max(pair)
        longer = [lengths[label] for label in labels if lengths[label] > lm + tie and not is_loop(label)]
        return lm, max(longer, default=loop)

    lrl, rlr = ccc("LRL"), ccc("RLR")
    l1 = max(lrl[0], rlr[0], lm)  # never below lm (rounding of equal lengths)
    others = [lengths[lab] for lab in CSC_LABELS if lab in lengths and lengths[lab] > lm + tie]
    l2 = min([loop, lrl[1], rlr[1]] + others)
    # An LSL/RSR shortest path whose arcs add up to pi or more turns its heading through pi:
    # it has anti-parallel tangents, so every length >= lm is flown (the paper's Lemma 1),
    # although no single arc is a major one (O1, O2) and Theorem 1 would put a gap there.
    parallel = label in ("LSL", "RSR") and t + q >= math.pi - SNAP
    # otherwise the paper's [lm, l1] U [l2, inf), which is [lm, inf) when l1 >= l2 (to the tie)
    intervals = ((r * lm, r * l1), (r * l2, inf)) if not parallel and l1 < l2 - tie else ((r * lm, inf),)
    fs = FeasibleLengths(r * lm, r * l1, r * l2, "nablaO", intervals, r)
    return Analysis(fs, s, g, r, (X, Y, b), cands, label)


def feasible_lengths(start: Sequence[float], goal: Sequence[float], radius: float = 1.0) -> FeasibleLengths:
    """The set of lengths of curvature-bounded paths from ``start`` to ``goal``.

    Poses are ``(x, y, theta)`` in distance units and radians; ``radius`` is the minimum
    turning radius. See the module docstring for the theory and its two extensions.
    """
    return analyse(start, goal, radius).feasible
