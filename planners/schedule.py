"""Simultaneous arrival: the earliest common time at which every vehicle can be on its goal.

Vehicle ``i`` (speed ``v_i``, turning radius ``r_i``) can arrive at time ``T`` exactly
when ``v_i * T`` lies in its feasible set of lengths ``F_i``; the common times are the
intersection of the sets ``F_i / v_i``, and the schedule takes its smallest element (or the
smallest inside a window). The sets are exact, gaps included, so the answer is exact too.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike

from .deconflict import BAND, Compatibility, choose, widest
from .elongation import elongate, elongations, length_bound_message, max_length
from .errors import BudgetExceededError, InfeasibleLengthError
from .feasible import FeasibleLengths, feasible_lengths
from .intervals import Intervals, earliest_common, intersect, intersect_all, scale
from .path import Path
from .pose import MAX_COORD, Pose, as_pose, check_speeds, is_real, per_vehicle, problem_scale, real
from .separation import Separation, flights, pair_minima

SEPARATION_HORIZON = 2.0  # a separated plan is looked for up to T = 2 t_m (or the window's end)
SEPARATION_STEP = 0.01  # on a grid of 1% of t_m (each point moved up to the next common time)


def as_fleet(
    starts: ArrayLike, goals: ArrayLike, speeds: ArrayLike = 1.0, radii: ArrayLike = 1.0
) -> Tuple[List[Pose], List[Pose], np.ndarray, np.ndarray]:
    """Validate a fleet: ``(starts, goals, speeds, radii)`` as lists of poses and float arrays."""
    starts = [as_pose(p, f"starts[{i}]") for i, p in enumerate(_rows(starts, "starts"))]
    goals = [as_pose(p, f"goals[{i}]") for i, p in enumerate(_rows(goals, "goals"))]
    if len(starts) != len(goals):
        raise ValueError(f"starts and goals must have the same number of poses; got {len(starts)} and {len(goals)}")
    if not starts:
        raise ValueError("the fleet is empty: give at least one start and one goal")
    n = len(starts)
    return starts, goals, check_speeds(per_vehicle(speeds, n, "speeds")), per_vehicle(radii, n, "radii")


def _rows(value, name: str):
    try:
        rows = list(value)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of poses (x, y, theta); got {value!r}") from None
    return rows


def arrival_times(sets: Sequence[FeasibleLengths], speeds: Any) -> List[Intervals]:
    """Per vehicle, the times at which it can be on its goal: its feasible set of lengths
    ``sets[i]`` (distance units) with every bound divided by its speed ``speeds[i]``
    (distance units per time unit; a number is every vehicle's): ``scale(intervals, 1.0 /
    v)``, ``v`` as given (a numpy speed gives numpy bounds)."""
    sets = list(sets)
    if is_real(speeds):
        speeds = [speeds] * len(sets)
    return [scale(fs.intervals, 1.0 / v) for fs, v in zip(sets, speeds)]


def earliest_arrival(sets: Sequence[FeasibleLengths], speeds: Any, lower: float = 0.0) -> float:
    """The earliest common arrival time ``T >= lower`` (time units) of a fleet: the
    smallest ``T`` at which every vehicle ``i``, with feasible set of lengths ``sets[i]``
    (distance units) and speed ``speeds[i]`` (distance per time unit; a number is every
    vehicle's), can be on its goal, ``speeds[i] * T`` in ``sets[i]``. The intersection of
    the :func:`arrival_times`, by :func:`~planners.intervals.earliest_common` (which raises
    ``ValueError`` if it is empty: never, for sets that end in ``[l, inf)``)."""
    return float(earliest_common(arrival_times(sets, speeds), lower=lower))


def feasible_times(
    starts: Sequence[Pose], goals: Sequence[Pose], speeds: Any, radii: Union[Sequence[float], np.ndarray]
) -> Tuple[list, list]:
    """Per vehicle, its :class:`FeasibleLengths` and the same set in time units (``/ v_i``,
    :func:`arrival_times`)."""
    sets = [feasible_lengths(s, g, ri) for s, g, ri in zip(starts, goals, radii)]
    return sets, arrival_times(sets, speeds)


@dataclass(frozen=True)
class Schedule:
    """A simultaneous arrival plan.

    ``arrival_time`` is the common time ``T``; ``lengths[i] = speeds[i] * T``;
    ``feasible[i]`` the vehicle's :class:`FeasibleLengths`; ``feasible_times[i]`` the same
    set in time units; ``common_times`` their intersection; ``paths[i]`` a path of exactly
    ``lengths[i]`` from ``starts[i]`` to ``goals[i]``; ``min_common_time`` the earliest
    common time with no window (the collision-blind ``t_m``); ``separation`` the distance
    the plan was asked to keep (0: none).

    ``closest_approach`` (:class:`~planners.Separation`) is where the fleet, flying the paths
    from ``t = 0``, comes closest over ``[0, T]`` (:func:`~planners.min_separation`, exact to
    1e-9 of the scale; pairs that start closer than ``separation`` count from the moment
    they part); ``min_separation`` is its distance (``inf`` for one vehicle); ``conflicts``
    the pairs closer than ``separation``, closest first; ``delay`` is ``T - t_m``, what
    keeping apart (or a window) cost. ``pair_minima`` holds every pair's closest approach
    (pairs, distances, times) when the planner measured them, else it is measured on demand.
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
    separation: float = 0.0
    pair_minima: Optional[tuple] = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def _minima(self) -> tuple:
        if self.pair_minima is not None:
            return self.pair_minima
        return _fleet_minima(self.paths, self.speeds, self.arrival_time, self.separation)

    @property
    def closest_approach(self) -> Separation:
        pairs, distance, when = self._minima
        k = int(np.argmin(distance))
        return Separation(float(distance[k]), float(when[k]), pairs[k])

    @property
    def min_separation(self) -> float:
        return self.closest_approach.distance

    @property
    def conflicts(self) -> list:
        pairs, distance, _ = self._minima
        return [pairs[k] for k in np.argsort(distance, kind="stable") if distance[k] < self.separation]

    @property
    def delay(self) -> float:
        return self.arrival_time - self.min_common_time


def schedule_arrival(
    starts: ArrayLike,
    goals: ArrayLike,
    speeds: ArrayLike = 1.0,
    radii: ArrayLike = 1.0,
    window: Optional[Tuple[float, float]] = None,
    separation: float = 0.0,
    max_seconds: Optional[float] = None,
) -> Schedule:
    """The earliest common arrival time of a fleet, and a path of the right length for each vehicle.

    ``starts`` and ``goals`` are sequences of poses ``(x, y, theta)``; ``speeds`` and
    ``radii`` a number or one per vehicle. With ``window=(t_lo, t_hi)`` the arrival time is
    the earliest common time inside the window (one that misses the common times by no more
    than the sets' membership tolerance, ``MEMBER_TOL`` relative to ``max(v_i T, r_i)``, the
    rule :func:`schedule_at` applies, gets its end nearest them); when there is none,
    :class:`InfeasibleLengthError` names the nearest common times outside the window and the
    vehicles that cannot arrive inside it at all.

    With ``separation > 0`` (distance units) every two vehicles, flying their paths at
    constant speed from ``t = 0``, stay at least ``separation`` apart over ``[0, T]``
    (exactly, see :mod:`planners.deconflict`; two that start closer keep it from the moment
    they first part). Among the paths of exactly ``v_i T``
    (:func:`~planners.elongation.elongations`) one per vehicle is chosen that keeps every
    pair apart. ``T`` is raised above the collision-blind time ``t_m`` only when no choice
    works: on a grid of ``SEPARATION_STEP`` (1%) of ``t_m``, first in doubling strides,
    then back by bisection to the earliest success within one grid step, up to
    ``SEPARATION_HORIZON`` (2) times the earliest common time (or the window's end, if
    sooner). Past that, :class:`InfeasibleLengthError` names the best separation found
    and the pairs in conflict, and carries that plan as ``plan``; goals closer than
    ``separation`` raise it at once (with the plan at the first time that keeps the fleet
    farthest apart). A pair that starts closer than ``separation`` is not constrained
    before it first parts, and one that never parts counts over the whole flight. A
    flight longer than ``MAX_SAMPLES`` samples (:mod:`planners.deconflict`) is refused
    with ``ValueError``. ``separation=0`` plans exactly as without it.

    An arrival time that asks a vehicle for a longer path than :func:`~planners.elongate`
    builds (``MAX_LENGTH_RATIO`` times its problem's scale, see
    :func:`~planners.elongation.max_length`) raises ``ValueError``; the separated search
    looks no later than that.

    ``max_seconds`` (wall-clock seconds, ``None``: no limit) bounds the separated search:
    past it :class:`~planners.errors.BudgetExceededError` (an
    :class:`InfeasibleLengthError`) names the budget, the arrival times planned and the
    best plan found, which it carries as ``plan`` (``None`` if none was finished). The clock
    is looked at between pairs of vehicles, groups of pairs and every 256 tries of the
    choice, so it stops within a fraction of a second of the budget on fleets of hundreds.
    Within the budget the plan is the one found without it.
    """
    separation = check_separation(separation)
    budget = _Budget(max_seconds)
    fleet = _ScheduleSearch(starts, goals, speeds, radii, separation, budget)
    t = fleet.t_min if window is None else _in_window(window, fleet.common, fleet.times, fleet.accepts)
    fleet.check_time(t)
    if separation == 0.0:
        return fleet.elongated(t)
    crowded = crowded_pairs(fleet.goals, separation)
    if crowded:  # every plan ends with these vehicles on their goals at T, closer than that
        try:
            best = fleet.farthest(t)
        except _OutOfTime:
            raise budget.exceeded(fleet) from None
        distance = fleet.best_found[0] if best is fleet.best else best.min_separation
        raise InfeasibleLengthError(
            f"no plan keeps the vehicles {separation:.6g} apart: the goals of vehicles {crowded} are closer than that; "
            f"the plan at T = {t:.6g} that keeps them farthest apart comes to {distance:.6g}",
            time=t,
            feasible=fleet.common,
            plan=best,
        )
    t_end = SEPARATION_HORIZON * t if window is None else min(float(window[1]), SEPARATION_HORIZON * t)
    t_end = min(t_end, fleet.t_max)  # no later than the paths can be built (MAX_LENGTH_RATIO)
    try:
        found = earliest_success(fleet.attempt, fleet.common, t, t_end, SEPARATION_STEP * fleet.t_min)
    except _OutOfTime:
        raise budget.exceeded(fleet) from None
    if found is not None:
        return found
    closest = fleet.best
    assert closest is not None  # every attempt that fails is kept if it came closest
    distance, conflicts = fleet.best_found  # closest.min_separation and its conflicts, measured
    raise InfeasibleLengthError(
        f"no plan keeps the vehicles {separation:.6g} apart for an arrival time up to {t_end:.6g}: the best, at "
        f"T = {closest.arrival_time:.6g}, keeps them {distance:.6g} apart; the pairs in conflict there: "
        f"{conflicts}",
        time=closest.arrival_time,
        feasible=fleet.common,
        plan=closest,
    )


def schedule_at(
    starts: ArrayLike,
    goals: ArrayLike,
    arrival_time: float,
    speeds: ArrayLike = 1.0,
    radii: ArrayLike = 1.0,
    separation: float = 0.0,
) -> Schedule:
    """A plan at the given common ``arrival_time`` ``T``, kept ``separation`` apart if any
    choice of paths of exactly ``v_i T`` does that, else the choice that keeps the fleet
    farthest apart (``plan.min_separation < separation`` then says so; nothing is raised
    for it). Every ``v_i T`` must be feasible (within the membership tolerance of
    :func:`~planners.feasible_lengths`): :class:`InfeasibleLengthError` otherwise. This is
    the planner of a flight whose ``T`` is already fixed, as the oracle's is. A ``T`` whose
    lengths exceed what :func:`~planners.elongate` builds raises ``ValueError`` (as in
    :func:`schedule_arrival`)."""
    separation = check_separation(separation)
    t = real(arrival_time, "arrival_time")
    if not (math.isfinite(t) and t > 0.0):
        raise ValueError(f"arrival_time must be a finite time > 0; got {arrival_time!r}")
    fleet = _ScheduleSearch(starts, goals, speeds, radii, separation)
    fleet.check_time(t)
    return fleet.elongated(t) if separation == 0.0 or len(fleet.starts) < 2 else fleet.farthest(t)


def schedule_apart(
    starts: ArrayLike,
    goals: ArrayLike,
    speeds: ArrayLike = 1.0,
    radii: ArrayLike = 1.0,
    window: Optional[Tuple[float, float]] = None,
    separation: float = 0.0,
    max_seconds: Optional[float] = None,
) -> Schedule:
    """:func:`schedule_arrival` with ``separation``, except that when no plan keeps the fleet
    apart it returns the best one found (its ``min_separation`` short of ``separation``,
    its ``conflicts`` the pairs) instead of raising, also when ``max_seconds`` ran out
    with a plan found; every other error is raised."""
    try:
        return schedule_arrival(
            starts, goals, speeds, radii, window=window, separation=separation, max_seconds=max_seconds
        )
    except InfeasibleLengthError as err:
        if err.plan is None:
            raise
        return err.plan


def check_separation(separation: Any) -> float:
    """``separation`` as a float distance in ``[0, MAX_COORD]``, else ``ValueError``."""
    separation = real(separation, "separation")
    if not (math.isfinite(separation) and 0.0 <= separation <= MAX_COORD):
        raise ValueError(f"separation must be a finite distance in [0, {MAX_COORD:.0e}]; got {separation!r}")
    return separation


def _gaps(poses) -> np.ndarray:
    """The distances (N, N) between the positions of ``poses``."""
    xy = np.array([p[:2] for p in poses], dtype=float)
    return np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))


