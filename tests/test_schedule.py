"""Cooperative planning: schedule_arrival."""
import math

import numpy as np
import pytest

from planners import InfeasibleLengthError, feasible_lengths, schedule_arrival, verify_path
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
