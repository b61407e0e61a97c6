"""Batched planners: shortest lengths and feasible sets for arrays of queries.

The same closed forms and tolerances as the scalar API (:mod:`planners.words`,
:mod:`planners.feasible`), vectorised with numpy over ``M`` queries: no Python loop over
queries. ``starts`` and ``goals`` are ``(M, 3)`` arrays of poses ``(x, y, theta)``;
``radius`` is a number or an ``(M,)`` array. Answers agree with the scalar functions to
1e-12 (the tests check random and degenerate inputs).

How it is fast, with every answer the same to the bit: the words are computed four
(CSC) or two (CCC solutions) at a time in ``(k, M)`` arrays, mostly in place; each sine
and cosine is taken once (numpy's float64 ``sin`` and ``cos`` cost ten times an
``arctan2`` here); CCC words only where a floor on their length is below the shortest CSC
one; what is rare is done only on the queries it concerns (snapping, degenerate words,
goals straight ahead, ties, the gaps of nabla-O); and masks that would select many
scattered queries are replaced by arithmetic, which numpy runs without a branch per
element. Large batches are split into a few blocks on a thread pool (:mod:`planners.blocks`).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike

from .blocks import map_blocks
from .constants import LOOP_ARC, MEMBER_TOL, REGIONS, SHORTEST_TIE, TWIN_TIE, TWO_PI  # noqa: F401  (REGIONS: the codes of FeasibleBatch.region)
from .feasible import FeasibleLengths
from .pose import MAX_COORD, MAX_HEADING, RADIUS_RANGE, is_real, real_array
from .words import (
    CENTRE_SNAPS,
    CENTRE_WINDOW,
    LABELS,
    SNAP,
    STRAIGHT_SNAP,
    centre_offset,
    snap_centres,
)

_CCC = {"LRL": (4, 5), "RLR": (6, 7)}  # indices of the two solutions in LABELS


def as_queries(starts: ArrayLike, goals: ArrayLike, radius: ArrayLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A batch's input checked: ``(starts, goals, radius)`` as float arrays of shapes
    ``(M, 3)``, ``(M, 3)`` and ``(M,)`` (a number is repeated; arrays that already are float
    are not copied). Raises ``ValueError`` for other shapes, for anything but real numbers,
    for non-finite poses, headings beyond ``MAX_HEADING`` (radians), coordinates beyond
    ``MAX_COORD`` (distance units, and turning radii) and radii outside ``RADIUS_RANGE``:
    the checks of the scalar API's poses and radii."""
    s = real_array(starts, "starts", copy=False)
    g = real_array(goals, "goals", copy=False)
    if s.ndim != 2 or s.shape[1] != 3 or g.shape != s.shape:
        raise ValueError(f"starts and goals must both have shape (M, 3); got {s.shape} and {g.shape}")
    r = real_array(radius, "radius", copy=False)
    if r.shape not in ((), (s.shape[0],)):
        raise ValueError(f"radius must be a number or one per query ({s.shape[0]}); got shape {r.shape}")
    r = np.ascontiguousarray(np.broadcast_to(r, (s.shape[0],)))
    if not s.shape[0]:
        given = real_array(radius, "radius", copy=False)  # a number given for no query is checked too
        if given.size and not (given.min() >= RADIUS_RANGE[0] and given.max() <= RADIUS_RANGE[1]):
            raise ValueError(
                f"radius must lie in [{RADIUS_RANGE[0]:.0e}, {RADIUS_RANGE[1]:.0e}] (a number or one per query)"
            )
        return s, g, r
    # flat reductions are the fast ones; NaN propagates through numpy's min and max (the
    # builtin max would drop a NaN that is not its first argument)
    top = np.max([-s.min(), s.max(), -g.min(), g.max()])
    if not math.isfinite(top):
        raise ValueError("starts and goals must be finite")
    if max(np.abs(s[:, 2]).max(), np.abs(g[:, 2]).max()) > MAX_HEADING:
        raise ValueError(f"headings must lie within +-{MAX_HEADING:.0e} rad (wrap them first)")
    if top > MAX_COORD:  # headings are below it: a coordinate is beyond
        raise ValueError(f"starts and goals must have |x|, |y| <= {MAX_COORD:.0e}")
    r_lo, r_hi = r.min(), r.max()
    if not (r_lo >= RADIUS_RANGE[0] and r_hi <= RADIUS_RANGE[1]):
        raise ValueError(
            f"radius must lie in [{RADIUS_RANGE[0]:.0e}, {RADIUS_RANGE[1]:.0e}] (a number or one per query)"
        )
    if top > MAX_COORD * r_lo:  # the closed forms work in turning radii and square the offsets
        reach = np.maximum(np.abs(s[:, :2]).max(axis=1), np.abs(g[:, :2]).max(axis=1))
        if (reach / r).max() > MAX_COORD:
            raise ValueError(f"starts and goals must lie within {MAX_COORD:.0e} turning radii of the origin")
    return s, g, r