def crowded_pairs(poses: Sequence[Sequence[float]], separation: float) -> List[Tuple[int, int]]:
    """The pairs ``(i, j)``, ``i < j``, of ``poses`` whose positions are closer than
    ``separation`` (distance units), in row order: goals (or slots) that no plan can keep
    that far apart, since every vehicle ends on its own."""
    return [(int(i), int(j)) for i, j in zip(*np.nonzero(_gaps(poses) < separation)) if i < j]


def _parting(starts, separation: float) -> np.ndarray:
    """Per pair (N, N), ``separation`` where the two start closer than that, else 0: a
    contact at the start cannot be planned away, so such a pair must keep ``separation``
    only from the moment it first reaches it (see :func:`~planners.separation.pair_minima`)."""
    return np.where(_gaps(starts) < separation, separation, 0.0)


class _OutOfTime(Exception):
    """Raised by a :class:`_Budget` whose time is up (caught by :func:`schedule_arrival`)."""


class _Budget:
    """``max_seconds`` of wall-clock time from its making; calling it raises
    :class:`_OutOfTime` once they are spent (never, for ``None``)."""

    def __init__(self, max_seconds: Optional[float]):
        if max_seconds is not None and not (is_real(max_seconds) and float(max_seconds) > 0.0):
            raise ValueError(f"max_seconds must be None or a number of seconds > 0; got {max_seconds!r}")
        self.seconds = None if max_seconds is None else float(max_seconds)
        self.started = time.monotonic()
        self.deadline = math.inf if self.seconds is None else self.started + self.seconds

    def __call__(self) -> None:
        if time.monotonic() > self.deadline:
            raise _OutOfTime

    def exceeded(self, fleet: "_ScheduleSearch") -> InfeasibleLengthError:
        """The error of a search stopped by this budget: the budget and the best plan found."""
        best, tried = fleet.best, sorted(fleet.tried)
        spent = time.monotonic() - self.started
        if best is None:
            found = "no arrival time was planned to the end"
        else:
            found = (
                f"the best plan found, at T = {best.arrival_time:.6g}, keeps them {fleet.best_found[0]:.6g} apart "
                f"(pairs in conflict: {fleet.best_found[1]})"
            )
        span = f" (T from {tried[0]:.6g} to {tried[-1]:.6g})" if tried else ""
        return BudgetExceededError(
            f"schedule_arrival ran out of its budget of max_seconds={self.seconds:.6g} (after {spent:.3g} s) looking "
            f"for a plan that keeps the vehicles {fleet.separation:.6g} apart; {len(tried)} arrival times were "
            f"planned{span}: {found}",
            budget=float(self.seconds or math.inf),
            attempts=len(tried),
            time=best.arrival_time if best is not None else (tried[-1] if tried else fleet.t_min),
            feasible=fleet.common,
            plan=best,
        )


