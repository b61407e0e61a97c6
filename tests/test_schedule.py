"""Cooperative planning: schedule_arrival."""

import math
import warnings

import numpy as np
import pytest

from planners import (
    InfeasibleLengthError,
    elongate,
    feasible_lengths,
    min_separation,
    schedule_arrival,
    schedule_at,
    verify_path,
)
from planners.paper import CASES, MIN_COMMON, goals


@pytest.mark.parametrize("case", "ABC")
def test_paper_minimum_common_times_and_exact_paths(case):
    plan = schedule_arrival(CASES[case], goals())
    assert plan.arrival_time == pytest.approx(MIN_COMMON[case], abs=5e-5)
    assert plan.arrival_time == plan.min_common_time == plan.common_times[0][0]
    for start, goal, path, length in zip(CASES[case], goals(), plan.paths, plan.lengths):
        verify_path(path, start, goal, 1.0, length=length)
        assert length == plan.arrival_time


def test_heterogeneous_speeds_and_radii():
    rng = np.random.default_rng(3)
    starts = np.column_stack([rng.uniform(-6, 6, 8), rng.uniform(-6, 6, 8), rng.uniform(0, 6.28, 8)])
    goals_ = np.column_stack([rng.uniform(-2, 2, 8), rng.uniform(-2, 2, 8), np.zeros(8)])
    v = rng.uniform(0.5, 2.0, 8)
    r = rng.uniform(0.5, 1.5, 8)
    plan = schedule_arrival(starts, goals_, speeds=v, radii=r)
    t = plan.arrival_time
    for i in range(8):
        fs = feasible_lengths(starts[i], goals_[i], r[i])
        assert v[i] * t in fs
        verify_path(plan.paths[i], starts[i], goals_[i], r[i], length=v[i] * t)
    # nothing earlier is common: just below T, or in any gap below T, some vehicle cannot make it
    for probe in np.linspace(0, t, 400, endpoint=False):
        assert not all(v[i] * probe in feasible_lengths(starts[i], goals_[i], r[i]) for i in range(8))


def test_earliest_arrival_is_the_formula_every_caller_wrote_to_the_bit():
    # assignment, schedule, dubins_env.task.scenarios and dubins_env.cli each wrote
    # earliest_common(scale(fs.intervals, 1 / v) ...): one function computes it now
    from planners.intervals import earliest_common, scale
    from planners.schedule import arrival_times, earliest_arrival

    rng = np.random.default_rng(8)
    for trial in range(40):
        n = int(rng.integers(1, 7))
        starts = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(-4, 4, n)])
        goals_ = starts + np.column_stack([rng.uniform(-1.5, 1.5, (n, 2)), rng.uniform(-3, 3, n)])
        sets = [feasible_lengths(s, g, 1.0) for s, g in zip(starts, goals_)]
        speeds = rng.uniform(0.3, 2.0, n)
        times = [scale(fs.intervals, 1.0 / float(v)) for fs, v in zip(sets, speeds)]
        t_min = earliest_arrival(sets, speeds)
        assert type(t_min) is float and t_min == earliest_common(times)
        lower = float(rng.uniform(0.5, 2.0)) * t_min
        assert earliest_arrival(sets, speeds, lower=lower) == earliest_common(times, lower=lower) >= lower
        assert earliest_arrival(sets, 1.0) == earliest_common(fs.intervals for fs in sets)  # the cli's, at speed 1
        assert arrival_times(sets, speeds) == times
        if trial < 5:
            assert schedule_arrival(starts, goals_, speeds=speeds).min_common_time == t_min
    gap = feasible_lengths((-2.3376, 0.27, 0.2919), (0.0, 1.0, 0.0))  # the README's pair: [lm, l1] U [l2, inf)
    inside = 0.5 * (gap.l1 + gap.l2)  # from inside the gap on: l2, at speed 2 in half the time
    assert earliest_arrival([gap], 1.0, lower=inside) == gap.l2 and earliest_arrival([gap], [2.0]) == 0.5 * gap.lm


def test_window_gives_the_earliest_common_time_inside_it():
    start, goal = CASES["B"], goals()
    free = schedule_arrival(start, goal)
    plan = schedule_arrival(start, goal, window=(10.0, 12.0))
    assert plan.arrival_time == 10.0 and plan.min_common_time == free.arrival_time
    fs2 = feasible_lengths(start[1], goal[1])  # UAV 2 has the gap (2.7219, 8.7279)
    with pytest.raises(InfeasibleLengthError) as info:
        schedule_arrival([start[1]], [goal[1]], window=(3.0, 8.0))
    err = info.value
    assert "vehicles [0] cannot arrive" in str(err)
    assert err.below == pytest.approx(fs2.l1) and err.above == pytest.approx(fs2.l2)
    assert err.quantity == "time" and err.time == err.value == 3.0 and err.length is None
    with pytest.raises(ValueError, match="window"):
        schedule_arrival(start, goal, window=(5.0, 1.0))


