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
from typing import Any, Callable, NamedTuple, Optional, Sequence, Tuple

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
_PAIRS = 4096  # pairs whose pieces of time are worked out together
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
    moves: list,
    pairs: Sequence[Tuple[int, int]],
    horizon: float,
    leave: Optional[ArrayLike] = None,
    budget: Optional[Callable[[], None]] = None,
) -> Any:
    """Per pair ``(i, j)`` of ``moves`` (see :func:`flights`), the smallest distance over
    ``[0, horizon]`` and when: two arrays, in vectorised passes over groups of pairs.

    ``leave`` (one distance per pair, 0 for none) starts a pair's look only once its
    distance has first reached that much: for vehicles that start in contact, what counts
    is touching again after they have parted (as with the envs' contacts at the start). A
    pair that never parts by the horizon gets its smallest distance over the whole of it.

    Cost: a pair's motion is cut into at most ``MAX_CUTS`` pieces (``ValueError`` beyond:
    two vehicles that turn against each other through more than ``MAX_CUTS * MAX_TURN``
    rad, which no closed form shortens; see :func:`_pieces_of_pairs`); pairs are evaluated some
    ``_GROUP`` cuts at a time and the cuts ``_ROWS`` at a time, so memory is bounded by
    those, not by the length of the flights. ``budget``, if given, is called before each
    group (a search's clock: it raises to stop the work)."""
    table = _Pieces(*(np.concatenate(col) for col in zip(*moves)))
    first = np.cumsum([0] + [len(m.t0) for m in moves])
    parting = None if leave is None or not np.any(np.asarray(leave) > 0.0) else np.asarray(leave, dtype=float) ** 2
    distance, when = np.full(len(pairs), np.inf), np.zeros(len(pairs))
    pairs = list(pairs)
    for start in range(0, len(pairs), _PAIRS):
        block = np.arange(start, min(start + _PAIRS, len(pairs)))
        lo, hi, ka, kb, parts, owner = _pieces_of_pairs(moves, first, [pairs[k] for k in block], horizon)
        # groups of whole pairs of about _GROUP cuts each
        per_pair = np.bincount(owner, weights=parts, minlength=len(block))
        group_of = (np.cumsum(per_pair) - per_pair) // _GROUP
        for g in np.unique(group_of):
            if budget is not None:
                budget()
            ids = np.flatnonzero(group_of == g)
            rows = np.flatnonzero(np.isin(owner, ids))
            cuts = _expand(lo[rows], hi[rows], ka[rows], kb[rows], parts[rows])
            local = np.repeat(owner[rows] - ids[0], parts[rows])
            d, w = _group_minima(table, cuts, local, len(ids), None if parting is None else parting[block[ids]])
            distance[block[ids]], when[block[ids]] = d, w
    return distance, when


def _group_minima(table: _Pieces, cuts: tuple, owner: np.ndarray, n: int, leave2: Optional[np.ndarray]):
    """:func:`pair_minima` of a group of ``n`` pairs, given their cuts ``(t_lo, t_hi, ka,
    kb)``, the pair (0 .. n - 1) each cut belongs to, in order, and squared ``leave``."""
    t_lo, t_hi, ka, kb = cuts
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


