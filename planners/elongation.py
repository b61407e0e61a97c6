"""Paths of exactly a prescribed length between two poses.

Strategies, tried in this order (each returns a path whose length is exact by
construction or by a root verified to 1e-12); 2 and 3 and the loop are the path surgery
of :mod:`planners.surgery`, 4 is this module's own:

1. the shortest path itself, for ``length == lm``;
2. **stretch**: a path with an arc of at least pi (a major arc, or a full loop) has two
   anti-parallel tangents; a semicircle of it is moved out along them on two straights of
   length ``lambda``, adding ``2 * lambda`` (paper, Lemma 1 and Fig. 8). Used for the
   shortest path in O1/O2 and CCC, for the path realising ``l2`` in nabla-O, and for the
   shortest path plus a full loop (any ``length >= lm + 2*pi*r``);
3. **bump**: a straight takes an ``L_phi R_2phi L_phi`` detour of chord ``4 r sin(phi)``;
   on a straight of ``>= 4r`` it is stretched once ``phi`` reaches pi/2, so any extra length
   fits (paper, Lemma 2, region O3); on a shorter straight ``d`` it adds up to
   ``4 r asin(d / 4r) - d`` (for a goal straight ahead that is all of ``[lm, l1]``);
4. **arc family**: an arc ``C_t`` (either direction) is prepended at the start, or
   appended at the goal, and the rest is joined by a Dubins word; its length
   ``r*t + L_word(t)`` is continuous in ``t`` except where the word stops existing or an arc
   wraps through 2*pi. A sign change on a grid of ``t`` is refined by bisection and the
   resulting path is kept only if its length is right; this covers ``[lm, l1]`` in
   nabla-O and ``[lm, lm + 2*pi*r]`` elsewhere (checked by the tests).
"""

from __future__ import annotations

import functools
import math
from typing import List, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import batch
from .constants import LENGTH_TOL, MAX_LENGTH_RATIO, TWO_PI
from .dubins import build_path
from .errors import InfeasibleLengthError
from .feasible import Analysis, FeasibleLengths, analyse
from .kinematics import advance, arc_step
from .path import Path, trusted_segment
from .pose import Pose, check_length, problem_scale
from .surgery import bump, bump_fits, stretch, stretchable, stretches_exactly, with_loop
from .verify import verify_path
from .words import LABELS, SNAP, canonical_goal, relative, word_param, word_params

# in radii: a first interval [lm, l1] this narrow is built to SNAP * r (its nearer end is
# at most SNAP away); near-coincident poses have first intervals a hair wider than SNAP
SLIVER = 2.0 * SNAP
_GRID = 64  # samples of the arc angle t in [0, 2*pi] per family


# ----- the arc family -------------------------------------------------------------------

_FAMILIES = (("start", "L"), ("start", "R"), ("goal", "L"), ("goal", "R"))
_OPPOSITE = {"L": "R", "R": "L"}


class _Family(NamedTuple):
    """The paths ``C_t`` + word: an arc of ``t`` radians turning ``kind`` taken at the start
    (``where="start"``) or just before the goal, the rest joined by a Dubins word."""

    start: Pose
    goal: Pose
    r: float
    where: str
    kind: str

    def moved(self, t: float) -> Tuple[Pose, Pose]:
        """The (start, goal) pair that the Dubins word joins once the arc C_t is taken off."""
        start, goal, r = self.start, self.goal, self.r
        if self.where == "start":
            return Pose(*advance(start.x, start.y, start.theta, self.kind, t * r, r)), goal
        # drive backwards from the goal: reversed heading, opposite turn
        x, y, th = advance(goal.x, goal.y, goal.theta + math.pi, _OPPOSITE[self.kind], t * r, r)
        return start, Pose(x, y, th - math.pi)

    def words(self, t: float) -> dict:
        """Every Dubins word's (t, p, q) once the arc C_t is taken off, unsnapped, so that a
        family's length is continuous in ``t`` and its roots exact."""
        return word_params(*relative(*self.moved(t), self.r, snap=0.0), snap=0.0)

    def word(self, label: str, t: float):
        """``words(t)[label]``, computing only that word."""
        return word_param(label, *relative(*self.moved(t), self.r, snap=0.0), snap=0.0)

    def value(self, label: str, t: float, target: float) -> Optional[float]:
        """Length (radii) of the family's path with word ``label`` at ``t``, minus ``target``."""
        tpq = self.word(label, t)
        return None if tpq is None else t + sum(tpq) - target

    def path(self, label: str, t: float, tpq) -> Path:
        a, _ = self.moved(t)
        word = build_path(a, self.r, label[:3], tpq, simplify=False)
        arc = (trusted_segment(self.kind, t * self.r, self.r),)
        segs = arc + word.segments if self.where == "start" else word.segments + arc
        return Path(self.start, self.r, segs).simplified()


