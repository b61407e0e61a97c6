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


from .elongation import elongate
from .errors import InfeasibleLengthError
from .feasible import FeasibleLengths, feasible_lengths
from .intervals import Intervals, intersect, intersect_all, scale
from .path import Path
from .pose import as_pose, per_vehicle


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
    common time with no window.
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


def schedule_arrival(
    starts: Sequence[Sequence[float]],
    goals: Sequence[Sequence[float]],
    speeds=1.0,
    radii=1.0,
    window: Optional[Tuple[float, float]] = None,
) -> Schedule:
    """The earliest common arrival time of a fleet, and a path of the right length for each vehicle.

    ``starts`` and ``goals`` are sequences of poses ``(x, y, theta)``; ``speeds`` and
    ``radii`` a number or one per vehicle. With ``window=(t_lo, t_hi)`` the arrival time is
    the earliest common time inside the window; when there is none,
    :class:`InfeasibleLengthError` names the nearest common times outside the window and the
    vehicles that cannot arrive inside it at all.
    """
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
    lengths = tuple(float(vi * t) for vi in v)
    paths = tuple(elongate(s, g, length, ri) for s, g, length, ri in zip(starts, goals, lengths, r))
    return Schedule(float(t), float(t_min), lengths, tuple(sets), tuple(times), common, paths,
                    tuple(map(float, v)), tuple(map(float, r)))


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