def test_a_window_and_schedule_at_accept_the_same_times():
    # one tolerance rule (MEMBER_TOL, relative to max(v T, r)) for windows and sets: a window
    # (T, T) one ulp below the earliest common time t_m is accepted as schedule_at(T) is,
    # with the same plan, and a T beyond the tolerance is refused by both
    start, goal = CASES["A"], goals()
    t_m = schedule_arrival(start, goal).arrival_time
    below = math.nextafter(t_m, 0.0)
    plan, at = schedule_arrival(start, goal, window=(below, below)), schedule_at(start, goal, below)
    assert plan.arrival_time == at.arrival_time == below and plan.lengths == at.lengths and plan.paths == at.paths
    far = t_m * (1.0 - 1e-9)
    with pytest.raises(InfeasibleLengthError):
        schedule_arrival(start, goal, window=(far, far))
    with pytest.raises(InfeasibleLengthError):
        schedule_at(start, goal, far)
    # the other way: a window that starts one ulp above the end of a first interval [lm, l1]
    # (UAV 2 of case B: the gap (2.7219, 8.7279)) takes that time, as schedule_at does
    s, g = [CASES["B"][1]], [goals()[1]]
    l1 = feasible_lengths(s[0], g[0]).l1
    above = math.nextafter(l1, math.inf)
    plan, at = schedule_arrival(s, g, window=(above, 5.0)), schedule_at(s, g, above)
    assert plan.arrival_time == at.arrival_time == above and plan.paths == at.paths
    assert plan.paths[0].length == pytest.approx(l1, rel=1e-12)
    with pytest.raises(InfeasibleLengthError):
        schedule_arrival(s, g, window=(l1 * (1.0 + 1e-9), 5.0))
    with pytest.raises(InfeasibleLengthError):
        schedule_at(s, g, l1 * (1.0 + 1e-9))


def test_bad_fleets_are_rejected():
    with pytest.raises(ValueError, match="same number"):
        schedule_arrival([(0, 0, 0)], [(1, 1, 1), (2, 2, 2)])
    with pytest.raises(ValueError, match="speeds"):
        schedule_arrival([(0, 0, 0)], [(1, 1, 1)], speeds=[1.0, 2.0])
    with pytest.raises(ValueError, match="radii"):
        schedule_arrival([(0, 0, 0)], [(1, 1, 1)], radii=-1.0)
    with pytest.raises(ValueError, match="empty"):
        schedule_arrival([], [])
    with pytest.raises(ValueError, match=r"starts\[0\]"):
        schedule_arrival([(0, math.nan, 0)], [(1, 1, 1)])


def test_a_thousand_vehicles_are_scheduled_exactly():
    # not a timing assertion (machines are noisy): it must finish and be exact
    rng = np.random.default_rng(0)
    n = 1000
    starts = np.column_stack([rng.uniform(-50, 50, n), rng.uniform(-50, 50, n), rng.uniform(0, 6.28, n)])
    goals_ = np.column_stack([rng.uniform(-20, 20, n), rng.uniform(-20, 20, n), np.zeros(n)])
    plan = schedule_arrival(starts, goals_)
    assert len(plan.paths) == n
    for i in range(0, n, 97):
        verify_path(plan.paths[i], starts[i], goals_[i], 1.0, length=plan.arrival_time)


def _parted_min(paths, speeds, t_end, separation, samples=20001):
    """Dense check: each pair's smallest distance once it first reached ``separation``."""
    ts = np.linspace(0.0, t_end, samples)
    pos = [p.pose_at(np.clip(ts * v, 0.0, p.length))[:, :2] for p, v in zip(paths, speeds)]
    worst = math.inf
    for i in range(len(pos)):
        for j in range(i + 1, len(pos)):
            d = np.hypot(*(pos[i] - pos[j]).T)
            parted = np.flatnonzero(d >= separation)
            if len(parted):
                worst = min(worst, float(d[parted[0] :].min()))
    return worst