def _continuous(p: Tuple[float, float, float], q: Tuple[float, float, float]) -> bool:
    return all(abs(u - v) < math.pi for u, v in zip(p, q))


def _grid() -> List[float]:
    # uniform in [0, 2*pi], denser near both ends where narrow intervals [lm, l1] are reached
    ends = [10.0**-j for j in range(1, 13)]
    uniform = [TWO_PI * k / _GRID for k in range(_GRID + 1)]
    return sorted(set(uniform + ends + [TWO_PI - e for e in ends]))


_T_GRID = _grid()


class _Grid(NamedTuple):
    """What the arc families of one pair are on the grid of ``t``, whatever length is asked:
    each family's words at every grid point, and the continuous parts of the cells where a
    word breaks (filled in as they are needed)."""

    families: Tuple[Tuple[_Family, list], ...]
    parts: dict  # (family index, label, cell) -> the cell's continuous parts


@functools.lru_cache(maxsize=8)
def _grid_of(key: Tuple[str, ...], start: Pose, goal: Pose, r: float) -> _Grid:
    # keyed on the floats' bits (``key``), so that 0.0 and -0.0 are two pairs; a few pairs are
    # kept because elongate is asked many lengths of one pair (elongations, the searches)
    del key
    families = tuple(
        (fam, [fam.words(t) for t in _T_GRID]) for fam in (_Family(start, goal, r, w, k) for w, k in _FAMILIES)
    )
    return _Grid(families, {})


def _words_on_grid(start: Pose, goal: Pose, r: float) -> _Grid:
    return _grid_of(tuple(float(v).hex() for v in (*start, *goal, r)), start, goal, r)


def _scan(grid_words: _Grid, target: float):
    """The arc families on the grid of ``t``: the cells where a word's length crosses
    ``target`` (radii), and those where a word breaks (ends, or wraps through 2 pi)."""
    grid = _T_GRID
    crossings: List[Tuple[float, _Family, str, float, float]] = []
    breaks: List[Tuple[int, _Family, str, int]] = []
    for index, (fam, rows) in enumerate(grid_words.families):
        for label in rows[0]:
            values = [None if row[label] is None else t + sum(row[label]) - target for t, row in zip(grid, rows)]
            linked = [
                values[k] is not None and values[k + 1] is not None and _continuous(rows[k][label], rows[k + 1][label])
                for k in range(len(grid) - 1)
            ]
            for k, ok in enumerate(linked):
                a, b = values[k], values[k + 1]
                if ok and a is not None and b is not None and (a == 0.0 or a * b < 0.0):  # ok: both are numbers
                    crossings.append((grid[k], fam, label, grid[k], grid[k + 1]))
                elif not ok and (values[k] is not None or values[k + 1] is not None):
                    breaks.append((index, fam, label, k))
    crossings.sort(key=lambda item: item[0])
    return crossings, breaks