_INV_2PI = 1.0 / TWO_PI


def _snap_bounds() -> Tuple[float, float]:
    """``(lo, hi)`` such that ``abs(a - pi) > pi - SNAP`` exactly when ``a <= lo`` or
    ``a >= hi``: the rounded ``a - pi`` grows with ``a``, so each side of the test is one
    comparison of ``a`` (found by bisection over the doubles, the test evaluated as numpy
    evaluates it)."""
    limit = math.pi - SNAP

    def first(pred, lo, hi):  # the least double in (lo, hi] where pred holds (it holds at hi, not at lo)
        a, b = (int(n) for n in np.array([lo, hi]).view(np.int64))  # non-negative doubles sort as their bits
        while b - a > 1:
            mid = (a + b) // 2
            a, b = (a, mid) if pred(float(np.int64(mid).view(np.float64))) else (mid, b)
        return float(np.int64(b).view(np.float64))

    above = first(lambda a: a - math.pi > limit, TWO_PI - 1e-9, TWO_PI)
    below = math.nextafter(first(lambda a: not (a - math.pi < -limit), 0.0, 1e-9), 0.0)
    return below, above


# radians: a in [0, 2 pi] is within SNAP of 0 or 2 pi, as abs(a - pi) > pi - SNAP rounds, exactly
# when a <= MOD_LO or a >= MOD_HI (see snap_2pi)
MOD_LO, MOD_HI = _snap_bounds()


def mod_2pi(a: np.ndarray, out: Optional[np.ndarray] = None, work: Optional[np.ndarray] = None) -> np.ndarray:
    """Angles ``a`` (radians) modulo 2 pi, ``a - 2 pi floor(a / 2 pi)`` (np.mod without its
    sign fix-ups), snapped to 0 within SNAP of 0 or 2 pi (:func:`snap_2pi`; a result that
    rounds to 2 pi is snapped with the rest): the words' outer arcs, as
    :func:`planners.words.mod2pi` snaps them. ``out`` may be ``a``; ``work``, an array of
    a's shape for the multiples."""
    k = np.multiply(a, _INV_2PI, out=work)
    np.floor(k, out=k)
    k *= TWO_PI
    return snap_2pi(np.subtract(a, k, out=out))


def snap_2pi(a: np.ndarray) -> np.ndarray:
    """Angles ``a`` (radians, in [0, 2 pi] up to rounding) with the values within SNAP of 0
    or 2 pi set to 0, in place (and returned): ``abs(a - pi) > pi - SNAP`` as numpy
    rounds it, in two comparisons with ``MOD_LO`` and ``MOD_HI``."""
    snap = a <= MOD_LO
    snap |= a >= MOD_HI
    np.copyto(a, 0.0, where=snap)  # rare, so the masked copy is cheap
    return a


def _mod_middle(a: np.ndarray) -> np.ndarray:
    """A CCC middle arc modulo 2 pi: a near-loop is real, so only snapped at 0 (in place)."""
    k = a * _INV_2PI
    np.floor(k, out=k)
    k *= TWO_PI
    a -= k
    a[(a < SNAP) | (a >= TWO_PI)] = 0.0
    return a


class _Frame(NamedTuple):
    """The goals in the starts' frames at unit radius, as the words see them.

    ``dl``, ``dr``: the distances of the left centres and of the right centres of start
    and goal (the regions O4, O5). ``wb``, and the centre offsets ``vx`` (2, M), ``vy``
    (4, M) with their lengths ``d`` (4, M) (see :func:`_offsets`), are the words' own: a
    goal straight ahead has its ``Y`` and heading set to 0 for them (:func:`_ahead`).
    ``rare`` (sorted indices) holds every query with a centre distance within SNAP of 0 or
    2 (and more): the words' degenerate cases (a pure arc, tangent circles) are looked for
    among those only."""

    dl: np.ndarray
    dr: np.ndarray
    wb: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    d: np.ndarray
    rare: np.ndarray

    def at(self, rows: np.ndarray) -> "_Frame":
        """The frame of the queries ``rows`` (sorted) only."""
        return _Frame._make([a[..., rows] for a in self[:-1]] + [_positions(rows, self.rare)])