class _ScheduleSearch:
    """A checked fleet, its feasible sets and common times, and its plans: elongated alone,
    or kept ``separation`` apart arrival time by arrival time (``best`` is the attempt that
    came closest, ``tried`` the times planned to the end; ``budget`` is called while they
    are planned)."""

    def __init__(self, starts, goals, speeds, radii, separation: float, budget: Optional[Callable[[], None]] = None):
        self.starts, self.goals, self.v, self.r = as_fleet(starts, goals, speeds, radii)
        self.sets, self.times = feasible_times(self.starts, self.goals, self.v, self.r)
        self.common = intersect_all(self.times)
        if not self.common:  # cannot happen (every set ends in [l, inf)), kept as a guard against bad sets
            raise InfeasibleLengthError("the vehicles have no common feasible arrival time", feasible=self.common)
        self.t_min = self.common[0][0]
        # the longest path elongate builds for each vehicle, and the latest time they all allow
        self.scales = [problem_scale(s, g, ri) for s, g, ri in zip(self.starts, self.goals, self.r)]
        self.limits = [max_length(s, g, ri) for s, g, ri in zip(self.starts, self.goals, self.r)]
        t_max = min(lim / vi for lim, vi in zip(self.limits, self.v))
        while any(vi * t_max > lim for lim, vi in zip(self.limits, self.v)):  # the rounding of the quotient
            t_max = math.nextafter(t_max, 0.0)
        self.t_max = float(t_max)
        self.separation = separation
        self.parting = _parting(self.starts, separation)
        self.best: Optional[Schedule] = None
        self.best_found: Tuple[float, list] = (-math.inf, [])  # best's closest approach and conflicts
        self.tried: List[float] = []
        self.budget = None if isinstance(budget, _Budget) and budget.seconds is None else budget

    def check_time(self, t: float) -> None:
        """``ValueError`` when an arrival at ``t`` asks a vehicle for a longer path than
        :func:`~planners.elongate` builds (``MAX_LENGTH_RATIO`` times its problem's scale),
        naming the vehicle and the latest time that can be planned."""
        for i, (vi, lim, size) in enumerate(zip(self.v, self.limits, self.scales)):
            if vi * t > lim:
                raise ValueError(
                    f"arrival time {t!r} is too late to plan: for vehicle {i} (speed {vi:g}) the "
                    f"{length_bound_message(float(vi * t), size)}; arrival times up to {self.t_max:.6g} can be planned"
                )

    def accepts(self, t: float) -> bool:
        """Whether every vehicle can arrive at ``t``: ``v_i t in F_i`` with the membership
        tolerance of the sets (``MEMBER_TOL``), the test :func:`schedule_at` applies (through
        :func:`~planners.elongate`)."""
        return all(vi * t in fs for fs, vi in zip(self.sets, self.v))

    def plan(self, t: float, paths, minima=None) -> Schedule:
        return Schedule(
            float(t),
            float(self.t_min),
            tuple(float(vi * t) for vi in self.v),
            tuple(self.sets),
            tuple(self.times),
            self.common,
            tuple(paths),
            tuple(map(float, self.v)),
            tuple(map(float, self.r)),
            self.separation,
            minima,
        )

    def elongated(self, t: float) -> Schedule:
        """Every vehicle's :func:`~planners.elongate` path of ``v_i t``, each planned alone."""
        return self.plan(
            t, (elongate(s, g, vi * t, ri) for s, g, vi, ri in zip(self.starts, self.goals, self.v, self.r))
        )

    def attempt(self, t: float) -> Optional[Schedule]:
        """The plan at ``t`` when paths of exactly ``v_i t`` keep the fleet apart, else None
        (and ``best`` is updated)."""
        budget = self.budget
        options = []
        for s, g, vi, ri in zip(self.starts, self.goals, self.v, self.r):
            if budget is not None:
                budget()
            options.append(elongations(s, g, vi * t, ri))
        fit = Compatibility(options, self.v, t, self.separation, self.parting, budget)
        choice = choose(fit, budget=budget)
        picked = widest(fit, self.separation, budget) if choice is None else choice
        paths = tuple(o[k] for o, k in zip(options, picked))
        if choice is None:
            # The closest approach of the pairs whose sampled distance is below separation *
            # (1 + BAND): every other pair keeps at least separation (samples are at most
            # BAND / 2 * separation above the exact distance), so when one of these comes
            # closer, the fleet's closest approach and its conflicts are theirs, the same
            # doubles as over every pair; the plan measures every pair only when asked.
            near = [
                (i, j)
                for i in range(len(paths))
                for j in range(i + 1, len(paths))
                if fit.distance[i, j][picked[i], picked[j]] < self.separation * (1.0 + BAND)
            ]
            closest = _some_minima(paths, self.v, t, self.separation, near, budget)
            if closest is not None and closest[0] < self.separation:
                self.tried.append(float(t))
                if self.best is None or closest[0] > self.best_found[0]:
                    self.best, self.best_found = self.plan(t, paths), closest
                return None
        found = self.plan(t, paths, _fleet_minima(paths, self.v, t, self.separation, budget))
        self.tried.append(float(t))
        if found.min_separation >= self.separation:
            return found
        if self.best is None or found.min_separation > self.best_found[0]:
            self.best, self.best_found = found, (found.min_separation, sorted(found.conflicts))
        return None

    def farthest(self, t: float) -> Schedule:
        """The plan at ``t`` kept apart, or the one that keeps the fleet farthest apart."""
        found = self.attempt(t)
        if found is not None:
            return found
        assert self.best is not None  # the failed attempt was kept, or a closer one
        return self.best


