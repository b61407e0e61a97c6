"""Arrival-v0: one vehicle, an arrival time drawn from its feasible lengths."""

import math

import gymnasium as gym
import numpy as np
import pytest

import dubins_env  # noqa: F401
from planners import feasible_lengths

from .helpers import twins


def test_arrival_time_modes():
    env = gym.make("dubins_env/Arrival-v0").unwrapped
    for seed in range(20):
        env.reset(seed=seed)
        fs = feasible_lengths(env.poses[0], env.slots[0])
        assert env.length_drawn in fs and env.length_drawn <= fs.lm + 2 * math.pi + 1e-9
        assert env.arrival_time == pytest.approx(env.length_drawn)
    env.reset(seed=0, options={"arrival_time": "min"})
    assert env.arrival_time == pytest.approx(feasible_lengths(env.poses[0], env.slots[0]).lm)
    env.reset(seed=0, options={"arrival_time": "gap"})
    assert env.length_drawn not in feasible_lengths(env.poses[0], env.slots[0])
    slow = gym.make("dubins_env/Arrival-v0", speed=2.0, arrival_time="min").unwrapped
    slow.reset(seed=0)
    assert slow.arrival_time == pytest.approx(feasible_lengths(slow.poses[0], slow.slots[0]).lm / 2.0)


def test_a_refused_arrival_reset_keeps_the_length_drawn_and_the_generator():
    env, twin = twins(lambda: gym.make("dubins_env/Arrival-v0", dt=0.5).unwrapped)
    for options in (
        {"arrival_time": 1e300},
        {"arrival_time": 6e8},
        {"starts": [np.nan, 0.0, 0.0]},
        {"slots": np.zeros((2, 3))},
    ):
        with pytest.raises(ValueError):
            env.reset(options=options)
        assert env.length_drawn == twin.length_drawn
        assert env.np_random.bit_generator.state == twin.np_random.bit_generator.state
    a, b = env.step(np.zeros(1, np.float32)), twin.step(np.zeros(1, np.float32))
    assert np.array_equal(a[0], b[0]) and a[4]["length_drawn"] == b[4]["length_drawn"]


def test_arrival_v0_takes_a_start_and_a_goal_as_reset_options():
    from planners import feasible_lengths

    env = gym.make("dubins_env/Arrival-v0", arrival_time="min").unwrapped
    env.reset(seed=0, options={"starts": [1.0, 2.0, 0.5], "slots": [[-3.0, 0.0, 2.0]]})
    assert env.poses.tolist() == [[1.0, 2.0, 0.5]] and env.slots.tolist() == [[-3.0, 0.0, 2.0]]
    assert env.arrival_time == feasible_lengths((1.0, 2.0, 0.5), (-3.0, 0.0, 2.0)).lm
    with pytest.raises(ValueError, match="no gap"):
        env.reset(options={"starts": [0.0, 0.0, 0.0], "slots": [10.0, 0.0, 0.0], "arrival_time": "gap"})


def test_arrival_v0_computes_the_feasible_set_of_its_problem_once_per_reset(monkeypatch):
    import gymnasium as gym

    import planners.feasible
    from dubins_env.envs import arrival

    calls = []
    real = planners.feasible.feasible_lengths

    def counted(*args, **kw):
        calls.append(args)
        return real(*args, **kw)

    monkeypatch.setattr(arrival, "feasible_lengths", counted)
    monkeypatch.setattr(planners.schedule, "feasible_lengths", counted)
    env = gym.make("dubins_env/Arrival-v0", arrival_time="random")
    for seed in range(5):
        calls.clear()
        env.reset(seed=seed)
        assert len(calls) == 1  # drawn once, and not again for the arrival time