@pytest.mark.parametrize("case", "ABC")
def test_separated_plans_keep_the_fleet_apart_with_exact_lengths(case):
    plan = schedule_arrival(CASES[case], goals(), separation=0.55)
    assert plan.arrival_time >= plan.min_common_time
    for s, g, path, length in zip(CASES[case], goals(), plan.paths, plan.lengths):
        verify_path(path, s, g, 1.0, length=length)
        assert length == pytest.approx(plan.arrival_time, rel=1e-12)
    assert plan.separation == 0.55 and plan.min_separation >= 0.55
    assert plan.closest_approach.distance == plan.min_separation
    assert plan.delay == plan.arrival_time - plan.min_common_time >= 0.0
    # by dense sampling: apart by 0.55 from the moment each pair has parted (case A starts
    # two UAVs 0.469 apart; the blind plan brings them within 0.38 and a third pair to 0.24)
    assert _parted_min(plan.paths, [1.0] * 6, plan.arrival_time, 0.55) >= 0.55 - 1e-3
    blind = schedule_arrival(CASES[case], goals())
    assert blind.separation == 0.0 and blind.delay == 0.0
    # the blind plan's closest approach, computed on demand, from t = 0 (nothing parts)
    assert blind.min_separation == pytest.approx(_parted_min(blind.paths, [1.0] * 6, blind.arrival_time, 0.0), abs=1e-3)
    if case == "A":
        assert blind.min_separation < 0.3


def test_separation_zero_plans_as_before():
    plan = schedule_arrival(CASES["B"], goals(), separation=0.0)
    assert plan.separation == 0.0
    for s, g, path, length in zip(CASES["B"], goals(), plan.paths, plan.lengths):
        assert path == elongate(s, g, length)


def test_a_separation_no_plan_can_keep_names_the_best_and_the_conflict(monkeypatch):
    # two vehicles 1.5 apart head on: turning away at once, they still come to 0.5; every
    # T up to the horizon (cut to 10% above t_m here, to keep the test short) is tried,
    # then the error says what was best and carries that plan
    import planners.schedule

    monkeypatch.setattr(planners.schedule, "SEPARATION_HORIZON", 1.1)
    starts, goals_ = [(0.0, 0.0, 0.0), (1.5, 0.0, math.pi)], [(6.0, -3.0, 0.0), (6.0, 3.0, 0.0)]
    with pytest.raises(InfeasibleLengthError, match=r"best.*apart; the pairs in conflict there: \[\(0, 1\)\]") as err:
        schedule_arrival(starts, goals_, separation=1.0)
    assert err.value.quantity == "time"
    best = err.value.plan  # the best plan found comes with the error
    assert best.arrival_time == err.value.time and best.closest_approach.pair == (0, 1)
    assert 0.4 < best.min_separation < 1.0


def test_goals_closer_than_the_separation_are_refused_at_once_with_the_farthest_plan():
    # slots 1 apart can never be 1.5 apart: said at once, not after a search up to the horizon
    with pytest.raises(InfeasibleLengthError, match=r"goals of vehicles \[\(0, 1\)\] are closer") as err:
        schedule_arrival([(0.0, 0.0, 0.0), (0.0, 5.0, 0.0)], [(6.0, 0.0, 0.0), (6.0, 1.0, 0.0)], separation=1.5)
    assert 1.0 - 1e-9 <= err.value.plan.min_separation < 1.5


def test_a_pair_that_never_parts_is_not_kept_apart():
    # 3 apart, both goals 3 apart: a separation of 3.1 is never reached, so the pair counts
    # from t = 0 (it used to count as never close: inf)
    starts, goals_ = [(0.0, 0.0, 0.0), (0.0, 3.0, 0.0)], [(6.0, 3.0, 0.0), (6.0, 0.0, 0.0)]
    t = schedule_arrival(starts, goals_).arrival_time
    plan = schedule_at(starts, goals_, t, separation=3.1)
    assert plan.min_separation < 3.1
    assert plan.min_separation == pytest.approx(min_separation(plan.paths).distance, abs=1e-12)
    same = schedule_at([(0.0, 0.0, 0.0)] * 2, [(5.0, 0.0, 0.0)] * 2, 5.0, separation=0.5)
    assert same.min_separation == 0.0  # one on top of the other all the way


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "far", None, True])
def test_bad_separations_are_refused(bad):
    with pytest.raises(ValueError, match="separation"):
        schedule_arrival(CASES["B"], goals(), separation=bad)