def earliest_success(
    attempt: Callable[[float], Optional[Any]], common: Intervals, t0: float, t_end: float, step: float
) -> Optional[Any]:
    """The first success of ``attempt(t)`` (anything but None) on the grid ``t0 + k step``
    (times; each grid point moved up to the next time in ``common``, none past ``t_end``):
    ``t0`` first, then ``k`` doubling from 1 to the first success, then bisected back to
    the earliest success after the last failure (each time attempted once). None when
    nothing succeeds up to ``t_end``. The search of a separated plan (``attempt``: a plan
    kept apart at ``T = t``, or None)."""
    tried: dict = {}

    def at(k: int):
        t = t0 if k == 0 else min(earliest_common([common], lower=t0 + k * step), t_end)
        if t not in tried:
            tried[t] = attempt(t)
        return t, tried[t]

    t, found = at(0)
    if found is not None or not (step > 0.0 and t < t_end):
        return found
    failed, k = 0, 1
    while True:
        t, found = at(k)
        if found is not None:
            break
        if t >= t_end:
            return None
        failed, k = k, 2 * k
    while k - failed > 1:
        mid = (failed + k) // 2
        _, earlier = at(mid)
        if earlier is None:
            failed = mid
        else:
            k, found = mid, earlier
    return found


def _some_minima(paths, v, t: float, separation: float, pairs: list, budget=None) -> Optional[Tuple[float, list]]:
    """The smallest closest approach among ``pairs`` of the fleet (as :func:`_fleet_minima`
    measures it) and the pairs closer than ``separation``, sorted; None for no pairs."""
    if not pairs:
        return None
    parting = _parting([p.start for p in paths], separation)
    distance, _ = pair_minima(flights(paths, v), pairs, t, [parting[p] for p in pairs], budget)
    return float(distance.min()), sorted(p for p, d in zip(pairs, distance) if d < separation)


