"""The smallest distance between vehicles flying their paths at the same time.

Vehicle ``i`` waits at its path's start until ``start_times[i]``, flies the path at the
constant speed ``speeds[i]``, and then stays at its end. Every pair's motion is cut where
either vehicle changes segment; on each piece both move in closed form (a straight, an
arc, or standing still), and the piece is cut again so that no arc turns by more than
``MAX_TURN`` (0.1 rad) within it. On such a cut the squared distance ``f`` has its
minimum at an end or at the one root of ``f'`` between ends where ``f'`` changes sign
(found by bisection to the last bit of the time): closest approach per pair of pieces,
not sampling. Tolerance: the distance is exact to ``1e-9`` of the scale (the largest
coordinate, path length or distance involved); a dip narrower than one cut that does not
show in the sign of ``f'`` at its ends is the one thing this can miss, and the tests
against dense sampling of random fleets find none.

Cost: about 1 us a cut, at most ``MAX_CUTS`` (1e6) cuts a pair (``ValueError`` beyond);
a stretch on which the pair's relative motion repeats (both turning at one rate, or one
turning and the other still) is cut over one period only once it lasts more than
``_REPEATS`` (8) of them; pairs and cuts are evaluated in groups, so memory does not grow
with the flights' lengths.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from .constants import TWO_PI
from .path import Path
from .pose import check_speeds, per_vehicle, real, real_array

MAX_TURN = 0.1  # radians an arc may turn within one cut
# cuts of one pair's motion (about 1 us each): two vehicles turning against each other at
# different rates through more than MAX_CUTS * MAX_TURN = 1e5 rad (16,000 turns) are refused
MAX_CUTS = 1_000_000
_BISECTIONS = 64  # halvings of a cut: below the resolution of its times
_REPEATS = 8  # periods of a repeating relative motion beyond which only its first is looked at
_GROUP = 1 << 18  # cuts of the pairs evaluated together (memory: ~100 bytes a cut)
_ROWS = 1 << 16  # cuts whose motions are gathered at once (the bisection's temporaries)


class Separation(NamedTuple):
    """``distance`` (distance units) between the two vehicles ``pair = (i, j)``, ``i < j``,
    at ``time``: the smallest over every pair and every time in ``[0, horizon]``."""

    distance: float
    time: float
    pair: Tuple[int, int]


class _Pieces(NamedTuple):
    """A vehicle's motion: from ``t0`` it moves from ``(x, y, theta)`` at ``speed`` turning
    ``sign`` (1 left, -1 right, 0 straight) on ``radius`` (arrays, one row a piece)."""

    t0: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    sign: np.ndarray
    radius: np.ndarray
    speed: np.ndarray


def _pieces(path: Path, speed: float, start_time: float) -> _Pieces:
    rows = [(0.0, *path.start, 0.0, math.inf, 0.0)]  # waiting at the start
    offsets, knots = path._knots()
    t = start_time
    for seg, knot in zip(path.segments, knots):
        if seg.length > 0.0:
            rows.append((t, *knot, {"L": 1.0, "R": -1.0, "S": 0.0}[seg.kind], seg.radius, speed))
            t += seg.length / speed
    rows.append((t, *knots[-1], 0.0, math.inf, 0.0))  # parked at the end
    return _Pieces(*(np.array(col) for col in zip(*rows)))


class _Moving(NamedTuple):
    """The pieces of a set of cuts, gathered once: their motion at any times is then plain
    arithmetic on arrays (the bisections evaluate it some sixty times)."""

    t0: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    sin0: np.ndarray
    cos0: np.ndarray
    sign: np.ndarray
    radius: np.ndarray
    speed: np.ndarray
    turning: np.ndarray

    @classmethod
    def of(cls, p: _Pieces, k: np.ndarray) -> "_Moving":
        sign = p.sign[k]
        turning = sign != 0.0
        th = p.theta[k]
        return cls(
            p.t0[k],
            p.x[k],
            p.y[k],
            th,
            np.sin(th),
            np.cos(th),
            sign,
            np.where(turning, p.radius[k], 1.0),
            p.speed[k],
            turning,
        )

    def take(self, rows: np.ndarray) -> "_Moving":
        return _Moving(*(field[rows] for field in self))

    def at(self, t: np.ndarray):
        s = self.speed * (t - self.t0)
        heading = self.theta + self.sign * s / self.radius
        sh, ch = np.sin(heading), np.cos(heading)
        arc = self.sign * self.radius
        x = np.where(self.turning, self.x + arc * (sh - self.sin0), self.x + s * self.cos0)
        y = np.where(self.turning, self.y - arc * (ch - self.cos0), self.y + s * self.sin0)
        return x, y, self.speed * ch, self.speed * sh


def _end_time(p: _Pieces) -> float:
    return float(p.t0[-1])


def min_separation(
    paths: Sequence[Path],
    speeds: ArrayLike = 1.0,
    start_times: ArrayLike = 0.0,
    horizon: Optional[float] = None,
) -> Separation:
    """The closest approach of vehicles flying ``paths`` (see the module docstring).

    ``speeds`` and ``start_times`` are one number or one per path; ``horizon`` (default:
    when the last vehicle has finished, after which nothing moves) bounds the times looked
    at, ``[0, horizon]``. Needs two paths or more; raises ``ValueError`` for bad input.
    """
    try:
        paths = list(paths)
    except TypeError:
        raise ValueError(f"paths must be a sequence of planners.Path; got {paths!r}") from None
    if len(paths) < 2 or not all(isinstance(p, Path) for p in paths):
        raise ValueError(f"paths must be two or more planners.Path; got {len(paths)} item(s)")
    n = len(paths)
    v = check_speeds(per_vehicle(speeds, n, "speeds"))
    t_start = real_array(start_times, "start_times")
    t_start = np.full(n, float(t_start)) if t_start.ndim == 0 else t_start
    if t_start.shape != (n,) or not np.all(np.isfinite(t_start)) or np.any(t_start < 0):
        raise ValueError(f"start_times must be one time >= 0 or one per path ({n}); got {start_times!r}")
    shift = float(t_start.min())  # times from the first start: precision does not depend on the clock
    motions = [_pieces(p, float(vi), float(ti) - shift) for p, vi, ti in zip(paths, v, t_start)]
    end = max(_end_time(m) for m in motions) + shift
    if horizon is None:
        horizon = end
    else:
        horizon = real(horizon, "horizon")
        if not (math.isfinite(horizon) and horizon >= 0):
            raise ValueError(f"horizon must be a finite time >= 0; got {horizon!r}")
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    distance, time = pair_minima(motions, pairs, max(horizon - shift, 0.0))
    k = int(np.argmin(distance))
    return Separation(float(distance[k]), float(time[k]) + shift, pairs[k])


def flights(paths: Sequence[Path], speeds: Sequence[float]) -> list:
    """The motions of vehicles flying ``paths`` at ``speeds`` from time 0 (trusted input:
    for :func:`pair_minima`, which a planner calls many times)."""
    return [_pieces(p, float(v), 0.0) for p, v in zip(paths, speeds)]


def positions(moves: list, times: np.ndarray) -> np.ndarray:
    """Where each of ``moves`` (see :func:`flights`) is at ``times``: an ``(M, K, 2)`` array."""
    table = _Pieces(*(np.concatenate(col) for col in zip(*moves)))
    first = np.cumsum([0] + [len(m.t0) for m in moves])
    rows = np.concatenate([f + np.searchsorted(m.t0, times, side="right") - 1 for f, m in zip(first, moves)])
    x, y, _, _ = _Moving.of(table, rows).at(np.tile(times, len(moves)))
    return np.stack([x, y], axis=-1).reshape(len(moves), len(times), 2)


def pair_minima(
    moves: list, pairs: Sequence[Tuple[int, int]], horizon: float, leave: Optional[ArrayLike] = None
) -> Any:
    """Per pair ``(i, j)`` of ``moves`` (see :func:`flights`), the smallest distance over
    ``[0, horizon]`` and when: two arrays, in vectorised passes over groups of pairs.

    ``leave`` (one distance per pair, 0 for none) starts a pair's look only once its
    distance has first reached that much: for vehicles that start in contact, what counts
    is touching again after they have parted (as with the envs' contacts at the start). A
    pair that never parts by the horizon gets its smallest distance over the whole of it.

    Cost: a pair's motion is cut into at most ``MAX_CUTS`` pieces (``ValueError`` beyond:
    two vehicles that turn against each other through more than ``MAX_CUTS * MAX_TURN``
    rad, which no closed form shortens; see :func:`_cuts`); pairs are evaluated some
    ``_GROUP`` cuts at a time and the cuts ``_ROWS`` at a time, so memory is bounded by
    those, not by the length of the flights."""
    table = _Pieces(*(np.concatenate(col) for col in zip(*moves)))
    first = np.cumsum([0] + [len(m.t0) for m in moves])
    parting = None if leave is None or not np.any(np.asarray(leave) > 0.0) else np.asarray(leave, dtype=float) ** 2
    distance, when = np.full(len(pairs), np.inf), np.zeros(len(pairs))
    group: list = []
    size = 0
    for k, (i, j) in enumerate(pairs):
        group.append((k, _cuts(moves[i], moves[j], first[i], first[j], horizon, (i, j))))
        size += len(group[-1][1][0])
        if size >= _GROUP or k == len(pairs) - 1:
            ids = np.array([g for g, _ in group])
            d, w = _group_minima(table, [c for _, c in group], None if parting is None else parting[ids])
            distance[ids], when[ids] = d, w
            group, size = [], 0
    return distance, when


def _group_minima(table: _Pieces, cuts: list, leave2: Optional[np.ndarray]):
    """:func:`pair_minima` of a group of pairs, given their cuts (and squared ``leave``)."""
    n = len(cuts)
    owner = np.repeat(np.arange(n), [len(c[0]) for c in cuts])
    t_lo, t_hi, ka, kb = (np.concatenate(col) for col in zip(*cuts))
    if leave2 is None:
        return _per_pair(table, ka, kb, t_lo, t_hi, owner, n)
    parted_lo, keep = _after_parting(table, ka, kb, t_lo, t_hi, owner, leave2)
    distance, when = _per_pair(table, ka[keep], kb[keep], parted_lo[keep], t_hi[keep], owner[keep], n)
    never = np.isin(owner, np.flatnonzero(~np.isin(np.arange(n), owner[keep])))
    if never.any():  # closer than ``leave`` all along: their closest approach over the whole horizon
        d, w = _per_pair(table, ka[never], kb[never], t_lo[never], t_hi[never], owner[never], n)
        hit = np.isfinite(d)
        distance[hit], when[hit] = d[hit], w[hit]
    return distance, when


def _per_pair(table: _Pieces, ka, kb, t_lo, t_hi, owner, n: int):
    """The smallest distance of each of ``n`` pairs over its cuts, and when (``inf`` for a
    pair with no cut)."""
    f, t = _closest(table, ka, kb, t_lo, t_hi)
    best = np.full(n, np.inf)
    np.minimum.at(best, owner, f)
    pick = np.flatnonzero(f == best[owner])
    when = np.zeros(n)
    when[owner[pick][::-1]] = t[pick][::-1]  # the earliest cut reaching the minimum
    return np.sqrt(np.maximum(best, 0.0)), when


def _cuts(a: _Pieces, b: _Pieces, a_first: int, b_first: int, horizon: float, pair: Tuple[int, int] = (0, 1)):
    """The cuts ``[t_lo, t_hi]`` of a pair's motion over ``[0, horizon]`` and the pieces
    (rows of the joint table) each vehicle is on there.

    Where the pair's relative motion repeats (both vehicles turning at the same rate
    ``speed / radius``, either way round, or one turning and the other standing still: its
    squared distance then has the period ``2 pi / rate``) a stretch of more than
    ``_REPEATS`` (8) periods is looked at over its first period only, which holds every
    distance it reaches and the earliest time of its closest one (the later periods differ
    only by the rounding of their larger times: ~1e-14 of the distance). No path this
    package builds turns that long. ``ValueError`` when the cuts are more than ``MAX_CUTS``."""
    cuts = np.unique(np.concatenate([a.t0, b.t0, [0.0, horizon]]))
    cuts = cuts[(cuts >= 0.0) & (cuts <= horizon)]
    lo, hi = (cuts[:-1], cuts[1:]) if len(cuts) > 1 else (np.zeros(1), np.zeros(1))
    mid = 0.5 * (lo + hi)
    ka = np.searchsorted(a.t0, mid, side="right") - 1
    kb = np.searchsorted(b.t0, mid, side="right") - 1
    rate_a = a.speed[ka] * np.abs(a.sign[ka]) / a.radius[ka]
    rate_b = b.speed[kb] * np.abs(b.sign[kb]) / b.radius[kb]
    rate = np.maximum(rate_a, rate_b)
    periodic = (rate > 0.0) & ((rate_a == rate_b) | (a.speed[ka] == 0.0) | (b.speed[kb] == 0.0))
    if periodic.any():
        with np.errstate(divide="ignore"):
            period = TWO_PI / rate
        hi = np.where(periodic & (hi - lo > _REPEATS * period), lo + period, hi)
    # cut again so that no arc turns by more than MAX_TURN within a cut
    turn = rate * (hi - lo)
    parts = np.maximum(1, np.ceil(turn / MAX_TURN)).astype(np.int64)
    total = int(parts.sum())
    if total > MAX_CUTS:
        raise ValueError(
            f"vehicles {pair[0]} and {pair[1]} turn through {float(turn.sum()):.3g} rad against each other by the "
            f"horizon {horizon:.6g}: their closest approach would take {total:,} cuts of {MAX_TURN} rad, more than "
            f"MAX_CUTS = {MAX_CUTS:,} (no closed form shortens turning at different rates); shorten the horizon"
        )
    rep = np.repeat(np.arange(len(lo)), parts)
    step = np.arange(len(rep)) - np.repeat(np.cumsum(parts) - parts, parts)
    width = (hi - lo)[rep] / parts[rep]
    t_lo = lo[rep] + step * width
    t_hi = np.where(step == parts[rep] - 1, hi[rep], t_lo + width)
    return t_lo, t_hi, ka[rep] + a_first, kb[rep] + b_first


def _chunked(func, n: int, *arrays):
    """``func(*chunk)`` over chunks of ``_ROWS`` rows of ``arrays`` (a row's result does not
    depend on the others), its outputs concatenated."""
    if n <= _ROWS:
        return func(*arrays)
    parts = [func(*(x[k : k + _ROWS] for x in arrays)) for k in range(0, n, _ROWS)]
    return tuple(np.concatenate(col) for col in zip(*parts))


def _gap(a: "_Moving", b: "_Moving", t):
    """Squared distance ``f`` of motions ``a`` and ``b`` at times ``t``, and ``f' / 2``."""
    xa, ya, ua, va = a.at(t)
    xb, yb, ub, vb = b.at(t)
    dx, dy = xa - xb, ya - yb
    return dx * dx + dy * dy, dx * (ua - ub) + dy * (va - vb)