def test_the_separated_search_doubles_then_bisects_to_the_earliest_success_on_its_grid():
    from planners.schedule import earliest_success

    tried = []

    def attempt(t):  # succeeds from t = 1.365 on: the grid is 1 + k / 100
        tried.append(round(t, 9))
        return t if t >= 1.365 else None

    common = ((0.5, math.inf),)
    found = earliest_success(attempt, common, 1.0, 2.0, 0.01)
    assert found == pytest.approx(1.37)
    # 0, then strides 1, 2, 4, ..., 64 (success), then bisected back between 32 and 64
    assert tried[:8] == [1.0, 1.01, 1.02, 1.04, 1.08, 1.16, 1.32, 1.64]
    assert len(tried) == len(set(tried)) <= 14
    assert earliest_success(attempt, common, 1.0, 1.3, 0.01) is None  # none up to the horizon
    # grid points move up to the next common time: in a gap (1.1, 1.5) they land on 1.5
    tried.clear()
    assert earliest_success(attempt, ((0.5, 1.1), (1.5, math.inf)), 1.0, 2.0, 0.01) == 1.5
    assert tried[:5] == [1.0, 1.01, 1.02, 1.04, 1.08] and 1.5 in tried and all(t <= 1.1 or t == 1.5 for t in tried)


def test_schedule_at_without_separation_is_the_elongated_plan():
    t = schedule_arrival(CASES["B"], goals()).arrival_time
    plan = schedule_at(CASES["B"], goals(), t)
    assert plan.separation == 0.0
    for s, g, path in zip(CASES["B"], goals(), plan.paths):
        assert path == elongate(s, g, t)
    for bad in (-1.0, math.nan):
        with pytest.raises(ValueError, match="separation"):
            schedule_at(CASES["B"], goals(), t, separation=bad)


def test_flights_too_long_to_sample_and_absurd_separations_are_refused():
    starts, goals_ = [(0.0, 0.0, 0.0), (0.0, 3.0, 0.0)], [(6.0, 0.0, 0.0), (6.0, 3.0, 0.0)]
    for call in (
        lambda: schedule_at(starts, goals_, 1e4, separation=0.5),
        lambda: schedule_arrival(starts, goals_, window=(1e5, math.inf), separation=0.5),
        lambda: schedule_arrival(starts, goals_, separation=1e-6),
    ):
        with pytest.raises(ValueError, match="sampled .* at most 20,000"):
            call()
    with pytest.raises(ValueError, match="separation must be a finite distance in"):
        schedule_arrival(starts, goals_, separation=1e300)
    with pytest.raises(ValueError, match="window"):
        schedule_arrival(starts, goals_, window=(True, 10.0))


def test_a_separated_plan_with_other_radii_stretches_without_rounding_below_zero():
    # a stretched semicircle at the end of an arc of exactly pi r left a last piece of -4e-16
    s0, g0 = (9.176922571709127, 6.89630155447081, 0.002239520368934933), (5.5, 8.5, 1.7257656569619844)
    plan = schedule_at(
        [s0, (100.0, 100.0, 0.0)], [g0, (130.0, 100.0, 0.0)], 31.0, radii=[0.8924917760125824, 1.0], separation=0.55
    )
    assert plan.min_separation >= 0.55


@pytest.mark.parametrize("separation", [5e-324, 1e-310, 1e-200])
def test_a_separation_too_small_to_keep_is_refused_without_a_warning(separation):
    # its sampling step underflowed to 0 and the division by it warned before the ValueError
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="apart"):
            schedule_arrival(CASES["A"], goals(), separation=separation)
        with pytest.raises(ValueError, match="apart"):
            schedule_at(CASES["A"], goals(), 12.0, separation=separation)


@pytest.mark.parametrize("speeds", [5e-324, 1e-101, 1e101, 1e308])
def test_speeds_beyond_the_float_range_of_the_times_are_refused_without_a_warning(speeds):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="speeds"):
            schedule_arrival(CASES["A"], goals(), speeds=speeds)
        with pytest.raises(ValueError, match="speeds"):
            schedule_at(CASES["A"], goals(), 12.0, speeds=speeds)


