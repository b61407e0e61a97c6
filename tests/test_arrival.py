"""Arrival-v0: one vehicle, an arrival time drawn from its feasible lengths."""
import math

import gymnasium as gym
import pytest

import dubins_env  # noqa: F401
from planners import feasible_lengths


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
