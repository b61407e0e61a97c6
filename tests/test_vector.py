"""FormationVectorEnv: one array program over many formation episodes."""
import math

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from dubins_env import formation_v0
from dubins_env.control import turn_command
from dubins_env.vector import FormationVectorEnv
from planners import elongate


def test_spaces_shapes_and_dtypes():
    envs = FormationVectorEnv(num_envs=8, n_agents=6)
    obs, info = envs.reset(seed=0)
    assert obs.shape == (8, 6, 19) and obs.dtype == np.float32 and obs in envs.observation_space
    assert envs.action_space.shape == (8, 6)
    obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
    assert rew.shape == (8,) and term.dtype == bool and trunc.dtype == bool
    assert info["agent_rewards"].shape == (8, 6) and info["_time"].all()
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP


def test_each_env_matches_the_single_env_step_for_step():
    # the vector env and formation_v0 are the same core: same seeds, same actions, same poses
    num = 3
    envs = FormationVectorEnv(num_envs=num, n_agents=6, reward="shaped")
    obs, _ = envs.reset(seed=10)
    singles = [formation_v0.parallel_env(reward="shaped") for _ in range(num)]
    for i, env in enumerate(singles):
        env._np_random = np.random.default_rng(10 + i)
        o, _ = env.reset()
        assert np.array_equal(np.stack([o[a] for a in env.possible_agents]), obs[i])
    rng = np.random.default_rng(0)
    for _ in range(40):
        actions = rng.uniform(-1, 1, (num, 6)).astype(np.float32)
        obs, rew, term, trunc, info = envs.step(actions)
        for i, env in enumerate(singles):
            o, r, *_ = env.step({a: actions[i, k:k + 1] for k, a in enumerate(env.possible_agents)})
            assert np.array_equal(np.stack([o[a] for a in env.possible_agents]), obs[i])
            assert sum(r.values()) == pytest.approx(rew[i], abs=1e-12)


def test_next_step_autoreset_and_final_scores():
    envs = FormationVectorEnv(num_envs=4, n_agents=6, scenario="paper-B", dt=0.5)
    envs.reset(seed=0)
    steps = math.ceil(envs.arrival_time[0] / 0.5 - 1e-9)
    zeros = np.zeros((4, 6), np.float32)
    for k in range(steps):
        obs, rew, term, trunc, info = envs.step(zeros)
        assert term.all() == (k == steps - 1)
    assert info["_formation_error"].all() and np.all(np.isfinite(info["formation_error"]))
    assert np.all(info["arrival_time"] == envs.arrival_time)
    # the next step resets every env: time back to 0, rewards 0, not terminated
    obs, rew, term, trunc, info = envs.step(zeros)
    assert np.all(info["time"] == 0.0) and np.all(rew == 0.0) and not term.any()
    assert not info["_formation_error"].any() and not info["episode_end"].any()  # no episode ended in this step


def test_oracle_commands_fly_every_env_to_its_formation():
    envs = FormationVectorEnv(num_envs=2, n_agents=6, scenario="paper-A", dt=0.25)
    envs.reset(seed=0)
    plans = [[elongate(envs.poses[e, i], envs.slots[e, i], envs.arrival_time[e]) for i in range(6)] for e in range(2)]
    while True:
        t = envs.task.fleet.time
        acts = np.array([[turn_command(plans[e][i].tail(t[e]), min(0.25, envs.arrival_time[e] - t[e]))
                          for i in range(6)] for e in range(2)], np.float32)
        _, _, term, _, info = envs.step(acts)
        if term.all():
            break
    assert np.all(info["formation_error"] < 0.5)  # open loop on coarse steps: close, not exact


def test_bad_arguments():
    with pytest.raises(ValueError, match="num_envs"):
        FormationVectorEnv(num_envs=0)
    envs = FormationVectorEnv(num_envs=2, n_agents=3, formation="line")
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        envs.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((2, 3), np.nan))
