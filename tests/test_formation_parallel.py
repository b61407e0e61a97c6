"""The PettingZoo parallel env (dubins_env.envs.formation_parallel): actions, determinism, state."""

import math

import numpy as np
import pytest

from dubins_env import formation_v0


def test_multi_step_determinism_over_whole_episodes():
    def episode(seed):
        env = formation_v0.parallel_env(reward="shaped", feasibility_features=True, max_cycles=120)
        obs, _ = env.reset(seed=seed)
        for agent in env.possible_agents:
            env.action_space(agent).seed(seed)
        out = [obs]
        while env.agents:
            out.append(env.step({a: env.action_space(a).sample() for a in env.agents}))
        return out

    a, b, c = episode(7), episode(7), episode(8)
    assert len(a) == len(b) == 121
    for x, y in zip(a, b):
        assert repr(x) == repr(y)
    assert repr(a[1]) != repr(c[1])


def test_actions_are_clipped_and_bad_actions_raise():
    env = formation_v0.parallel_env(n_agents=2, formation="line", collision_radius=0.0)
    env.reset(seed=0)
    twin = formation_v0.parallel_env(n_agents=2, formation="line", collision_radius=0.0)
    twin.reset(seed=0)
    env.step({a: np.array([5.0]) for a in env.agents})
    twin.step({a: np.array([1.0]) for a in twin.agents})
    assert np.array_equal(env.poses, twin.poses)
    for bad in (np.array([np.nan]), np.array([np.inf])):
        with pytest.raises(ValueError, match="finite"):
            env.step({a: bad for a in env.agents})
    with pytest.raises(ValueError, match="one entry per live agent"):
        env.step({"vehicle_0": np.zeros(1)})
    with pytest.raises(ValueError, match=r"unknown \['vehicle_9'\]"):
        env.step({"vehicle_0": np.zeros(1), "vehicle_1": np.zeros(1), "vehicle_9": np.zeros(1)})
    with pytest.raises(ValueError, match="dict from agent name"):
        env.step([np.zeros(1), np.zeros(1)])
    with pytest.raises(ValueError, match="one number"):
        env.step({a: np.zeros(2) for a in env.agents})
    disc = formation_v0.parallel_env(n_agents=2, formation="line", action_type="discrete")
    disc.reset(seed=0)
    with pytest.raises(ValueError, match="0, 1 or 2"):
        disc.step({a: 3 for a in disc.agents})
    with pytest.raises(ValueError, match="integers"):
        disc.step({a: 1.5 for a in disc.agents})


def test_discrete_actions_are_the_dubins_extremals():
    env = formation_v0.parallel_env(n_agents=3, formation="line", action_type="discrete", collision_radius=0.0)
    env.reset(seed=0)
    before = np.array(env.poses)
    env.step({"vehicle_0": 0, "vehicle_1": 1, "vehicle_2": 2})
    turn = np.remainder(env.poses[:, 2] - before[:, 2] + math.pi, 2 * math.pi) - math.pi
    assert turn == pytest.approx([-0.05, 0.0, 0.05], abs=1e-12)


def test_read_only_state():
    env = formation_v0.parallel_env()
    env.reset(seed=0)
    for name in ("poses", "slots", "speeds", "radii"):
        with pytest.raises(ValueError):
            getattr(env, name)[0] = 1.0
    assert env.dt == 0.05 and env.time == 0.0 and env.arrival_time > 0
    assert env.poses.shape == (6, 3) and env.slots.shape == (6, 3)


def test_set_planned_paths_refuses_unknown_agents_and_values_that_are_not_paths():
    from planners import shortest_path

    env = formation_v0.parallel_env(n_agents=2)  # not rendering: refused all the same
    env.reset(seed=0)
    path = shortest_path((0.0, 0.0, 0.0), (3.0, 0.0, 0.0), 1.0)
    env.set_planned_paths({"vehicle_0": path, 1: path})
    with pytest.raises(ValueError, match="must be a planners.Path; got str"):
        env.set_planned_paths({"vehicle_0": "x"})  # was AttributeError
    with pytest.raises(ValueError, match=r"unknown agents \['vehicle_7'\]"):
        env.set_planned_paths({"vehicle_7": path})  # was ignored
    with pytest.raises(ValueError, match="vehicle index 0 to 1; got 5"):
        env.set_planned_paths({5: path})