def _after_parting(table: _Pieces, ka, kb, t_lo, t_hi, owner, leave2):
    """The cuts from the moment each pair's squared distance first reaches ``leave2``: the
    new cut starts and the cuts kept. A pair whose distance reaches it inside a cut (its
    end at or above it) parts where the bisection of ``f - leave2`` finds; an excursion
    above it strictly inside one cut of 0.1 rad, both ends below, is not seen."""
    need = leave2[owner]

    def ends(ka, kb, t_lo, t_hi):
        a, b = _Moving.of(table, ka), _Moving.of(table, kb)
        return _gap(a, b, t_lo)[0], _gap(a, b, t_hi)[0]

    f_lo, f_hi = _chunked(ends, len(t_lo), ka, kb, t_lo, t_hi)
    reached = (f_hi >= need) | (need == 0.0)
    first_cut = np.full(len(leave2), len(t_lo))
    np.minimum.at(first_cut, owner[reached], np.flatnonzero(reached))
    index = np.arange(len(t_lo))
    keep = index >= first_cut[owner]
    rows = np.flatnonzero((index == first_cut[owner]) & (f_lo < need))
    a, b, need = _Moving.of(table, ka[rows]), _Moving.of(table, kb[rows]), need[rows]
    left, right = t_lo[rows], t_hi[rows]
    for _ in range(_BISECTIONS):
        centre = 0.5 * (left + right)
        below = _gap(a, b, centre)[0] < need
        left = np.where(below, centre, left)
        right = np.where(below, right, centre)
    t_lo = t_lo.copy()
    t_lo[rows] = right
    return t_lo, keep


