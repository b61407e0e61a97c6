"""envs.formation_vector: FormationVectorEnv refuses bad actions without losing a running episode."""
import numpy as np
import pytest

from dubins_env.envs.formation_vector import FormationVectorEnv


def test_vector_env_keeps_running_episodes_after_a_rejected_action():
    envs = FormationVectorEnv(2, n_agents=3, formation="line", dt=0.5)
    envs.reset(seed=0)
    poses = envs.poses.copy()
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((2, 3), np.nan))
    assert np.array_equal(envs.poses, poses)


def test_vector_env_refuses_a_bad_action_at_an_autoreset_without_skipping_an_episode():
    kw = {"num_envs": 2, "n_agents": 3, "formation": "line", "dt": 0.5}
    envs, twin = FormationVectorEnv(**kw), FormationVectorEnv(**kw)
    zeros = np.zeros((2, 3), np.float32)
    for e in (envs, twin):
        e.reset(seed=0)
        while not e.step(zeros)[2].any():
            pass
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((2, 3), np.nan))  # the step that would reset the finished env
    a, b = envs.step(zeros), twin.step(zeros)
    assert np.array_equal(a[0], b[0]) and np.array_equal(envs.poses, twin.poses)