def _arc_family_roots(start: Pose, goal: Pose, r: float, length: float, tol: float) -> List[Path]:
    """Paths of the arc families whose length is ``length``, one per sign change on the
    grid. The grid is evaluated in arrays (:mod:`planners.batch`'s words, which snap: they
    only pick the cells) and each root is refined unsnapped by false position; a root that
    does not reach ``tol`` is left out (these are alternatives to :func:`elongate`'s path)."""
    target = length / r
    t = np.array(_T_GRID)
    paths = []
    for where, kind in _FAMILIES:
        fam = _Family(start, goal, r, where, kind)
        turn = 0.5 * t if kind == "L" else -0.5 * t
        if where == "start":
            moved = np.column_stack(arc_step(start.x, start.y, start.theta, t * r, turn))
            pairs = (moved, np.tile(np.asarray(goal, dtype=float), (len(t), 1)))
        else:  # backwards from the goal: reversed heading, opposite turn
            x, y, th = arc_step(goal.x, goal.y, goal.theta + math.pi, t * r, -turn)
            pairs = (np.tile(np.asarray(start, dtype=float), (len(t), 1)), np.column_stack([x, y, th - math.pi]))
        words = batch.words(*batch.relative(*pairs, np.full(len(t), r)))
        for label, tpq in zip(LABELS, words):
            tpq = np.stack(tpq)
            value = t + tpq.sum(axis=0) - target
            linked = np.all(np.abs(np.diff(tpq, axis=1)) < math.pi, axis=0)  # False across NaN too
            cells = np.flatnonzero(linked & ((value[:-1] == 0.0) | (np.sign(value[:-1]) * np.sign(value[1:]) < 0.0)))
            for k in cells:
                path = _false_position(fam, label, float(t[k]), float(t[k + 1]), target, tol)
                if path is not None:
                    paths.append(path)
    return paths


def _false_position(fam: _Family, label: str, lo: float, hi: float, target: float, tol: float) -> Optional[Path]:
    """The family's path of length ``target`` (radii) to ``tol`` in the bracket ``[lo, hi]``
    (Illinois false position, unsnapped words); None if the bracket holds a jump."""

    def f(t):
        tpq = fam.word(label, t)
        return (None, None) if tpq is None else (t + sum(tpq) - target, tpq)

    (f_lo, _), (f_hi, _) = f(lo), f(hi)
    if f_lo is None or f_hi is None:
        return None
    best = (f_lo, lo) if abs(f_lo) < abs(f_hi) else (f_hi, hi)
    side = 0
    for _ in range(100):
        if abs(best[0]) * fam.r <= 0.25 * tol or f_lo == f_hi:
            break
        mid = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)
        f_mid, _ = f(mid)
        if f_mid is None:
            return None
        if abs(f_mid) < abs(best[0]):
            best = (f_mid, mid)
        if (f_mid < 0.0) == (f_lo < 0.0):
            lo, f_lo = mid, f_mid
            f_hi *= 0.5 if side == -1 else 1.0
            side = -1
        else:
            hi, f_hi = mid, f_mid
            f_lo *= 0.5 if side == 1 else 1.0
            side = 1
    value, tpq = f(best[1])
    path = fam.path(label, best[1], tpq)
    return path if abs(path.length - target * fam.r) <= tol else None


def _arc_family(start: Pose, goal: Pose, r: float, length: float, tol: float) -> Optional[Path]:
    target = length / r
    grid = _T_GRID
    grid_words = _words_on_grid(start, goal, r)
    crossings, breaks = _scan(grid_words, target)
    for _, fam, label, lo, hi in crossings:
        path = _refine(fam, label, lo, hi, target, tol)
        if path is not None:
            return path
    # A word that ends (or wraps) inside a cell may cross the target before it does.
    for index, fam, label, k in breaks:
        parts = grid_words.parts.get((index, label, k))
        if parts is None:  # they do not depend on the length asked
            parts = grid_words.parts[index, label, k] = _continuous_parts(fam, label, grid[k], grid[k + 1])
        for lo, hi in parts:
            f_lo, f_hi = fam.value(label, lo, target), fam.value(label, hi, target)
            if f_lo is not None and f_hi is not None and f_lo * f_hi <= 0.0:
                path = _refine(fam, label, lo, hi, target, tol)
                if path is not None:
                    return path
    return None