def _closest(table: _Pieces, ka, kb, t_lo, t_hi):
    """Per cut, the smallest squared distance of pieces ``ka`` and ``kb`` and when (``_ROWS``
    cuts at a time)."""
    return _chunked(lambda *rows: _closest_rows(table, *rows), len(t_lo), ka, kb, t_lo, t_hi)


def _closest_rows(table: _Pieces, ka, kb, t_lo, t_hi):
    a, b = _Moving.of(table, ka), _Moving.of(table, kb)
    f_lo, d_lo = _gap(a, b, t_lo)
    f_hi, d_hi = _gap(a, b, t_hi)
    rows = np.flatnonzero((d_lo < 0.0) & (d_hi > 0.0))  # f falls, then rises: its minimum is inside
    a, b = a.take(rows), b.take(rows)
    left, right = t_lo[rows], t_hi[rows]
    for _ in range(_BISECTIONS):
        centre = 0.5 * (left + right)
        falling = _gap(a, b, centre)[1] < 0.0
        left = np.where(falling, centre, left)
        right = np.where(falling, right, centre)
    t_in = np.full(len(t_lo), 0.0)
    f_in = np.full(len(t_lo), np.inf)
    t_in[rows] = 0.5 * (left + right)
    f_in[rows] = _gap(a, b, t_in[rows])[0]
    f = np.stack([f_lo, f_hi, f_in])
    t = np.stack([t_lo, t_hi, t_in])
    pick = np.argmin(f, axis=0)
    cols = np.arange(len(t_lo))
    return f[pick, cols], t[pick, cols]
