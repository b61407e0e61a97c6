"""Batched planners: shortest lengths and feasible sets for arrays of queries.

The same closed forms and tolerances as the scalar API (:mod:`planners.words`,
:mod:`planners.feasible`), vectorised with numpy over ``M`` queries: no Python loop over
queries. ``starts`` and ``goals`` are ``(M, 3)`` arrays of poses ``(x, y, theta)``;
``radius`` is a number or an ``(M,)`` array. Answers agree with the scalar functions to
1e-12 (the tests check random and degenerate inputs).
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple, Tuple

import numpy as np

from .feasible import MEMBER_TOL, FeasibleLengths
from .pose import MAX_COORD, MAX_HEADING, RADIUS_RANGE, is_real, real_array
from .constants import LOOP_ARC, REGIONS, SHORTEST_TIE, TWIN_TIE, TWO_PI  # noqa: F401  (REGIONS: the codes of FeasibleBatch.region)
from .words import _CENTRE_WINDOW, CENTRE_SNAPS, LABELS, SNAP, STRAIGHT_SNAP, _centre_offset, snap_centres

_CCC = {"LRL": (4, 5), "RLR": (6, 7)}  # indices of the two solutions in LABELS


_CHUNK = 16384  # the smallest block worth a thread
_MAX_CHUNK = 131072  # the largest: beyond it the temporaries fall out of cache
_WORKERS = max(1, min(4, os.cpu_count() or 1))
_pool = None


def _map_chunks(func, s, g, r) -> list:
    """``func`` over blocks of the queries, on a thread pool (numpy releases the GIL).

    Blocks are large (one per worker, within ``_CHUNK .. _MAX_CHUNK``): each array call
    releases and retakes the GIL, and with small blocks the threads queue for it instead of
    computing side by side.
    """
    global _pool
    m = s.shape[0]
    if m <= 2 * _CHUNK:
        return [func(s, g, r)]
    if _pool is None:
        _pool = ThreadPoolExecutor(max_workers=_WORKERS)
    size = min(max(_CHUNK, -(-m // _WORKERS)), _MAX_CHUNK)
    return list(_pool.map(lambda k: func(s[k:k + size], g[k:k + size], r[k:k + size]), range(0, m, size)))


def _queries(starts, goals, radius) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = real_array(starts, "starts", copy=False)
    g = real_array(goals, "goals", copy=False)
    if s.ndim != 2 or s.shape[1] != 3 or g.shape != s.shape:
        raise ValueError(f"starts and goals must both have shape (M, 3); got {s.shape} and {g.shape}")
    r = real_array(radius, "radius", copy=False)
    if r.shape not in ((), (s.shape[0],)):
        raise ValueError(f"radius must be a number or one per query ({s.shape[0]}); got shape {r.shape}")
    r = np.ascontiguousarray(np.broadcast_to(r, (s.shape[0],)))
    if not s.shape[0]:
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
        raise ValueError(f"radius must lie in [{RADIUS_RANGE[0]:.0e}, {RADIUS_RANGE[1]:.0e}] (a number or one per query)")
    if top > MAX_COORD * r_lo:  # the closed forms work in turning radii and square the offsets
        reach = np.maximum(np.abs(s[:, :2]).max(axis=1), np.abs(g[:, :2]).max(axis=1))
        if (reach / r).max() > MAX_COORD:
            raise ValueError(f"starts and goals must lie within {MAX_COORD:.0e} turning radii of the origin")
    return s, g, r


_INV_2PI = 1.0 / TWO_PI


def _norm(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    # sqrt(x^2 + y^2): np.hypot is ten times slower here, and within 1 ulp of it
    return np.sqrt(x * x + y * y)


def _mod(a: np.ndarray) -> np.ndarray:
    # a - 2 pi floor(a / 2 pi) is np.mod without its sign fix-ups; a result that rounds to
    # 2 pi is snapped to 0 with the rest
    a = a - TWO_PI * np.floor(a * _INV_2PI)
    a[np.abs(a - np.pi) > np.pi - SNAP] = 0.0
    return a


def _mod_middle(a: np.ndarray) -> np.ndarray:
    a = a - TWO_PI * np.floor(a * _INV_2PI)
    a[(a < SNAP) | (a >= TWO_PI)] = 0.0
    return a


def relative(starts: np.ndarray, goals: np.ndarray, r: np.ndarray):
    """Goals in the starts' frames at unit radius: ``(X, Y, b)`` arrays, b in [0, 2 pi),
    canonical within SNAP as in :func:`planners.words.relative`."""
    dx = (goals[:, 0] - starts[:, 0]) / r
    dy = (goals[:, 1] - starts[:, 1]) / r
    theta = np.ascontiguousarray(starts[:, 2])  # trig on a strided column is several times slower
    c, s = np.cos(theta), np.sin(theta)
    X, Y = c * dx + s * dy, -s * dx + c * dy
    diff = goals[:, 2] - starts[:, 2]
    b = diff - TWO_PI * np.round(diff * _INV_2PI)  # in [-pi, pi], small ones keep their precision
    b[np.abs(b) < SNAP] = 0.0
    b += TWO_PI * (b < 0.0)
    at = X * X + Y * Y < SNAP * SNAP
    X[at] = 0.0
    Y[at] = 0.0
    _snap_centres(X, Y, b, ~at)
    return X, Y, b


def _undone(X, Y, sb, cb) -> np.ndarray:
    """Where :func:`planners.words._near_tangencies` finds pairs to make tangent together."""
    near = np.zeros(len(X), dtype=np.int64)
    coincident = np.zeros(len(X), dtype=bool)
    inexact = np.zeros(len(X), dtype=bool)
    for start_side, goal_side, distance in CENTRE_SNAPS:
        d = _norm(*_centre_offset(X, Y, sb, cb, start_side, goal_side))
        within = np.abs(d - distance) <= _CENTRE_WINDOW
        if distance == 0.0:
            coincident |= within
        else:
            near += within
            inexact |= within & (d != distance)
    return (near >= 2) & ~coincident & inexact


def _snap_centres(X, Y, b, where) -> None:
    """:func:`planners.words.snap_centres`, in place, on the queries ``where``."""
    sb, cb = np.sin(b), np.cos(b)
    X0, Y0 = X.copy(), Y.copy()
    moved = np.zeros(len(X), dtype=bool)
    for start_side, goal_side, distance in CENTRE_SNAPS:
        vx, vy = _centre_offset(X, Y, sb, cb, start_side, goal_side)
        d = _norm(vx, vy)
        near = where & (np.abs(d - distance) <= _CENTRE_WINDOW) & (d != distance)
        if (start_side, goal_side, distance) == ("L", "L", 0.0):  # words._right_is_nearer
            right = _norm(*_centre_offset(X, Y, sb, cb, "R", "R"))
            near &= ~((right < d) | ((right == d) & (sb < 0.0)))
        if near.any():
            idx = np.flatnonzero(near)
            k = -1.0 if distance == 0.0 else (distance - d[idx]) / d[idx]
            X[idx] += k * vx[idx]
            Y[idx] += k * vy[idx]
            moved[idx] = True
    # the rare queries whose projections undid each other: the scalar code, query by query
    rows = np.flatnonzero(moved)
    for i in rows[_undone(X[rows], Y[rows], sb[rows], cb[rows])]:
        X[i], Y[i] = snap_centres(float(X0[i]), float(Y0[i]), float(b[i]))


def _csc_same(vx, vy, b, left):
    d = _norm(vx, vy)
    same = d < SNAP
    psi = np.arctan2(vy, vx)
    if left:
        t, q = _mod(psi), _mod(b - psi)
        t[same] = _mod(b[same])
    else:
        t, q = _mod(-psi), _mod(psi - b)
        t[same] = _mod(-b[same])
    q[same] = 0.0
    return t, np.where(same, 0.0, d), q


def _csc_cross(vx, vy, b, left_first):
    d = _norm(vx, vy)
    p = np.where(d < 2.0 + SNAP, 0.0, np.sqrt(np.maximum(d * d - 4.0, 0.0)))
    # psi = atan2(vy, vx) +- atan2(2, p), as one atan2 of the product (or quotient) of the two vectors
    if left_first:
        psi = np.arctan2(vy * p + 2.0 * vx, vx * p - 2.0 * vy)
        t, q = _mod(psi), _mod(psi - b)
    else:
        psi = np.arctan2(vy * p - 2.0 * vx, vx * p + 2.0 * vy)
        t, q = _mod(-psi), _mod(b - psi)
    missing = d < 2.0 - SNAP
    for arr in (t, p, q):
        arr[missing] = np.nan
    return t, p, q


def _ccc(c1y: float, c2x, c2y, b, left_outer, compact: bool = False):
    """Both solutions. The middle circle's centre is at 2r from both outer centres, at angle
    ``theta_v +- alpha`` from the first (``alpha = acos(D / 4)``) and ``theta_v + pi -+ alpha``
    from the second, so one atan2 and one acos give every arc. Only queries whose centres
    are within 4r are computed; the others are NaN, or with ``compact`` left out: then the
    result is ``(idx, solutions)``, the solutions of the queries ``idx`` only."""
    vx, vy = c2x, c2y - c1y
    d = _norm(vx, vy)
    idx = np.flatnonzero(d <= 4.0 + SNAP)
    m = len(d)
    out = []
    if len(idx) < m:
        vx, vy, d, b = vx[idx], vy[idx], d[idx], b[idx]
    same = d < SNAP
    theta_v = np.arctan2(vy, vx)
    alpha = np.arccos(np.minimum(0.25 * d, 1.0))
    for sign in (1.0, -1.0):
        to_mid = theta_v + sign * alpha  # direction from the first centre to the middle one
        from_second = theta_v + np.pi - sign * alpha  # from the second centre to the middle one
        if left_outer:
            psi1, psi2 = to_mid + 0.5 * np.pi, from_second + 0.5 * np.pi
            t, p, q = _mod(psi1), _mod_middle(psi1 - psi2), _mod(b - psi2)
            t[same] = _mod(b[same])
        else:
            psi1, psi2 = to_mid - 0.5 * np.pi, from_second - 0.5 * np.pi
            t, p, q = _mod(-psi1), _mod_middle(psi2 - psi1), _mod(psi2 - b)
            t[same] = _mod(-b[same])
        p[same] = 0.0 if sign > 0 else TWO_PI
        q[same] = 0.0
        if len(idx) < m and not compact:
            full = []
            for arr in (t, p, q):
                spread = np.full(m, np.nan)
                spread[idx] = arr
                full.append(spread)
            t, p, q = full
        out.append((t, p, q))
    return (idx, out) if compact else out


def _words(X: np.ndarray, Y: np.ndarray, b: np.ndarray, compact: bool = False) -> list:
    """The eight candidates as a list of ``(t, p, q)`` arrays, NaN where a word does not exist.

    With ``compact`` the CCC words come as ``(idx, (t, p, q))``: computed for the queries
    ``idx`` only, whose outer centres are close enough for one."""
    ahead = (X > 0.0) & (np.abs(Y) <= STRAIGHT_SNAP * np.maximum(1.0, X)) & ((b < SNAP) | (b > TWO_PI - SNAP))
    if ahead.any():
        Y, b = Y.copy(), b.copy()
        Y[ahead] = 0.0
        b[ahead] = 0.0
    sb, cb = np.sin(b), np.cos(b)
    glx, gly = X - sb, Y + cb
    grx, gry = X + sb, Y - cb
    lrl = _ccc(1.0, glx, gly, b, True, compact)
    rlr = _ccc(-1.0, grx, gry, b, False, compact)
    csc = [
        _csc_same(glx, gly - 1.0, b, True),
        _csc_same(grx, gry + 1.0, b, False),
        _csc_cross(grx, gry - 1.0, b, True),
        _csc_cross(glx, gly + 1.0, b, False),
    ]
    if compact:
        return csc + [(lrl[0], w) for w in lrl[1]] + [(rlr[0], w) for w in rlr[1]]
    return csc + [lrl[0], lrl[1], rlr[0], rlr[1]]


def _lengths(words: list) -> np.ndarray:
    out = np.empty((8, len(words[0][0])))
    for k, (t, p, q) in enumerate(words):
        np.add(t, p, out=out[k])
        out[k] += q
    return out


def _contenders(words: list, lengths: np.ndarray) -> np.ndarray:
    """Lengths with CCC words of a minor middle arc left out (see planners.dubins.can_be_shortest)."""
    out = lengths.copy()
    for k in range(4, 8):
        out[k][~(words[k][1] > np.pi)] = np.nan
    return out


def _best(words: list, lengths: np.ndarray):
    """Index (M,) of the shortest candidate with the scalar tie-break, and its length."""
    lengths = _contenders(words, lengths)
    lmin = np.nanmin(lengths, axis=0)
    tie = SHORTEST_TIE * (1.0 + lmin)
    nonzero = np.array([(t > 0.0).astype(np.int8) + (p > 0.0) + (q > 0.0) for t, p, q in words])
    key = np.where(lengths <= lmin + tie, nonzero * 8 + np.arange(8)[:, None], 10**6)
    return np.argmin(key, axis=0), lmin


def shortest_lengths(starts, goals, radius=1.0, words: bool = False):
    """Shortest path lengths (M,) in distance units; with ``words=True`` also the candidate
    labels (M,) of the shortest paths (``"LSL"``, ..., ``"RLR-"``; the segments may include
    zero-length ones, as in :func:`planners.dubins_paths`)."""
    s, g, r = _queries(starts, goals, radius)
    parts = _map_chunks(lambda a, b_, c: _shortest_chunk(a, b_, c, words), s, g, r)
    if not words:
        return np.concatenate(parts)
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def _shortest_chunk(s, g, r, words):
    if words:
        cands = _words(*relative(s, g, r))
        idx, lmin = _best(cands, _lengths(cands))
        return r * lmin, np.asarray(LABELS)[idx]
    cands = _words(*relative(s, g, r), compact=True)
    best = None
    for t, p, q in cands[:4]:
        total = t + p
        total += q
        best = total if best is None else np.fmin(best, total, out=best)
    for idx, (t, p, q) in cands[4:]:  # CCC, only where it exists; a minor middle arc never wins
        total = t + p
        total += q
        total[~(p > np.pi)] = np.nan
        best[idx] = np.fmin(best[idx], total)
    return r * best


def _ccc_short_long(cands, lengths, lm, tie):
    """Each CCC word's short and long lengths (NaN where it does not exist), with the
    scalar rule for the shortest path plus a loop (``ccc`` in ``planners.feasible._analyse``)."""
    loop = lm + TWO_PI
    short, long_ = {}, {}
    for w, (i, j) in _CCC.items():
        a, b = lengths[i], lengths[j]
        loop_a, loop_b = ((np.fmin(np.fmin(cands[k][0], cands[k][1]), cands[k][2]) <= LOOP_ARC)
                          & (np.abs(lengths[k] - loop) <= tie) for k in (i, j))
        genuine = np.fmax(np.where(loop_a | (a <= lm + tie), np.nan, a), np.where(loop_b | (b <= lm + tie), np.nan, b))
        either = loop_a | loop_b
        short[w] = np.where(either, lm, np.fmin(a, b))
        long_[w] = np.where(either, np.where(np.isnan(genuine), loop, genuine), np.fmax(a, b))
    return short, long_


def _nan_inf(a: np.ndarray) -> np.ndarray:
    return np.where(np.isnan(a), np.inf, a)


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
    def of(cls, sets) -> "FeasibleBatch":
        """The batch of the given :class:`planners.FeasibleLengths` (the inverse of :meth:`sets`)."""
        sets = list(sets)
        fields = [[fs.lm for fs in sets], [fs.l1 for fs in sets], [fs.l2 for fs in sets],
                  [REGIONS.index(fs.region) for fs in sets],
                  [fs.intervals[0][1] for fs in sets],
                  [fs.intervals[1][0] if len(fs.intervals) > 1 else math.inf for fs in sets],
                  [fs.radius for fs in sets]]
        return cls(*(np.array(f, dtype=np.int8 if k == 3 else float) for k, f in enumerate(fields)))


def feasible_lengths(starts, goals, radius=1.0) -> FeasibleBatch:
    """Feasible length sets of M queries (see :func:`planners.feasible_lengths` for the theory)."""
    s, g, r = _queries(starts, goals, radius)
    parts = _map_chunks(_feasible_chunk, s, g, r)
    return FeasibleBatch(*(np.concatenate(field) for field in zip(*parts)))


def _feasible_chunk(s, g, r) -> FeasibleBatch:
    X, Y, b = relative(s, g, r)
    cands = _words(X, Y, b)
    lengths = _lengths(cands)
    idx, lm = _best(cands, lengths)
    t, d, q = (np.choose(idx, [w[k] for w in cands]) for k in range(3))
    sb, cb = np.sin(b), np.cos(b)
    dr = _norm(X + sb, Y - cb + 1.0)
    dl = _norm(X - sb, Y + cb - 1.0)
    region = np.full(len(lm), 6, dtype=np.int8)
    for code, cond in reversed(list(enumerate([
        idx >= 4, t >= np.pi - SNAP, q >= np.pi - SNAP, d >= 4.0 - SNAP, dr >= 4.0 - SNAP, dl >= 4.0 - SNAP,
    ]))):
        region[cond] = code
    with np.errstate(invalid="ignore"):
        tie = TWIN_TIE * (1.0 + lm)
        short, long_ = _ccc_short_long(cands, lengths, lm, tie)
        l1 = np.maximum(np.fmax(_nan_inf(short["LRL"]), _nan_inf(short["RLR"])), lm)
        csc = lengths[:4]
        others = np.where(csc > lm + tie, csc, np.inf)
        others = _nan_inf(others).min(axis=0)
        l2 = np.minimum.reduce([lm + TWO_PI, _nan_inf(long_["LRL"]), _nan_inf(long_["RLR"]), others])
    nabla = region == 6
    coincident = lm == 0.0
    l1 = np.where(coincident, 0.0, l1)
    l2 = np.where(coincident, TWO_PI, l2)
    inf = np.full(len(lm), np.inf)
    parallel = (idx <= 1) & (t + q >= np.pi - SNAP)  # LSL/RSR turning through pi: the scalar rule
    first_hi = np.where(~parallel & (l1 < l2 - tie), l1, inf)
    first_hi = np.where(coincident, 0.0, first_hi)
    second_lo = np.where(np.isinf(first_hi), inf, l2)
    first_hi = np.where(nabla, first_hi, inf)
    second_lo = np.where(nabla, second_lo, inf)
    return FeasibleBatch(r * lm, np.where(nabla, r * l1, inf), np.where(nabla, r * l2, inf), region,
                         r * first_hi, r * second_lo, r)


def elongate(starts, goals, lengths, radius=1.0) -> list:
    """Paths of exactly ``lengths[i]`` from ``starts[i]`` to ``goals[i]`` (a list of M
    :class:`~planners.Path`), as :func:`planners.elongate` builds them.

    The feasibility test and the choice of strategy are vectorised; the closed forms (the
    shortest path itself, a stretched major arc of it, or the shortest path plus a stretched
    loop) are then assembled directly, and only the remaining queries go through the scalar
    :func:`planners.elongate` one by one. An infeasible length raises
    :class:`~planners.InfeasibleLengthError` for the first such query, naming its index.
    """
    from .dubins import build_path
    from .elongation import LENGTH_TOL, _with_loop, stretch
    from .elongation import elongate as elongate_one
    from .errors import InfeasibleLengthError
    from .feasible import feasible_lengths as feasible_one
    from .pose import Pose

    s, g, r = _queries(starts, goals, radius)
    want = real_array(lengths, "lengths")
    if want.shape != (s.shape[0],) or not np.all(np.isfinite(want)) or np.any(want < 0):
        raise ValueError(f"lengths must be {s.shape[0]} finite numbers >= 0")
    fb = feasible_lengths(s, g, r)
    bad = np.flatnonzero(~fb.contains(want))
    if bad.size:
        i = int(bad[0])
        err = InfeasibleLengthError.for_length(float(want[i]), feasible_one(s[i], g[i], r[i]))
        raise InfeasibleLengthError(f"query {i}: {err}", length=err.length, below=err.below, above=err.above,
                                    feasible=err.feasible)
    cands = _words(*relative(s, g, r))
    idx, lm = _best(cands, _lengths(cands))
    t, p, q = (np.choose(idx, [w[k] for w in cands]) for k in range(3))
    tol = LENGTH_TOL * np.maximum(want, r)
    exact = np.abs(want - r * lm) <= tol
    major = np.where(idx < 4, np.maximum(t, q), np.maximum(np.maximum(t, q), p)) >= np.pi - SNAP
    looped = want >= r * (lm + TWO_PI) - tol
    labels = np.asarray(LABELS)[idx]
    out = []
    for i in range(len(want)):
        if exact[i] or major[i] or looped[i]:
            start = Pose(float(s[i, 0]), float(s[i, 1]), float(s[i, 2]))
            base = build_path(start, float(r[i]), labels[i][:3], (t[i], p[i], q[i]))
            if exact[i]:
                out.append(base)
            elif major[i]:
                out.append(stretch(base, max(float(want[i]) - base.length, 0.0)))
            else:
                loop = _with_loop(start, float(r[i]), base)
                out.append(stretch(loop, max(float(want[i]) - loop.length, 0.0)))
        else:
            out.append(elongate_one(s[i], g[i], float(want[i]), float(r[i])))
    return out