def _continuous_parts(fam: _Family, label: str, lo: float, hi: float):
    """The pieces ``[lo, b-]`` and ``[b+, hi]`` of a cell split at the word's break ``b``,
    each end found by bisection on "still continuous with this end"."""

    def params(t):
        return fam.word(label, t)

    parts = []
    for anchor, other in ((lo, hi), (hi, lo)):
        base = params(anchor)
        if base is None:
            continue
        inside, outside = anchor, other
        for _ in range(60):
            mid = 0.5 * (inside + outside)
            here = params(mid)
            if here is not None and _continuous(base, here):
                if mid == inside:  # the ends are adjacent floats: every further step is this one
                    break
                inside, base = mid, here
            elif mid == outside:
                break
            else:
                outside = mid
        parts.append((anchor, inside) if anchor < inside else (inside, anchor))
    return parts


def _refine(fam: _Family, label: str, lo: float, hi: float, target: float, tol: float) -> Optional[Path]:
    """The family's path whose length is ``target`` (radii) to ``tol`` (distance), by
    bisection of a sign change in ``[lo, hi]``; None when the bracket held a jump, not a root."""

    def f(t):
        tpq = fam.word(label, t)
        return (None, None) if tpq is None else (t + sum(tpq) - target, tpq)

    flo, _ = f(lo)
    if flo is None:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fm, _ = f(mid)
        if fm is None:
            return None
        if fm == 0.0:
            lo = hi = mid
            break
        if (fm < 0.0) == (flo < 0.0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo <= 4e-16 * max(1.0, hi):
            break
    best = None
    for t in (lo, hi):
        value, tpq = f(t)
        if value is not None and (best is None or abs(value) < abs(best[0])):
            best = (value, t, tpq)
    if best is None:
        return None
    path = fam.path(label, best[1], best[2])
    if abs(path.length - target * fam.r) > tol:
        return None  # the bracket straddled a jump, not a root
    return path


# ----- entry point ------------------------------------------------------------------------


def _realising_l2(fs: FeasibleLengths, start: Pose, r: float, cands, shortest: Path, want: float) -> Optional[Path]:
    """A stretchable path of length l2 (the paper's Lemma 4 and Proposition 3), no longer than ``want``."""
    tol = 1e-9 * max(fs.l2, r)
    top = want + LENGTH_TOL * max(want, r)
    for label, tpq in sorted(cands, key=lambda c: sum(c[1])):
        length = sum(tpq) * r
        if abs(length - fs.l2) <= tol and length <= top:
            path = build_path(start, r, label[:3], tpq)
            if stretchable(path):
                return path
    if abs(fs.lm + TWO_PI * r - fs.l2) <= tol:
        return with_loop(start, r, shortest)
    return None


def elongate(start: Sequence[float], goal: Sequence[float], length: float, radius: float = 1.0) -> Path:
    """A curvature-bounded path from ``start`` to ``goal`` of exactly ``length``.

    Works for every length in :func:`feasible_lengths` (interval ends included, with the
    membership tolerance stated there) up to ``MAX_LENGTH_RATIO`` (1e5) times the problem's
    scale ``max(radius, |x|, |y|)`` (:func:`max_length`); the path's length equals
    ``length`` to 1e-12 relative (to ``max(length, radius)``) and it ends on the goal to
    1e-9 of the problem's scale. One exception: inside a first interval ``[lm, l1]``
    narrower than ``SLIVER = 2 SNAP = 2e-10`` radii (pairs within about SNAP of tangent or
    coincident circles, whose snapped words resolve lengths only to SNAP), the length is
    exact to SNAP radii. Raises :class:`InfeasibleLengthError` (a ``ValueError``) outside
    the set, naming the nearest feasible lengths, and ``ValueError`` for a NaN, negative or
    infinite ``length`` and for one beyond :func:`max_length` (float64 would put the end
    of so long a path further than 1e-9 of the scale from the goal).
    """
    return _build(_request(start, goal, length, radius))


def max_length(start: Pose, goal: Pose, radius: float) -> float:
    """The longest path (distance units) :func:`elongate` builds between the (checked) poses
    ``start`` and ``goal`` at turning radius ``radius``: ``MAX_LENGTH_RATIO`` (1e5) times the
    problem's scale :func:`~planners.pose.problem_scale`, where its end still lies within
    1e-9 of the scale of the goal (see :mod:`planners.constants`)."""
    return MAX_LENGTH_RATIO * problem_scale(start, goal, radius)


def length_bound_message(length: float, scale: float) -> str:
    """Why a ``length`` beyond ``MAX_LENGTH_RATIO * scale`` is refused (for the ValueError)."""
    return (
        f"length {length!r} is too long to be flown to the stated accuracy: at most {MAX_LENGTH_RATIO:.0e} times "
        f"the problem's scale max(radius, |x|, |y|) = {scale:.6g}, i.e. {MAX_LENGTH_RATIO * scale:.6g} "
        f"(beyond it float64 rounding moves the path's end by more than 1e-9 of the scale)"
    )


def check_length_bound(length: float, start: Pose, goal: Pose, radius: float) -> None:
    """``ValueError`` when ``length`` exceeds :func:`max_length` (not an
    :class:`InfeasibleLengthError`: the length is feasible, float64 cannot fly it exactly)."""
    if length > max_length(start, goal, radius):
        raise ValueError(length_bound_message(length, problem_scale(start, goal, radius)))


class _Request(NamedTuple):
    """A checked request: the pair's analysis, the length to build (on its interval), the
    length tolerance and the shortest path."""

    problem: Analysis
    want: float
    tol: float
    shortest: Path


def _request(start, goal, length, radius) -> _Request:
    problem = analyse(start, goal, radius)
    fs, r = problem.feasible, problem.radius
    want = check_length(length)
    check_length_bound(want, problem.start, problem.goal, r)
    if want not in fs:
        raise InfeasibleLengthError.for_length(want, fs)
    # a length accepted within the membership tolerance just outside an interval is built
    # at that interval's end (at most MEMBER_TOL relative away: the length tolerance)
    want = fs.clamp(want)
    shortest = build_path(problem.start, r, problem.shortest[:3], dict(problem.candidates)[problem.shortest])
    return _Request(problem, want, LENGTH_TOL * max(want, r), shortest)


def _build(request: _Request) -> Path:
    """:func:`elongate`'s path for a checked request."""
    problem, want, tol, shortest = request
    fs, s, g, r, cands = problem.feasible, problem.start, problem.goal, problem.radius, problem.candidates
    # measured on the path itself: its segments' sum can differ from r * lm by an ulp
    extra = want - shortest.length
    if abs(extra) <= tol:
        return shortest
    extra = max(extra, 0.0)
    for cand_label, tpq in cands:  # l1, l2 and other ends are lengths of Dubins words
        if abs(sum(tpq) * r - want) <= 2.0 * tol:
            word = build_path(s, r, cand_label[:3], tpq)
            if abs(word.length - want) <= tol:
                return word
    # (a semicircle a hair short of pi stretched by 2 pi r or more would move the end: the loop below)
    if stretchable(shortest) and stretches_exactly(shortest, extra):
        return stretch(shortest, extra)
    if bump_fits(shortest, extra):
        return bump(shortest, extra)
    if fs.has_gap and want >= fs.l2 - tol:
        p2 = _realising_l2(fs, s, r, cands, shortest, want)
        if p2 is not None and stretches_exactly(p2, max(want - p2.length, 0.0)):
            return stretch(p2, max(want - p2.length, 0.0))
    if want >= fs.lm + TWO_PI * r - tol:
        looped = with_loop(s, r, shortest)
        return stretch(looped, max(want - looped.length, 0.0))
    # the family is followed unsnapped, from the goal the set was computed for
    canonical = Pose(*canonical_goal(s, g, r))
    path = _arc_family(s, canonical, r, want, tol)
    if path is None and fs.lm < want <= fs.l1 and fs.l1 - fs.lm <= SLIVER * r:
        # [lm, l1] is a sliver of a pair within SNAP of degenerate: its words resolve
        # lengths only to SNAP, and so does the path (the nearer end, if nothing nearer)
        path = _arc_family(s, canonical, r, want, SNAP * r)
        if path is None:
            ends = [(want - fs.lm, shortest)] + [
                (abs(sum(tpq) * r - want), build_path(s, r, lab[:3], tpq))
                for lab, tpq in cands
                if abs(sum(tpq) * r - fs.l1) <= SNAP * r
            ]
            path = min(ends, key=lambda end: end[0])[1]
    if path is None:
        raise RuntimeError(
            f"elongate found no path of length {want!r} from {tuple(s)} to {tuple(g)} "
            f"although it is feasible ({fs}); please report this pair"
        )
    return path


def elongations(start: Sequence[float], goal: Sequence[float], length: float, radius: float = 1.0) -> List[Path]:
    """Distinct paths of exactly ``length`` from ``start`` to ``goal``, :func:`elongate`'s first.

    The others are where the extra length can also go: the semicircle that is stretched at
    the start, middle or end of its arc; the detour at either end of its straight, or to
    its other side; a full loop, either way round, at the start; every path of the arc
    families that crosses the length on their grid; and last a full loop at the end (such
    a path passes its goal pose one loop before it ends). Each one is checked
    like :func:`elongate`'s (its length to 1e-12, its end on the goal by
    :func:`planners.verify_path`). A cooperative planner picks among them the ones that
    keep a fleet apart. Raises as :func:`elongate` does.
    """
    request = _request(start, goal, length, radius)
    problem, want, tol, shortest = request
    fs, s, g, r = problem.feasible, problem.start, problem.goal, problem.radius
    extra = max(want - shortest.length, 0.0)
    options: List[Path] = [_build(request)]
    if extra > tol:
        if stretchable(shortest):
            options += [stretch(shortest, extra, where) for where in (0.0, 1.0)]
        if bump_fits(shortest, extra):
            options += [bump(shortest, extra, where, side) for where in (0.1, 0.5, 0.9) for side in "LR"]
        if fs.has_gap and want >= fs.l2 - tol:
            p2 = _realising_l2(fs, s, r, problem.candidates, shortest, want)
            if p2 is not None:
                options += [stretch(p2, max(want - p2.length, 0.0), where) for where in (0.0, 1.0)]
        loops = want >= fs.lm + TWO_PI * r - tol
        # a loop at the end passes the goal before it ends (an early arrival): such paths come last
        for at_end in (False, True) if loops else ():
            if at_end:
                options += _arc_family_roots(s, Pose(*canonical_goal(s, g, r)), r, want, tol)
            for kind in "LR":
                looped = with_loop(s, r, shortest, kind, at_end)
                options += [stretch(looped, max(want - looped.length, 0.0), where) for where in (0.0, 0.5, 1.0)]
        if not loops:
            options += _arc_family_roots(s, Pose(*canonical_goal(s, g, r)), r, want, tol)
    out, seen = [], set()
    for path in options:
        key = tuple((seg.kind, round(seg.length / r, 9)) for seg in path.simplified().segments)
        if key in seen or abs(path.length - want) > tol:
            continue
        try:
            verify_path(path, s, g, r)
        except ValueError:
            continue
        seen.add(key)
        out.append(path)
    return out
