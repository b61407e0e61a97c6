"""Simultaneous arrival: the earliest common time at which every vehicle can be on its goal.

Vehicle ``i`` (speed ``v_i``, turning radius ``r_i``) can arrive at time ``T`` exactly
when ``v_i * T`` lies in its feasible set of lengths ``F_i``; the common times are the
intersection of the sets ``F_i / v_i``, and the schedule takes its smallest element (or the
smallest inside a window). The sets are exact, gaps included, so the answer is exact too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple


import numpy as np

from .elongation import elongate, elongations
from .errors import InfeasibleLengthError
from .feasible import FeasibleLengths, feasible_lengths
from .intervals import Intervals, earliest_common, intersect, intersect_all, scale
from .path import Path
from .pose import as_pose, per_vehicle, real
from .separation import Separation, flights, pair_minima

SEPARATION_HORIZON = 2.0  # a separated plan is looked for up to T = 2 t_m (or the window's end)
SEPARATION_STEP = 0.01  # and T is raised in steps of 1% of t_m (to the next common time)


def as_fleet(starts, goals, speeds=1.0, radii=1.0):
    """Validate a fleet: ``(starts, goals, speeds, radii)`` as lists of poses and float arrays."""
    starts = [as_pose(p, f"starts[{i}]") for i, p in enumerate(_rows(starts, "starts"))]
    goals = [as_pose(p, f"goals[{i}]") for i, p in enumerate(_rows(goals, "goals"))]
    if len(starts) != len(goals):
        raise ValueError(f"starts and goals must have the same number of poses; got {len(starts)} and {len(goals)}")
    if not starts:
        raise ValueError("the fleet is empty: give at least one start and one goal")
    n = len(starts)
    return starts, goals, per_vehicle(speeds, n, "speeds"), per_vehicle(radii, n, "radii")


def _rows(value, name: str):
    try:
        rows = list(value)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of poses (x, y, theta); got {value!r}") from None
    return rows


def feasible_times(starts, goals, speeds, radii) -> Tuple[list, list]:
    """Per vehicle, its :class:`FeasibleLengths` and the same set in time units (``/ v_i``)."""
    sets = [feasible_lengths(s, g, ri) for s, g, ri in zip(starts, goals, radii)]
    return sets, [scale(fs.intervals, 1.0 / vi) for fs, vi in zip(sets, speeds)]


@dataclass(frozen=True)
class Schedule:
    """A simultaneous arrival plan.

    ``arrival_time`` is the common time ``T``; ``lengths[i] = speeds[i] * T``;
    ``feasible[i]`` the vehicle's :class:`FeasibleLengths`; ``feasible_times[i]`` the same
    set in time units; ``common_times`` their intersection; ``paths[i]`` a path of exactly
    ``lengths[i]`` from ``starts[i]`` to ``goals[i]``; ``min_common_time`` the earliest
    common time with no window; ``separation`` (planned with ``separation > 0``) the
    closest approach of the fleet over ``[0, T]`` (:class:`~planners.Separation`), else
    ``None``; ``arrival_time - min_common_time`` is what keeping apart cost.
    """

    arrival_time: float
    min_common_time: float
    lengths: Tuple[float, ...]
    feasible: Tuple[FeasibleLengths, ...]
    feasible_times: Tuple[Intervals, ...]
    common_times: Intervals
    paths: Tuple[Path, ...]
    speeds: Tuple[float, ...]
    radii: Tuple[float, ...]
    separation: Optional[Separation] = None


def schedule_arrival(
    starts: Sequence[Sequence[float]],
    goals: Sequence[Sequence[float]],
    speeds=1.0,
    radii=1.0,
    window: Optional[Tuple[float, float]] = None,
    separation: float = 0.0,
) -> Schedule:
    """The earliest common arrival time of a fleet, and a path of the right length for each vehicle.

    ``starts`` and ``goals`` are sequences of poses ``(x, y, theta)``; ``speeds`` and
    ``radii`` a number or one per vehicle. With ``window=(t_lo, t_hi)`` the arrival time is
    the earliest common time inside the window; when there is none,
    :class:`InfeasibleLengthError` names the nearest common times outside the window and the
    vehicles that cannot arrive inside it at all.

    With ``separation > 0`` (distance units) every two vehicles, flying their paths at
    constant speed from ``t = 0``, stay at least ``separation`` apart over ``[0, T]``
    (measured by :func:`~planners.min_separation`). Among the paths of exactly ``v_i T``
    (:func:`~planners.elongation.elongations`) each vehicle in turn takes the one farthest
    from those already placed (the most constrained vehicles first; the pair in conflict
    first on a retry); ``T`` is raised above the collision-blind time, in steps of
    ``SEPARATION_STEP`` of it to the next common time, only when no choice works, up to
    ``SEPARATION_HORIZON`` times it (or the window's end). Past that,
    :class:`InfeasibleLengthError` names the best separation found and the pairs in conflict.
    ``separation=0`` plans exactly as without it.
    """
    separation = real(separation, "separation")
    if not (math.isfinite(separation) and separation >= 0.0):
        raise ValueError(f"separation must be a finite distance >= 0; got {separation!r}")
    starts, goals, v, r = as_fleet(starts, goals, speeds, radii)
    sets, times = feasible_times(starts, goals, v, r)
    common = intersect_all(times)
    if not common:  # cannot happen (every set ends in [l, inf)), kept as a guard against bad sets
        raise InfeasibleLengthError("the vehicles have no common feasible arrival time", feasible=common)
    t_min = common[0][0]
    if window is None:
        t = t_min
    else:
        t = _in_window(window, common, times)
    if separation > 0.0:
        t_end = SEPARATION_HORIZON * t if window is None else float(window[1])
        t, paths, apart = _separated(starts, goals, v, r, common, t, t_end, t_min, separation)
    else:
        paths, apart = tuple(elongate(s, g, vi * t, ri) for s, g, vi, ri in zip(starts, goals, v, r)), None
    lengths = tuple(float(vi * t) for vi in v)
    return Schedule(float(t), float(t_min), lengths, tuple(sets), tuple(times), common, paths,
                    tuple(map(float, v)), tuple(map(float, r)), apart)


def _parting(starts, separation: float) -> np.ndarray:
    """Per pair (N, N), ``separation`` where the two start closer than that, else 0: a
    contact at the start cannot be planned away, so such a pair must keep ``separation``
    only from the moment it first reaches it (see :func:`~planners.separation.pair_minima`)."""
    xy = np.array([s[:2] for s in starts])
    start_gap = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    return np.where(start_gap < separation, separation, 0.0)


def _separated(starts, goals, v, r, common: Intervals, t: float, t_end: float, t_min: float, separation: float):
    """The first common time from ``t`` on (to ``t_end``) with paths kept ``separation`` apart."""
    best = None
    parting = _parting(starts, separation)
    while t <= t_end:
        paths, apart = _place(starts, goals, v, r, t, separation, parting)
        if apart.distance >= separation:
            return t, paths, apart
        if best is None or apart.distance > best[1].distance:
            best = (t, apart, paths)
        later = earliest_common([common], lower=t + SEPARATION_STEP * t_min)
        if not later > t:
            break
        t = later
    t_best, apart, paths = best
    pairs, distance, _ = _fleet_minima(paths, v, t_best, parting)
    close = [pair for pair, d in zip(pairs, distance) if d < separation]
    raise InfeasibleLengthError(
        f"no plan keeps the vehicles {separation:.6g} apart for an arrival time up to {t_end:.6g}: the best, at "
        f"T = {t_best:.6g}, keeps them {apart.distance:.6g} apart; the pairs in conflict there: {close}",
        time=t_best, feasible=common,
    )


def _place(starts, goals, v, r, t: float, separation: float, parting: np.ndarray, tries: int = 3):
    """Paths of exactly ``v_i t``, placed vehicle by vehicle, and their closest approach
    (each pair counted once parted)."""
    options = [elongations(s, g, vi * t, ri) for s, g, vi, ri in zip(starts, goals, v, r)]
    moves = [flights(opts, [vi] * len(opts)) for opts, vi in zip(options, v)]
    n = len(options)
    order = sorted(range(n), key=lambda i: len(options[i]))
    best = None
    for _ in range(tries):
        choice: dict = {}
        for i in order:
            if not choice:
                choice[i] = 0
                continue
            placed = list(choice)
            table = moves[i] + [moves[j][choice[j]] for j in placed]
            k = len(moves[i])
            pairs = [(a, k + b) for a in range(k) for b in range(len(placed))]
            distance, _ = pair_minima(table, pairs, t, np.tile(parting[i, placed], k))
            slack = (distance.reshape(k, len(placed)) - separation).min(axis=1)
            choice[i] = int(np.argmax(slack))  # the first (elongate's own) on a tie
        paths = tuple(options[i][choice[i]] for i in range(n))
        pairs, distance, when = _fleet_minima(paths, v, t, parting)
        k = int(np.argmin(distance))
        apart = Separation(float(distance[k]), float(when[k]), pairs[k])
        if best is None or apart.distance > best[1].distance:
            best = (paths, apart)
        if apart.distance >= separation:
            break
        order = list(apart.pair) + [i for i in order if i not in apart.pair]  # the conflict first
    return best


def _fleet_minima(paths, v, t: float, parting: np.ndarray):
    """Every pair of the fleet, its closest approach over ``[0, t]`` once parted, and when
    (a fleet of one: the single non-pair ``(0, 0)``, never closer than inf)."""
    pairs = [(i, j) for i in range(len(paths)) for j in range(i + 1, len(paths))]
    if not pairs:
        return [(0, 0)], np.array([math.inf]), np.zeros(1)
    distance, when = pair_minima(flights(paths, v), pairs, t, [parting[p] for p in pairs])
    return pairs, distance, when


def _in_window(window, common: Intervals, times) -> float:
    try:
        t_lo, t_hi = (float(w) for w in window)
    except (TypeError, ValueError):
        raise ValueError(f"window must be (t_lo, t_hi); got {window!r}") from None
    if not (math.isfinite(t_lo) and t_lo >= 0 and t_hi >= t_lo) or math.isnan(t_hi):
        raise ValueError(f"window must satisfy 0 <= t_lo <= t_hi (t_hi may be inf); got {window!r}")
    for lo, hi in common:
        if hi >= t_lo and lo <= t_hi:
            return max(lo, t_lo)
    below = max((min(hi, t_lo) for lo, hi in common if lo <= t_lo), default=None)
    above = min((lo for lo, _ in common if lo >= t_hi), default=None)
    blockers = [i for i, ti in enumerate(times) if not intersect(ti, ((t_lo, t_hi),))]
    why = (f"vehicles {blockers} cannot arrive at any time in the window" if blockers else
           "every vehicle can arrive in the window on its own, but not at a common time")
    below_txt = "none" if below is None else f"{below:.12g}"
    above_txt = "none" if above is None else f"{above:.12g}"
    raise InfeasibleLengthError(
        f"no common arrival time in the window [{t_lo:.12g}, {t_hi:.12g}]: {why}; "
        f"nearest common times: below {below_txt}, above {above_txt}",
        time=t_lo, below=below, above=above, feasible=common,
    )
