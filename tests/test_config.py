"""task.config: TaskConfig validates every argument of the environments and builds the
observation, action and state spaces that every front end exposes."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.vector.utils import batch_space

from dubins_env import formation_v0  # (importing dubins_env registers the Gymnasium ids)
from dubins_env.envs.formation_vector import FormationVectorEnv
from dubins_env.task.config import TaskConfig


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"n_agents": 0}, "n_agents"),
        ({"formation": "blob"}, "formation"),
        ({"dt": -1.0}, "dt"),
        ({"speed": [1.0, 2.0]}, "speed"),
        ({"radius": 0.0}, "radius"),
        ({"arrival_time": "soon"}, "arrival_time"),
        ({"arrival_time": -3.0}, "arrival_time"),
        ({"max_cycles": 0}, "max_cycles"),
        ({"action_type": "joystick"}, "action_type"),
        ({"reward": "dense"}, "reward"),
        ({"heading_weight": -1.0}, "heading_weight"),
        ({"heading_weight": float("nan")}, "heading_weight"),
        ({"scenario": "paper-D"}, "scenario"),
        ({"n_agents": 4, "formation": "line", "scenario": "paper-A"}, "6 vehicles"),
        ({"obstacles": [[[0, 0], [1, 1]]]}, "obstacle"),
        ({"on_collision": "bounce"}, "on_collision"),
        ({"render_mode": "ascii"}, "render_mode"),
    ],
)
def test_bad_arguments_raise_value_error(kw, match):
    with pytest.raises(ValueError, match=match):
        formation_v0.parallel_env(**kw)


# -- the spaces: TaskConfig builds them, each front end exposes them --------------------------

SPACE_CASES = [
    {},
    {"action_type": "discrete"},
    {"n_agents": 4, "formation": "line", "n_neighbours": 2, "feasibility_features": True},
    {"n_agents": 3, "formation": "line", "action_type": "discrete", "feasibility_features": True},
    {"n_agents": 1, "formation": "line"},
]


@pytest.mark.parametrize("kw", SPACE_CASES)
def test_the_spaces_are_those_the_config_describes(kw):
    config = TaskConfig(**kw)
    n, d = config.n_agents, config.obs_dim
    assert d == 7 + 4 * config.k + (3 if config.feasibility_features else 0)
    assert config.observation_space() == spaces.Box(-np.inf, np.inf, (d,), np.float32)
    assert config.fleet_observation_space() == spaces.Box(-np.inf, np.inf, (n * d,), np.float32)
    assert config.fleet_observation_space(per_vehicle=True) == spaces.Box(-np.inf, np.inf, (n, d), np.float32)
    if config.action_type == "discrete":
        assert config.action_space() == spaces.Discrete(3)
        assert config.fleet_action_space() == spaces.MultiDiscrete([3] * n)
    else:
        assert config.action_space() == spaces.Box(-1.0, 1.0, (1,), np.float32)
        assert config.fleet_action_space() == spaces.Box(-1.0, 1.0, (n,), np.float32)
    state = config.state_space()
    assert state.shape == (config.state_dim,) == (10 * n + 1,) and state.dtype == np.float32
    assert state.low[-1] == 0.0 and state.high[-1] == np.inf  # the time to go


@pytest.mark.parametrize("kw", SPACE_CASES)
def test_formation_v0_exposes_the_per_vehicle_spaces_and_the_state_space(kw):
    config = TaskConfig(**kw)
    parallel = formation_v0.parallel_env(**kw)
    aec = formation_v0.env(**kw)
    for env in (parallel, aec):
        assert env.state_space == config.state_space()
        for agent in env.possible_agents:
            assert env.observation_space(agent) == config.observation_space()
            assert env.action_space(agent) == config.action_space()
    observations, _ = parallel.reset(seed=0)
    assert all(parallel.observation_space(a).contains(o) for a, o in observations.items())
    assert parallel.state_space.contains(parallel.state())
    assert all(parallel.action_space(a).contains(parallel.action_space(a).sample()) for a in parallel.agents)


@pytest.mark.parametrize("kw", SPACE_CASES)
def test_formation_gymnasium_env_exposes_the_fleet_spaces(kw):
    config = TaskConfig(**kw)
    env = gym.make("dubins_env/Formation-v0", **kw)
    assert env.observation_space == config.fleet_observation_space()
    assert env.action_space == config.fleet_action_space()
    observation, _ = env.reset(seed=0)
    assert env.observation_space.contains(observation)
    assert env.observation_space.contains(env.step(env.action_space.sample())[0])


@pytest.mark.parametrize("kw", [{}, {"action_type": "discrete"}, {"feasibility_features": True}])
def test_arrival_v0_exposes_the_one_vehicle_spaces(kw):
    env = gym.make("dubins_env/Arrival-v0", **kw)
    config = env.unwrapped.config
    assert config.n_agents == 1 and config.k == 0
    assert env.observation_space == config.observation_space()
    assert env.action_space == config.action_space()
    assert env.observation_space.shape == ((10,) if kw.get("feasibility_features") else (7,))
    observation, _ = env.reset(seed=0)
    assert env.observation_space.contains(observation)
    assert env.observation_space.contains(env.step(env.action_space.sample())[0])


@pytest.mark.parametrize("layout", ["per_vehicle", "joint"])
@pytest.mark.parametrize("kw", SPACE_CASES)
def test_the_vector_env_exposes_the_fleet_spaces_in_either_layout(kw, layout):
    config = TaskConfig(**kw)
    kw = dict(kw)
    envs = FormationVectorEnv(3, n_agents=kw.pop("n_agents", 6), observation_layout=layout, **kw)
    single = config.fleet_observation_space(per_vehicle=layout == "per_vehicle")
    assert envs.single_observation_space == single
    assert envs.single_action_space == config.fleet_action_space()
    assert envs.observation_space == batch_space(single, 3)
    assert envs.action_space == batch_space(config.fleet_action_space(), 3)
    observations, _ = envs.reset(seed=0)
    assert envs.observation_space.contains(observations)
    assert envs.observation_space.contains(envs.step(envs.action_space.sample())[0])


def test_make_vec_gives_formation_v0s_single_spaces():
    envs = gym.make_vec("dubins_env/Formation-v0", num_envs=2, n_agents=3, formation="line", action_type="discrete")
    config = TaskConfig(n_agents=3, formation="line", action_type="discrete")
    assert envs.single_observation_space == config.fleet_observation_space()
    assert envs.single_action_space == config.fleet_action_space()
