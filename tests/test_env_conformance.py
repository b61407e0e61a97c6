"""Gymnasium's and PettingZoo's own checkers, run on every environment."""

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: pygame windows go nowhere

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.utils.env_match import check_environments_match
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
    state_test,
)

import dubins_env  # noqa: F401  (registers the ids)
from dubins_env import formation_v0

pytestmark = pytest.mark.filterwarnings("ignore:.*observation space.*:UserWarning")


@pytest.mark.parametrize("env_id", ["dubins_env/Arrival-v0", "dubins_env/Formation-v0"])
@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
@pytest.mark.parametrize("kw", [{}, {"action_type": "discrete", "reward": "shaped", "feasibility_features": True}])
def test_gymnasium_check_env(env_id, render_mode, kw):
    env = gym.make(env_id, render_mode=render_mode, **kw)
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"action_type": "discrete", "n_agents": 4, "formation": "line"},
        {"scenario": "paper-C", "reward": "shaped", "feasibility_features": True},
    ],
)
def test_pettingzoo_parallel_api(kw):
    parallel_api_test(formation_v0.parallel_env(**kw), num_cycles=400)


def test_pettingzoo_aec_api():
    api_test(formation_v0.env(), num_cycles=200)
    api_test(formation_v0.env(action_type="discrete", n_agents=3, formation="wedge"), num_cycles=200)


@pytest.mark.parametrize("env_id", ["dubins_env/Arrival-v0", "dubins_env/Formation-v0"])
@pytest.mark.parametrize("kw", [{}, {"reward": "shaped", "feasibility_features": True, "dt": 0.3}])
def test_gymnasium_environments_match_over_whole_episodes(env_id, kw):
    # default info comparison ("equivalence"): NaN in an info would fail it
    check_environments_match(gym.make(env_id, **kw), gym.make(env_id, **kw), num_steps=600, seed=3)


def test_pettingzoo_seed_and_max_cycles_and_render():
    # the seed tests run whole episodes (500 cycles) and compare every info
    parallel_seed_test(lambda: formation_v0.parallel_env(reward="shaped"))
    parallel_seed_test(lambda: formation_v0.parallel_env(dt=0.3, scenario="paper-B", feasibility_features=True))
    seed_test(formation_v0.env)
    seed_test(lambda: formation_v0.env(dt=0.3, n_agents=3, formation="wedge", action_type="discrete"))
    max_cycles_test(formation_v0)
    render_test(formation_v0.env)


def test_pettingzoo_state():
    state_test(formation_v0.env(dt=0.3), formation_v0.parallel_env(dt=0.3), num_cycles=200)
    state_test(formation_v0.env(n_agents=2, formation="line"), formation_v0.parallel_env(n_agents=2, formation="line"))


def test_spaces_are_cached_per_agent_and_terminations_are_bool():
    env = formation_v0.parallel_env()
    assert env.observation_space("vehicle_0") is env.observation_space("vehicle_0")
    assert env.action_space("vehicle_3") is env.action_space("vehicle_3")
    env.reset(seed=0)
    _, rewards, terms, truncs, _ = env.step({a: np.zeros(1, np.float32) for a in env.agents})
    assert all(type(v) is bool for v in list(terms.values()) + list(truncs.values()))
    assert all(type(v) is float for v in rewards.values())


def test_rgb_array_frames():
    env = formation_v0.parallel_env(render_mode="rgb_array", scenario="paper-A")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 5  # something was drawn


def test_raw_env_is_the_unwrapped_aec_env_and_help_shows_the_tables():
    import pydoc

    from pettingzoo import AECEnv
    from pettingzoo.utils.wrappers import BaseWrapper

    raw = formation_v0.raw_env(n_agents=3, formation="line")
    assert isinstance(raw, AECEnv) and not isinstance(raw, BaseWrapper)  # not order-enforcing (nor any wrapper)
    wrapped = formation_v0.env(n_agents=3, formation="line")
    assert type(wrapped.env) is formation_v0.raw_env
    text = pydoc.render_doc(formation_v0.raw_env, renderer=pydoc.plaintext)
    assert "| argument | default | meaning |" in text and "## Info" in text and "## State" in text
    assert "| argument | default | meaning |" in pydoc.render_doc(formation_v0.parallel_env(), renderer=pydoc.plaintext)
    raw.reset(seed=0)
    assert raw.state().shape == (31,) and raw.agent_selection == "vehicle_0"