def test_arrival_times_whose_lengths_pass_the_accuracy_bound_are_refused():
    # schedule_at and a window elongated to any length, whose paths then missed their goals
    from planners.constants import MAX_LENGTH_RATIO

    start, goal = CASES["A"], goals()
    scale = min(max(1.0, abs(s[0]), abs(s[1]), abs(g[0]), abs(g[1])) for s, g in zip(start, goal))
    t_max = MAX_LENGTH_RATIO * scale  # at speed 1
    for call in (
        lambda: schedule_at(start, goal, 1e20),
        lambda: schedule_arrival(start, goal, window=(1e20, math.inf)),
        lambda: schedule_at(start, goal, 2.0 * t_max, separation=0.5),
        lambda: schedule_at(start, goal, 1e12, speeds=2.0),
    ):
        with pytest.raises(ValueError, match="arrival time .* at most 1e\\+05 times") as info:
            call()
        assert not isinstance(info.value, InfeasibleLengthError)
    plan = schedule_at(start, goal, 1e3)
    for s, g, path in zip(start, goal, plan.paths):
        verify_path(path, s, g, 1.0, length=1e3)


def _crowded_fleet(n, seed=0, box=20.0):
    """Starts uniform in a 2 box x 2 box square, goals a grid of spacing 3 (12 vehicles, seed
    2, box 6, and 50 or 200 in 40 x 40: no plan keeps 0.55)."""
    rng = np.random.default_rng(seed)
    starts = np.column_stack([rng.uniform(-box, box, n), rng.uniform(-box, box, n), rng.uniform(-np.pi, np.pi, n)])
    k = int(np.ceil(np.sqrt(n)))
    gx, gy = np.meshgrid(np.arange(k) * 3.0, np.arange(k) * 3.0)
    return starts, np.column_stack([gx.ravel()[:n], gy.ravel()[:n], np.zeros(n)])


def test_a_time_budget_stops_the_separated_search_with_the_best_plan_found(monkeypatch):
    from planners import schedule as schedule_module
    from planners.errors import BudgetExceededError

    starts, goals_ = (
        [(0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (0.0, 0.4, 0.0)],
        [(5.0, 0.0, 0.0), (5.0, 0.6, 0.0), (5.0, 1.2, 0.0)],
    )
    for bad in (0.0, -1.0, math.nan, "1", True):
        with pytest.raises(ValueError, match="max_seconds"):
            schedule_arrival(starts, goals_, separation=0.55, max_seconds=bad)
    free = schedule_arrival(starts, goals_, separation=0.55)
    within = schedule_arrival(starts, goals_, separation=0.55, max_seconds=1e9)
    assert within.arrival_time == free.arrival_time and within.paths == free.paths
    # a clock that ticks a second each time it is read: a budget of 1e-9 stops the first plan
    clock = iter(range(10**9))
    monkeypatch.setattr(schedule_module.time, "monotonic", lambda: float(next(clock)))
    with pytest.raises(BudgetExceededError, match=r"max_seconds=1e-09 .* no arrival time was planned") as info:
        schedule_arrival(*_crowded_fleet(12, 2, 6.0), separation=0.55, max_seconds=1e-9)
    assert info.value.plan is None and info.value.attempts == 0 and isinstance(info.value, InfeasibleLengthError)
    # one that allows a few plans: the error carries the best one and says so
    with pytest.raises(BudgetExceededError, match=r"max_seconds=200 .* the best plan found, at T = ") as info:
        schedule_arrival(*_crowded_fleet(12, 2, 6.0), separation=0.55, max_seconds=200)
    err = info.value
    assert err.attempts >= 1 and err.plan is not None and err.plan.min_separation < 0.55
    assert err.budget == 200 and err.time == err.plan.arrival_time


def test_the_budget_bounds_the_wall_clock_time_of_a_large_fleet():
    # 200 vehicles ran past 280 s with no bound; with max_seconds=1 the search stops at once
    import time

    from planners.errors import BudgetExceededError

    started = time.monotonic()
    with pytest.raises(BudgetExceededError, match="max_seconds=1 "):
        schedule_arrival(*_crowded_fleet(200), separation=0.55, max_seconds=1.0)
    assert time.monotonic() - started < 4.0


def test_a_failed_search_reports_the_closest_approach_of_every_pair():
    # the search measures only the pairs whose sampled distance could make them the closest;
    # the plan it hands on measures every pair when asked, and they agree to the bit
    from planners.schedule import _fleet_minima

    with pytest.raises(InfeasibleLengthError) as info:
        schedule_arrival(*_crowded_fleet(12, 2, 6.0), separation=0.55)
    plan = info.value.plan
    assert f"keeps them {plan.min_separation:.6g} apart" in str(info.value) and plan.min_separation < 0.55
    assert str(sorted(plan.conflicts)) in str(info.value)
    pairs, distance, when = _fleet_minima(plan.paths, plan.speeds, plan.arrival_time, 0.55)
    assert plan._minima[0] == pairs and np.array_equal(plan._minima[1], distance)
