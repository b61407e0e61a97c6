"""envs.adapter: what the single-env front ends share (reset options, resets that are refused atomically)."""

import gymnasium as gym
import numpy as np
import pytest

from dubins_env import formation_v0  # (importing dubins_env registers the Gymnasium ids)

from .helpers import twins


def test_gymnasium_envs_refuse_options_that_are_not_dicts():
    import gymnasium as gym

    import dubins_env  # noqa: F401

    for env_id in ("dubins_env/Arrival-v0", "dubins_env/Formation-v0"):
        env = gym.make(env_id).unwrapped
        env.reset(seed=0)
        with pytest.raises(ValueError, match="dict"):
            env.reset(options=5)


@pytest.mark.parametrize(
    "make",
    [
        lambda: formation_v0.parallel_env(n_agents=3, formation="line"),
        lambda: gym.make("dubins_env/Formation-v0", n_agents=3, formation="line").unwrapped,
        lambda: gym.make("dubins_env/Arrival-v0").unwrapped,
    ],
    ids=["parallel", "Formation-v0", "Arrival-v0"],
)
@pytest.mark.parametrize(
    "options", [{"arrival_time": float("nan")}, {"arrival_time": 1e300}, {"slots": np.zeros((2, 2))}]
)
def test_a_refused_reset_with_a_seed_does_not_reseed(make, options):
    # the seed was applied before the options were checked: the running episode went on
    # unchanged, but every episode after it differed from a twin that never saw the call
    env, twin = twins(make)
    with pytest.raises(ValueError):
        env.reset(seed=99, options=options)
    assert env.np_random.bit_generator.state == twin.np_random.bit_generator.state
    first, second = env.reset(), twin.reset()
    obs = (lambda o: np.concatenate(list(o.values()))) if isinstance(first[0], dict) else np.asarray
    assert np.array_equal(obs(first[0]), obs(second[0]))