def _positions(rows: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The positions in ``rows`` (sorted) of those ``values`` it holds."""
    pos = np.searchsorted(rows, values)
    hit = pos < len(rows)
    hit[hit] = rows[pos[hit]] == values[hit]
    return pos[hit]


def _near_centres(d: np.ndarray) -> np.ndarray:
    """The queries (sorted) with a centre distance ``d`` (4, M) within twice
    ``CENTRE_WINDOW`` of where words are born or die: LR and RL 2 apart, LL and RR 0 or 4."""
    near = np.abs(d - 2.0)
    near[:2] -= 2.0  # LL and RR are near 0 or 4: both 2 from 2
    np.abs(near[:2], out=near[:2])
    return np.flatnonzero(near.min(axis=0) <= 2.0 * CENTRE_WINDOW)


def _offsets(X, Y, sb, cb):
    """The goal's turning centre minus the start's, with the roundings of
    :func:`planners.words.centre_offset`, for the CSC words in LABELS order: LL (LSL;
    also LRL), RR (RSR; RLR), LR (LSR), RL (RSL). Returns ``vx`` (2, M), the goal's left
    and right centre (the start's are on the y axis), ``vy`` (4, M) and the distances ``d``
    (4, M)."""
    m = len(X)
    vx = np.empty((2, m))
    vy, d = np.empty((2, 4, m))
    np.subtract(X, sb, out=vx[0])
    np.add(X, sb, out=vx[1])
    np.add(Y, cb, out=vy[0])  # the goal's left centre, y
    np.subtract(Y, cb, out=vy[1])  # and its right one
    np.add(vy[0], 1.0, out=vy[3])
    np.subtract(vy[1], 1.0, out=vy[2])
    vy[0] -= 1.0
    vy[1] += 1.0
    sq = vx * vx
    np.multiply(vy, vy, out=d)
    d[:2] += sq
    d[2:] += sq[::-1]
    np.sqrt(d, out=d)  # np.hypot is ten times slower here, and within 1 ulp of it
    return vx, vy, d


def _frame(starts: np.ndarray, goals: np.ndarray, r: np.ndarray) -> _Frame:
    """The words' frame of the queries (:func:`relative`'s goals need not be kept)."""
    return _relative(starts, goals, r)[3]


def _relative(starts: np.ndarray, goals: np.ndarray, r: np.ndarray):
    """:func:`relative` and the words' frame, each sine and cosine taken once."""
    dx = goals[:, 0] - starts[:, 0]
    dx /= r
    dy = goals[:, 1] - starts[:, 1]
    dy /= r
    theta = np.ascontiguousarray(starts[:, 2])  # trig on a strided column is several times slower
    c, s = np.cos(theta), np.sin(theta)
    X = c * dx
    X += s * dy
    Y = c * dy
    Y -= s * dx  # -s dx + c dy, rounded the same
    b = goals[:, 2] - starts[:, 2]
    k = b * _INV_2PI
    np.round(k, out=k)
    k *= TWO_PI
    b -= k  # in [-pi, pi], small ones keep their precision
    level = np.flatnonzero(np.abs(b) < 2.0 * SNAP)  # a heading difference near 0 (or 2 pi, once shifted)
    b[level[np.abs(b[level]) < SNAP]] = 0.0
    b += TWO_PI * (b < 0.0)  # arithmetic, not a mask: half the queries are negative
    at = np.flatnonzero(np.abs(X) < SNAP)  # goals at the start (|X, Y| < SNAP) are among these
    x, y = X[at], Y[at]
    at = at[x * x + y * y < SNAP * SNAP]
    X[at] = 0.0
    Y[at] = 0.0
    sb, cb = np.sin(b), np.cos(b)
    vx, vy, d = _offsets(X, Y, sb, cb)
    near = _near_centres(d)
    _snap_centres(X, Y, b, sb, cb, vx, vy, d, np.setdiff1d(near, at, assume_unique=True))
    dl, dr, wb = d[0], d[1], b
    ahead = _ahead(X, Y, b, level)
    if ahead.size:  # the words see Y = 0 and heading 0, the regions the goal as it is
        dl, dr, wb = dl.copy(), dr.copy(), b.copy()
        wb[ahead] = 0.0
        zero = np.zeros(len(ahead))
        vx[:, ahead], vy[:, ahead], d[:, ahead] = _offsets(X[ahead], zero, zero, zero + 1.0)
        near = np.union1d(near, ahead)
    return X, Y, b, _Frame(dl, dr, wb, vx, vy, d, near)


def relative(starts: np.ndarray, goals: np.ndarray, r: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Goals in the starts' frames at unit radius: ``(X, Y, b)`` arrays, b in [0, 2 pi),
    canonical within SNAP as in :func:`planners.words.relative`."""
    return _relative(starts, goals, r)[:3]


def _ahead(X, Y, b, rows=None) -> np.ndarray:
    """The queries whose goal is straight ahead (as in :func:`planners.words.word_params`),
    looked for among ``rows`` if given (they must hold every heading within SNAP of 0 or
    2 pi)."""
    if rows is None:
        rows = np.flatnonzero((b < SNAP) | (b > TWO_PI - SNAP))
    else:
        rows = rows[(b[rows] < SNAP) | (b[rows] > TWO_PI - SNAP)]
    x = X[rows]
    return rows[(x > 0.0) & (np.abs(Y[rows]) <= STRAIGHT_SNAP * np.maximum(1.0, x))]


def _undone(X, Y, sb, cb) -> np.ndarray:
    """Where :func:`planners.words._near_tangencies` finds pairs to make tangent together."""
    near = np.zeros(len(X), dtype=np.int64)
    coincident = np.zeros(len(X), dtype=bool)
    inexact = np.zeros(len(X), dtype=bool)
    for start_side, goal_side, distance in CENTRE_SNAPS:
        d = _norm(*centre_offset(X, Y, sb, cb, start_side, goal_side))
        within = np.abs(d - distance) <= CENTRE_WINDOW
        if distance == 0.0:
            coincident |= within
        else:
            near += within
            inexact |= within & (d != distance)
    return (near >= 2) & ~coincident & inexact


def _norm(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.sqrt(x * x + y * y)


def _snap_centres(X, Y, b, sb, cb, vx, vy, d, rows) -> None:
    """:func:`planners.words.snap_centres`, in place, on the queries ``rows``; the offsets
    ``vx, vy, d`` of those queries are computed again.

    Only a query with a centre distance within ``CENTRE_WINDOW`` of 0, 2 or 4 can move (the
    first move needs one, in the distances as they are): ``rows`` are those (and more, see
    :func:`_near_centres`), but for goals at the start."""
    if not rows.size:
        return
    x, y, sb, cb = X[rows], Y[rows], sb[rows], cb[rows]
    x0, y0 = x.copy(), y.copy()
    moved = np.zeros(len(x), dtype=bool)
    for start_side, goal_side, distance in CENTRE_SNAPS:
        ox, oy = centre_offset(x, y, sb, cb, start_side, goal_side)
        dist = _norm(ox, oy)
        close = (np.abs(dist - distance) <= CENTRE_WINDOW) & (dist != distance)
        if (start_side, goal_side, distance) == ("L", "L", 0.0):  # words._right_is_nearer
            right = _norm(*centre_offset(x, y, sb, cb, "R", "R"))
            close &= ~((right < dist) | ((right == dist) & (sb < 0.0)))
        k = -1.0 if distance == 0.0 else (distance - dist[close]) / dist[close]
        x[close] += k * ox[close]
        y[close] += k * oy[close]
        moved |= close
    # the rare queries whose projections undid each other: the scalar code, query by query
    for i in np.flatnonzero(moved)[_undone(x[moved], y[moved], sb[moved], cb[moved])]:
        x[i], y[i] = snap_centres(float(x0[i]), float(y0[i]), float(b[rows[i]]))
    X[rows], Y[rows] = x, y
    vx[:, rows], vy[:, rows], d[:, rows] = _offsets(x, y, sb, cb)


def _csc(f: _Frame, t, p, q, work) -> None:
    """The four CSC words into ``t, p, q`` (4, M): arc, straight, arc (``work``, (4, M),
    is scratch). Where LSR or RSL does not exist (its circles overlap) its straight ``p`` is
    NaN, and so its length; its ``t`` and ``q`` are then meaningless."""
    vx, vy, d, b = f.vx, f.vy, f.d, f.wb
    psi = q  # q is computed from psi, in place
    np.arctan2(vy[:2], vx, out=psi[:2])
    # LSR, RSL: psi = atan2(vy, vx) +- atan2(2, p), as one atan2 of the product (or
    # quotient) of the two vectors; p is 0 within SNAP of tangency (sqrt would turn the
    # rounding of d into a straight of ~1e-8 and an arbitrary extra segment)
    cross = p[2:]
    with np.errstate(invalid="ignore"):
        np.multiply(d[2:], d[2:], out=cross)
        cross -= 4.0
        np.sqrt(cross, out=cross)
    for k in (0, 1):
        dk = d[2 + k, f.rare]
        cross[k, f.rare[(dk >= 2.0 - SNAP) & (dk < 2.0 + SNAP)]] = 0.0
    # atan2 of NaN leaves numpy's vector loop for a slow path: give it the 0 that
    # sqrt(max(., 0)) gives, and keep the NaN in p
    straight = np.fmax(cross, 0.0, out=work[:2])
    across = vx[::-1]  # the goal's right centre for LSR, its left one for RSL
    y2, x2 = t[2:], psi[2:]
    np.multiply(vy[2:], straight, out=y2)
    np.multiply(across, straight, out=x2)
    y2[0] += 2.0 * across[0]
    y2[1] -= 2.0 * across[1]
    x2[0] -= 2.0 * vy[2]
    x2[1] += 2.0 * vy[3]
    np.arctan2(y2, x2, out=psi[2:])
    # the first arc turns by psi (L) or -psi (R), modulo 2 pi: psi is in [-pi, pi], where
    # that is adding 2 pi to the negative ones (the same doubles as mod_2pi, one pass fewer)
    np.multiply(psi[::2] < 0.0, TWO_PI, out=t[::2])
    t[::2] += psi[::2]
    np.multiply(psi[1::2] > 0.0, TWO_PI, out=t[1::2])
    t[1::2] -= psi[1::2]
    snap_2pi(t)
    # the last arc turns by b - psi (LSL, RSL) or psi - b
    np.subtract(b, psi[0], out=q[0])
    np.subtract(psi[1:3], b, out=q[1:3])
    np.subtract(b, psi[3], out=q[3])
    mod_2pi(q, out=q, work=work)
    p[:2] = d[:2]
    for k, sign in ((0, 1.0), (1, -1.0)):  # LSL, RSR: goal on the start's turning circle, a pure arc
        same = f.rare[d[k, f.rare] < SNAP]
        if same.size:
            t[k, same] = mod_2pi(sign * b[same])
            p[k, same] = 0.0
            q[k, same] = 0.0


def _ccc(f: _Frame, left: bool, below=None):
    """Both solutions (rows: sign +1 and -1 of the middle circle's offset) of LRL (``left``)
    or RLR, for the queries ``idx`` whose outer centres are within 4r: ``idx, t, p, q``.
    With ``below`` (M,), only for the queries where a solution with a major middle arc can
    be shorter than ``below`` (see :func:`_ccc_floor`).

    The middle circle's centre is at 2r from both outer centres, at angle ``theta_v +-
    alpha`` from the first (``alpha = acos(D / 4)``) and ``theta_v + pi -+ alpha`` from
    the second, so one atan2 and one acos give every arc."""
    row = 0 if left else 1
    idx = np.flatnonzero(f.d[row] <= 4.0 + SNAP)
    d, b = f.d[row, idx], f.wb[idx]
    alpha = np.arccos(np.minimum(0.25 * d, 1.0))
    if below is not None:
        keep = np.flatnonzero(below[idx] > _ccc_floor(alpha, b, left))
        idx, d, b, alpha = idx[keep], d[keep], b[keep], alpha[keep]
    theta_v = np.arctan2(f.vy[row, idx], f.vx[row, idx])
    psi1 = np.empty((2, len(idx)))  # direction from the first centre to the middle one
    np.add(theta_v, alpha, out=psi1[0])
    np.subtract(theta_v, alpha, out=psi1[1])
    theta_v += np.pi
    psi2 = np.empty_like(psi1)  # from the second centre to the middle one
    np.subtract(theta_v, alpha, out=psi2[0])
    np.add(theta_v, alpha, out=psi2[1])
    quarter = 0.5 * np.pi if left else -0.5 * np.pi
    psi1 += quarter
    psi2 += quarter
    if left:
        t, p, q = mod_2pi(psi1), _mod_middle(psi1 - psi2), mod_2pi(b - psi2)
    else:
        t, p, q = mod_2pi(-psi1), _mod_middle(psi2 - psi1), mod_2pi(psi2 - b)
    # coincident outer circles: pure arc, or arc plus a loop of the middle circle
    same = _positions(idx, f.rare[f.d[row, f.rare] < SNAP])
    if same.size:
        t[:, same] = mod_2pi(b[same] if left else -b[same])
        p[0, same], p[1, same] = 0.0, TWO_PI
        q[:, same] = 0.0
    return idx, t, p, q


_FLOOR_SLACK = 1e-6  # radii: the arcs' rounding and snapping (SNAP) keep every length far closer to its floor


def _ccc_floor(alpha, b, left: bool):
    """A lower bound, by ``_FLOOR_SLACK``, on the length of a CCC solution with a major
    middle arc (the only ones that can be shortest): the middle arc is pi + 2 alpha, and the
    outer arcs turn by ``t + q = b + p`` (LRL) or ``p - b`` (RLR) modulo 2 pi, so at least
    that modulo 2 pi (or nothing, where it is a hair below 2 pi)."""
    p = np.pi + 2.0 * alpha
    turn = b + p if left else p - b
    turn -= TWO_PI * np.floor(turn * _INV_2PI)
    turn[turn > TWO_PI - _FLOOR_SLACK] = 0.0
    turn += p
    turn -= _FLOOR_SLACK
    return turn


def _major(lengths: np.ndarray, p: np.ndarray, out=None) -> np.ndarray:
    """CCC ``lengths`` with the words of a minor middle arc ``p`` left out (inf or NaN;
    see planners.dubins.can_be_shortest): divided by ``p > pi``, which is 1 or 0, since a
    mask that picks a third of the queries at random costs more than the division."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.divide(lengths, p > np.pi, out=out)


def _all_words(f: _Frame):
    """The eight candidates of LABELS as ``t, p, q`` and their lengths, (8, M) arrays, NaN
    where a word does not exist (``t`` and ``q`` of a missing CSC word are meaningless)."""
    m = len(f.wb)
    t, p, q, lengths = np.empty((4, 8, m))
    _csc(f, t[:4], p[:4], q[:4], lengths[:4])
    t[4:], p[4:], q[4:] = np.nan, np.nan, np.nan
    for row, left in ((4, True), (6, False)):
        idx, ti, pi, qi = _ccc(f, left)
        t[row : row + 2, idx], p[row : row + 2, idx], q[row : row + 2, idx] = ti, pi, qi
    np.add(t, p, out=lengths)
    lengths += q
    return t, p, q, lengths


def words(X: np.ndarray, Y: np.ndarray, b: np.ndarray) -> list:
    """The eight candidates of ``LABELS`` for goals ``(X, Y, b)`` (M,) in the starts' frames
    at unit radius, as :func:`relative` gives them: a list of eight ``(t, p, q)`` tuples of
    (M,) arrays (arc angles in radians, a straight in radii: the word's length is ``t + p
    + q`` radii), NaN where a word does not exist. The batched
    :func:`planners.words.word_params` (snapped: for an unsnapped family of goals it only
    locates the cells of a root, as :mod:`planners.elongation` uses it)."""
    sb, cb = np.sin(b), np.cos(b)
    vx, vy, d = _offsets(X, Y, sb, cb)
    ahead = _ahead(X, Y, b)
    wb = b
    if ahead.size:
        wb = b.copy()
        wb[ahead] = 0.0
        zero = np.zeros(len(ahead))
        vx[:, ahead], vy[:, ahead], d[:, ahead] = _offsets(X[ahead], zero, zero, zero + 1.0)
    t, p, q, _ = _all_words(_Frame(d[0], d[1], wb, vx, vy, d, np.union1d(_near_centres(d), ahead)))
    missing = np.isnan(p)
    for a in (t, p, q):  # np.nan: the NaN that sqrt made has another sign bit
        a[missing] = np.nan
    return [(t[k], p[k], q[k]) for k in range(8)]


def _shortest(f: _Frame):
    """The CSC words (``t, p, q``, (4, M)) and the contenders' lengths (8, M): CSC, and
    CCC with a major middle arc (others inf or NaN). CCC arcs are not kept: where they are
    needed (ties, nabla-O, a few queries) they are computed again on those queries."""
    m = len(f.wb)
    words = np.empty((5, 4, m))  # one block (see _shortest_chunk): t, p, q, and the lengths (8, M)
    t, p, q = words[:3]
    lengths = words[3:].reshape(8, m)
    _csc(f, t, p, q, lengths[:4])
    np.add(t, p, out=lengths[:4])
    lengths[:4] += q
    lengths[4:] = np.nan
    below = np.fmin.reduce(lengths[:4], axis=0)  # a CCC word can only be shortest (or tie) below that
    for row, left in ((4, True), (6, False)):
        idx, ti, pi, qi = _ccc(f, left, below)
        ti += pi
        ti += qi
        lengths[row : row + 2, idx] = _major(ti, pi)
    return t, p, q, lengths


# the index of the one set bit of a byte, -1 where several are set
_ONE_BIT = np.full(256, -1, dtype=np.intp)
_ONE_BIT[1 << np.arange(8)] = np.arange(8)
_BITS = (1 << np.arange(8, dtype=np.uint8))[:, None]


def _best(f: _Frame, lengths: np.ndarray):
    """Index (M,) of the shortest of the contenders' ``lengths`` (8, M) with the scalar
    tie-break, and its length.

    The tie-break (fewest non-zero segments, then LABELS order) only matters where two
    candidates are within SHORTEST_TIE: elsewhere the index is that of the one candidate
    in reach, read from a byte of flags; the queries with a tie have their words computed
    again for it."""
    lmin = np.fmin.reduce(lengths, axis=0)
    reach = SHORTEST_TIE * (1.0 + lmin)  # the tie
    reach += lmin
    within = lengths <= reach
    flags = np.bitwise_or.reduce(within.view(np.uint8) * _BITS, axis=0)
    idx = _ONE_BIT[flags]
    tied = np.flatnonzero(idx < 0)
    if tied.size:
        t, p, q, _ = _all_words(f.at(tied))
        nonzero = (t > 0.0).astype(np.int8) + (p > 0.0) + (q > 0.0)
        key = np.where(within[:, tied], nonzero * 8 + np.arange(8)[:, None], 10**6)
        idx[tied] = np.argmin(key, axis=0)
    return idx, lmin


def _pick(idx: np.ndarray, *arrays: np.ndarray) -> list:
    """``a[idx[i], i]`` of each (k, M) array ``a``."""
    m = len(idx)
    flat = idx * m
    flat += np.arange(m)
    return [a.ravel().take(flat) for a in arrays]


class ShortestWords(NamedTuple):
    """The shortest word of each of M queries, at unit radius: ``word`` (M,), its index into
    ``LABELS`` (the scalar tie-break: fewest non-zero segments, then ``LABELS`` order),
    ``length`` (M,) in radii, and the word's ``t``, ``p``, ``q`` (M,): arc angles in
    radians, a CSC's straight in radii."""

    word: np.ndarray
    length: np.ndarray
    t: np.ndarray
    p: np.ndarray
    q: np.ndarray


def shortest_words(starts: ArrayLike, goals: ArrayLike, radius: ArrayLike = 1.0) -> ShortestWords:
    """The shortest word of every query with its arcs (:class:`ShortestWords`): the batched
    ``planners.dubins.best(candidates(...))``, every word computed (a CCC word counts only
    with a major middle arc). In one call, not split into blocks."""
    s, g, r = as_queries(starts, goals, radius)
    f = _frame(s, g, r)
    t, p, q, contenders = _all_words(f)
    _major(contenders[4:], p[4:], out=contenders[4:])
    idx, lm = _best(f, contenders)
    t, p, q = _pick(idx, t, p, q)
    return ShortestWords(idx, lm, t, p, q)


def shortest_lengths(
    starts: ArrayLike, goals: ArrayLike, radius: ArrayLike = 1.0, words: bool = False
) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
    """Shortest path lengths (M,) in distance units; with ``words=True`` also the candidate
    labels (M,) of the shortest paths (``"LSL"``, ..., ``"RLR-"``; the segments may include
    zero-length ones, as in :func:`planners.dubins_paths`)."""
    s, g, r = as_queries(starts, goals, radius)
    lengths = np.empty(len(r))
    if not words:
        map_blocks(_shortest_chunk, s, g, r, [lengths])
        return lengths
    labels = np.empty(len(r), dtype=np.asarray(LABELS).dtype)
    map_blocks(_shortest_words_chunk, s, g, r, [lengths, labels])
    return lengths, labels


def _shortest_words_chunk(s, g, r, out) -> None:
    """The shortest lengths and, with the scalar tie-break, their words."""
    f = _frame(s, g, r)
    idx, lmin = _best(f, _shortest(f)[3])
    np.multiply(r, lmin, out=out[0])
    out[1][:] = np.asarray(LABELS)[idx]


def _shortest_chunk(s, g, r, out) -> None:
    """The shortest lengths alone: no tie-break, and CCC only where it can be shorter."""
    f = _frame(s, g, r)
    # the words and their scratch in one block: glibc keeps up to twice the largest block a
    # call freed for the next call instead of returning it to the system (fresh pages
    # cost a fault each, about what the arithmetic on them costs)
    t, p, q, work = np.empty((4, 4, len(r)))
    _csc(f, t, p, q, work)
    t += p
    t += q
    best = np.fmin.reduce(t, axis=0)  # LSL and RSR always exist: never NaN
    for left in (True, False):
        idx, t, p, q = _ccc(f, left, best)
        t += p
        t += q
        _major(t, p, out=t)
        best[idx] = np.fmin(best[idx], np.fmin(t[0], t[1]))
    np.multiply(r, best, out=out[0])


def _nan_inf(a: np.ndarray) -> np.ndarray:
    return np.where(np.isnan(a), np.inf, a)


def _ccc_short_long(t, p, q, lengths, lm, tie):
    """Each CCC word's short and long lengths (NaN where it does not exist), with the
    scalar rule for the shortest path plus a loop (``ccc`` in :func:`planners.feasible.analyse`)."""
    loop = lm + TWO_PI
    short, long_ = {}, {}
    for w, (i, j) in _CCC.items():
        a, b = lengths[i], lengths[j]
        loop_a, loop_b = (
            (np.fmin(np.fmin(t[k], p[k]), q[k]) <= LOOP_ARC) & (np.abs(lengths[k] - loop) <= tie) for k in (i, j)
        )
        genuine = np.fmax(np.where(loop_a | (a <= lm + tie), np.nan, a), np.where(loop_b | (b <= lm + tie), np.nan, b))
        either = loop_a | loop_b
        short[w] = np.where(either, lm, np.fmin(a, b))
        long_[w] = np.where(either, np.where(np.isnan(genuine), loop, genuine), np.fmax(a, b))
    return short, long_


class FeasibleBatch(NamedTuple):
    """Feasible sets of M queries: ``lm``, ``l1``, ``l2`` (inf outside nabla-O) and
    ``region`` codes (int8 into :data:`REGIONS`); the sets are ``[lm, first_hi] U
    [second_lo, inf)`` with ``first_hi = inf`` (and ``second_lo = inf``) when there is no gap;
    ``radius`` is each query's turning radius."""

    lm: np.ndarray
    l1: np.ndarray
    l2: np.ndarray
    region: np.ndarray
    first_hi: np.ndarray
    second_lo: np.ndarray
    radius: np.ndarray

    def contains(self, s: np.ndarray, tol: float = MEMBER_TOL) -> np.ndarray:
        """Whether each length ``s`` (M,) is feasible, with the scalar API's tolerance
        (``MEMBER_TOL`` relative to ``max(|s|, radius)``)."""
        s = real_array(s, "lengths")
        if s.shape not in ((), self.lm.shape):
            raise ValueError(f"lengths must be a number or one per query, shape {self.lm.shape}; got shape {s.shape}")
        if not (is_real(tol) and 0.0 <= float(tol) < 1.0):
            raise ValueError(f"tol must be a relative tolerance in [0, 1); got {tol!r}")
        slack = float(tol) * np.maximum(np.abs(s), self.radius)
        first = (s >= self.lm - slack) & (s <= self.first_hi + slack)
        return first | (s >= self.second_lo - slack)

    def sets(self) -> list:
        """The M sets one by one, as :class:`planners.FeasibleLengths`."""
        out = []
        for lm, l1, l2, code, hi, lo, r in zip(*(field.tolist() for field in self)):
            intervals = ((lm, math.inf),) if math.isinf(hi) else ((lm, hi), (lo, math.inf))
            out.append(FeasibleLengths(lm, l1, l2, REGIONS[code], intervals, r))
        return out

    @classmethod
    def of(cls, sets: Sequence[Any]) -> "FeasibleBatch":
        """The batch of the given :class:`planners.FeasibleLengths` (the inverse of :meth:`sets`)."""
        sets = list(sets)
        fields = [
            [fs.lm for fs in sets],
            [fs.l1 for fs in sets],
            [fs.l2 for fs in sets],
            [REGIONS.index(fs.region) for fs in sets],
            [fs.intervals[0][1] for fs in sets],
            [fs.intervals[1][0] if len(fs.intervals) > 1 else math.inf for fs in sets],
            [fs.radius for fs in sets],
        ]
        return cls(*(np.array(f, dtype=np.int8 if k == 3 else float) for k, f in enumerate(fields)))


def feasible_lengths(starts: ArrayLike, goals: ArrayLike, radius: ArrayLike = 1.0) -> FeasibleBatch:
    """Feasible length sets of M queries (see :func:`planners.feasible_lengths` for the theory)."""
    s, g, r = as_queries(starts, goals, radius)
    m = len(r)
    out = FeasibleBatch(
        np.empty(m), np.empty(m), np.empty(m), np.empty(m, dtype=np.int8), np.empty(m), np.empty(m), r.copy()
    )
    map_blocks(_feasible_chunk, s, g, r, out[:6])
    return out


def _region(f: _Frame, idx, t, d, q) -> np.ndarray:
    """The first of CCC, O1..O5 that holds (codes into REGIONS), else nablaO (6).

    As ``min(code if cond else 6)`` in int8 arithmetic: the conditions pick queries at
    random, where masked assignments cost several times more."""
    region = np.full(len(idx), 6, dtype=np.int8)
    conds = (idx >= 4, t >= np.pi - SNAP, q >= np.pi - SNAP, d >= 4.0 - SNAP, f.dr >= 4.0 - SNAP, f.dl >= 4.0 - SNAP)
    for code, cond in enumerate(conds):
        np.minimum(region, 6 - (6 - code) * cond.view(np.int8), out=region)
    return region


def _feasible_chunk(s, g, r, out) -> None:
    """The fields of FeasibleBatch (but the radius) into ``out``."""
    f = _frame(s, g, r)
    t, p, q, lengths = _shortest(f)
    idx, lm = _best(f, lengths)
    # the shortest word's arcs and straight; a CCC one is region CCC whatever they are
    csc = np.minimum(idx, 3)
    tb, db, qb = _pick(csc, t, p, q)
    region = _region(f, idx, tb, db, qb)
    lm_out, l1_out, l2_out, region_out, hi_out, lo_out = out
    np.multiply(r, lm, out=lm_out)
    region_out[:] = region
    for o in (l1_out, l2_out, hi_out, lo_out):
        o.fill(np.inf)
    # the gap of nabla-O, on its queries only (a few per cent of random ones)
    n = np.flatnonzero(region == 6)
    if not n.size:
        return
    lm, rn = lm[n], r[n]
    t, p, q, lengths = _all_words(f.at(n))
    with np.errstate(invalid="ignore"):
        tie = TWIN_TIE * (1.0 + lm)
        short, long_ = _ccc_short_long(t, p, q, lengths, lm, tie)
        l1 = np.maximum(np.fmax(_nan_inf(short["LRL"]), _nan_inf(short["RLR"])), lm)
        csc = lengths[:4]
        others = np.where(csc > lm + tie, csc, np.inf)
        others = _nan_inf(others).min(axis=0)
        l2 = np.minimum.reduce([lm + TWO_PI, _nan_inf(long_["LRL"]), _nan_inf(long_["RLR"]), others])
    coincident = lm == 0.0
    l1 = np.where(coincident, 0.0, l1)
    l2 = np.where(coincident, TWO_PI, l2)
    inf = np.full(len(lm), np.inf)
    parallel = (idx[n] <= 1) & (tb[n] + qb[n] >= np.pi - SNAP)  # LSL/RSR turning through pi: the scalar rule
    first_hi = np.where(~parallel & (l1 < l2 - tie), l1, inf)
    first_hi = np.where(coincident, 0.0, first_hi)
    second_lo = np.where(np.isinf(first_hi), inf, l2)
    l1_out[n], l2_out[n], hi_out[n], lo_out[n] = rn * l1, rn * l2, rn * first_hi, rn * second_lo