def _fleet_minima(paths, v, t: float, separation: float, budget: Optional[Callable[[], None]] = None):
    """Every pair of the fleet, its closest approach over ``[0, t]`` (once parted, for pairs
    that start closer than ``separation``), and when (a fleet of one: the single non-pair
    ``(0, 0)``, never closer than inf)."""
    pairs = [(i, j) for i in range(len(paths)) for j in range(i + 1, len(paths))]
    if not pairs:
        return [(0, 0)], np.array([math.inf]), np.zeros(1)
    parting = _parting([p.start for p in paths], separation)
    distance, when = pair_minima(flights(paths, v), pairs, t, [parting[p] for p in pairs], budget)
    return pairs, distance, when


def _in_window(window, common: Intervals, times, accepts: Callable[[float], bool]) -> float:
    """The earliest common time in ``window``; a window that misses ``common`` by no more
    than the sets' membership tolerance (``accepts``, the rule of :func:`schedule_at`) gets
    its end nearest the common times (its start, else its end), so that one rule decides
    for windows and sets. Else :class:`InfeasibleLengthError`."""
    try:
        t_lo, t_hi = (real(w, "window") for w in window)
    except (TypeError, ValueError):
        raise ValueError(f"window must be (t_lo, t_hi), two real numbers; got {window!r}") from None
    if not (math.isfinite(t_lo) and t_lo >= 0 and t_hi >= t_lo) or math.isnan(t_hi):
        raise ValueError(f"window must satisfy 0 <= t_lo <= t_hi (t_hi may be inf); got {window!r}")
    for lo, hi in common:
        if hi >= t_lo and lo <= t_hi:
            return max(lo, t_lo)
    for t in (t_lo, t_hi):  # a window just past an interval's end, or just before its start
        if math.isfinite(t) and t > 0.0 and accepts(t):
            return t
    below = max((min(hi, t_lo) for lo, hi in common if lo <= t_lo), default=None)
    above = min((lo for lo, _ in common if lo >= t_hi), default=None)
    blockers = [i for i, ti in enumerate(times) if not intersect(ti, ((t_lo, t_hi),))]
    why = (
        f"vehicles {blockers} cannot arrive at any time in the window"
        if blockers
        else "every vehicle can arrive in the window on its own, but not at a common time"
    )
    below_txt = "none" if below is None else f"{below:.12g}"
    above_txt = "none" if above is None else f"{above:.12g}"
    raise InfeasibleLengthError(
        f"no common arrival time in the window [{t_lo:.12g}, {t_hi:.12g}]: {why}; "
        f"nearest common times: below {below_txt}, above {above_txt}",
        time=t_lo,
        below=below,
        above=above,
        feasible=common,
    )