def _pieces_of_pairs(moves: list, first: np.ndarray, pairs: list, horizon: float):
    """For every pair ``(i, j)`` of ``moves``, the pieces of time ``[lo, hi]`` over ``[0,
    horizon]`` on which both vehicles keep one motion, in order (arrays over the pieces of
    all pairs): their rows ``ka``, ``kb`` of the joint table, the number of cuts ``parts``
    each needs (no arc turning by more than ``MAX_TURN`` within a cut) and the pair
    ``owner`` (index into ``pairs``). In arrays over all the pairs at once.

    A piece's ends are the times either vehicle changes motion (and 0 and the horizon),
    each pair's sorted without repeats, as ``np.unique`` gives them; the row of a vehicle
    on a piece is its last motion begun by the piece's middle (``searchsorted(t0, mid,
    "right") - 1``, here counted along the merged times, which is the same).

    Where the pair's relative motion repeats (both vehicles turning at the same rate
    ``speed / radius``, either way round, or one turning and the other standing still: its
    squared distance then has the period ``2 pi / rate``) a piece of more than
    ``_REPEATS`` (8) periods is looked at over its first period only, which holds every
    distance it reaches and the earliest time of its closest one (the later periods differ
    only by the rounding of their larger times: ~1e-14 of the distance). No path this
    package builds turns that long. ``ValueError`` when a pair needs more than
    ``MAX_CUTS`` cuts."""
    n = len(pairs)
    ii = np.array([i for i, _ in pairs], dtype=np.intp)
    jj = np.array([j for _, j in pairs], dtype=np.intp)
    size = np.diff(first)
    # every pair's times: vehicle i's (tag 0), vehicle j's (tag 1), then 0 and the horizon (tag 2)
    count = size[ii] + size[jj] + 2
    pair_of = np.repeat(np.arange(n), count)
    offset = np.cumsum(count) - count
    local = np.arange(len(pair_of)) - offset[pair_of]
    from_i = local < size[ii][pair_of]
    from_j = ~from_i & (local < (size[ii] + size[jj])[pair_of])
    t0_all = np.concatenate([m.t0 for m in moves])
    index = np.where(from_i, first[ii][pair_of] + local, first[jj][pair_of] + local - size[ii][pair_of])
    extra = local - (size[ii] + size[jj])[pair_of]
    value = np.where(from_i | from_j, t0_all[np.minimum(index, len(t0_all) - 1)], np.where(extra == 0, 0.0, horizon))
    order = np.lexsort((value, pair_of))
    value, pair_of, from_i, from_j = value[order], pair_of[order], from_i[order], from_j[order]
    # how many of each vehicle's times are at or before each entry (within its pair)
    base_i = np.cumsum(from_i) - from_i
    base_j = np.cumsum(from_j) - from_j
    head = np.r_[True, pair_of[1:] != pair_of[:-1]]
    seen_i = np.cumsum(from_i) - np.maximum.accumulate(np.where(head, base_i, 0))
    seen_j = np.cumsum(from_j) - np.maximum.accumulate(np.where(head, base_j, 0))
    # the pair's cut times: its distinct times in [0, horizon] (the last of each run of equals counts)
    last = np.r_[(pair_of[1:] != pair_of[:-1]) | (value[1:] != value[:-1]), True]
    keep = last & (value >= 0.0) & (value <= horizon)
    c_pair, c_time, c_i, c_j = pair_of[keep], value[keep], seen_i[keep], seen_j[keep]
    # consecutive cut times of one pair bound a piece; a pair with one cut time has the piece [0, 0]
    follows = c_pair[1:] == c_pair[:-1]
    lo, hi, owner = c_time[:-1][follows], c_time[1:][follows], c_pair[:-1][follows]
    lo_i, hi_i, lo_j, hi_j = c_i[:-1][follows], c_i[1:][follows], c_j[:-1][follows], c_j[1:][follows]
    pieces = np.bincount(owner, minlength=n)
    single = np.flatnonzero(pieces == 0)
    if single.size:  # horizon 0: np.zeros(1) as both ends, the vehicles' first motions
        one = np.flatnonzero(np.r_[True, c_pair[1:] != c_pair[:-1]])
        at = one[np.searchsorted(c_pair[one], single)]
        rows = np.searchsorted(owner, single)
        owner = np.insert(owner, rows, single)
        lo, hi = np.insert(lo, rows, 0.0), np.insert(hi, rows, 0.0)
        zero = c_time[at] <= 0.0
        n_i, n_j = np.where(zero, c_i[at], 0), np.where(zero, c_j[at], 0)
        lo_i, hi_i = np.insert(lo_i, rows, n_i), np.insert(hi_i, rows, n_i)
        lo_j, hi_j = np.insert(lo_j, rows, n_j), np.insert(hi_j, rows, n_j)
    mid = 0.5 * (lo + hi)
    ka = np.where(mid == hi, hi_i, lo_i) - 1 + first[ii][owner]
    kb = np.where(mid == hi, hi_j, lo_j) - 1 + first[jj][owner]
    table_speed = np.concatenate([m.speed for m in moves])
    table_sign = np.abs(np.concatenate([m.sign for m in moves]))
    table_radius = np.concatenate([m.radius for m in moves])
    rate_a = table_speed[ka] * table_sign[ka] / table_radius[ka]
    rate_b = table_speed[kb] * table_sign[kb] / table_radius[kb]
    rate = np.maximum(rate_a, rate_b)
    periodic = (rate > 0.0) & ((rate_a == rate_b) | (table_speed[ka] == 0.0) | (table_speed[kb] == 0.0))
    if periodic.any():
        with np.errstate(divide="ignore"):
            period = TWO_PI / rate
        hi = np.where(periodic & (hi - lo > _REPEATS * period), lo + period, hi)
    turn = rate * (hi - lo)
    parts = np.maximum(1, np.ceil(turn / MAX_TURN)).astype(np.int64)
    total = np.bincount(owner, weights=parts, minlength=n)
    over = np.flatnonzero(total > MAX_CUTS)
    if over.size:
        k = int(over[0])
        raise ValueError(
            f"vehicles {pairs[k][0]} and {pairs[k][1]} turn through {float(turn[owner == k].sum()):.3g} rad against "
            f"each other by the horizon {horizon:.6g}: their closest approach would take {int(total[k]):,} cuts of "
            f"{MAX_TURN} rad, more than MAX_CUTS = {MAX_CUTS:,} (no closed form shortens turning at different rates); "
            f"shorten the horizon"
        )
    return lo, hi, ka, kb, parts, owner


def _expand(lo, hi, ka, kb, parts):
    """The cuts ``(t_lo, t_hi, ka, kb)`` of pieces ``[lo, hi]``, each cut into ``parts``
    equal ones (the last ends at ``hi`` exactly)."""
    rep = np.repeat(np.arange(len(lo)), parts)
    step = np.arange(len(rep)) - np.repeat(np.cumsum(parts) - parts, parts)
    width = (hi - lo)[rep] / parts[rep]
    t_lo = lo[rep] + step * width
    t_hi = np.where(step == parts[rep] - 1, hi[rep], t_lo + width)
    return t_lo, t_hi, ka[rep], kb[rep]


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
