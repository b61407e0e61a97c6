"""task.observations: the named observation layout and its documented table."""

import math

import numpy as np
import pytest

from dubins_env import formation_v0
from planners import feasible_lengths


@pytest.mark.parametrize("kw", [{}, {"feasibility_features": True, "n_neighbours": 3}, {"n_agents": 1}])
def test_observations_follow_the_named_layout_and_its_documented_table(kw):
    from dubins_env.envs import formation_parallel as multiagent
    from dubins_env.task.observations import observation_table

    env = formation_v0.parallel_env(**kw)
    obs, _ = env.reset(seed=1)
    at = env.config.layout
    o = obs["vehicle_0"]
    assert o.shape == (at.size,) == env.observation_space("vehicle_0").shape
    assert o[at.time_to_go] == pytest.approx(env.arrival_time - env.time)
    assert o[at.speed] == pytest.approx(env.speeds[0]) and o[at.radius] == pytest.approx(env.radii[0])
    assert o[at.slot][2:] @ o[at.slot][2:] == pytest.approx(1.0, abs=1e-6)  # sin, cos
    assert at.neighbours.stop - at.neighbours.start == 4 * env.config.k
    assert at.feasibility.stop - at.feasibility.start == (3 if env.config.feasibility_features else 0)
    assert observation_table() in multiagent.__doc__ and "{observation_table}" not in multiagent.__doc__


def test_observation_layout():
    env = formation_v0.parallel_env(
        n_agents=2,
        formation=np.array([[3.0, 4.0, 0.5], [0.0, -9.0, 0.0]]),
        feasibility_features=True,
        n_neighbours=5,
        collision_radius=0.0,
    )
    obs, _ = env.reset(seed=0, options={"starts": np.array([[1.0, 1.0, math.pi / 2], [-4.0, 1.0, 0.0]])})
    o = obs["vehicle_0"]
    assert o.shape == (7 + 4 * 1 + 3,) and o.dtype == np.float32
    # slot (3, 4) seen from (1, 1) facing +y: 3 ahead, 2 to the right
    assert o[:4] == pytest.approx([3.0, -2.0, math.sin(0.5 - math.pi / 2), math.cos(0.5 - math.pi / 2)], abs=1e-6)
    assert o[4] == pytest.approx(env.arrival_time) and o[5] == 1.0 and o[6] == 1.0
    # the neighbour at (-4, 1) facing +x: 5 to the right, relative heading -pi/2
    assert o[7:11] == pytest.approx([0.0, 5.0, -1.0, 0.0], abs=1e-6)
    fs = feasible_lengths((1.0, 1.0, math.pi / 2), (3.0, 4.0, 0.5))
    b = env.arrival_time
    assert o[11] == pytest.approx(fs.lm - b, abs=1e-5)
    assert o[12] == pytest.approx(min(100.0, fs.l1 - b), abs=1e-5)
