"""dubins_env.envs.rendering: an env that has rendered pickles, and close() lets go of pygame."""

import os
import pickle

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: pygame windows go nowhere

import gymnasium as gym
import numpy as np
import pytest

import dubins_env  # noqa: F401  (registers the Gymnasium ids)
from dubins_env import formation_v0

pytest.importorskip("pygame", reason="the render extra is not installed: pip install '.[render]'")

MAKERS = {
    "parallel": lambda mode: formation_v0.parallel_env(render_mode=mode, scenario="paper-A"),
    "aec": lambda mode: formation_v0.env(render_mode=mode, scenario="paper-A"),
    "Formation-v0": lambda mode: gym.make("dubins_env/Formation-v0", render_mode=mode, scenario="paper-A"),
    "Arrival-v0": lambda mode: gym.make("dubins_env/Arrival-v0", render_mode=mode),
}


def pygame_objects(env):
    renderer = env.unwrapped._renderer
    return [name for name, value in vars(renderer).items() if type(value).__module__.startswith("pygame")]


def fly(env, steps):
    if hasattr(env, "possible_agents") and hasattr(env, "agent_iter"):  # AEC
        for _ in range(steps * len(env.possible_agents)):
            env.step(np.zeros(1, np.float32))
    elif hasattr(env, "possible_agents"):
        for _ in range(steps):
            env.step({a: np.zeros(1, np.float32) for a in env.agents})
    else:
        for _ in range(steps):
            env.step(np.zeros(env.action_space.shape, np.float32))


@pytest.mark.parametrize("name", MAKERS)
def test_an_env_that_has_rendered_pickles_and_renders_the_same_frames_again(name):
    env = MAKERS[name]("rgb_array")
    env.reset(seed=3)
    fly(env, 5)
    env.render()
    assert pygame_objects(env)  # the surface and the font are made at the first draw
    copy = pickle.loads(pickle.dumps(env))
    assert pygame_objects(copy) == []  # dropped, made again on demand
    fly(env, 3)
    fly(copy, 3)
    frame, again = env.render(), copy.render()
    assert frame.shape == (640, 640, 3) and np.array_equal(frame, again)  # trails and view kept
    env.close()
    copy.close()


@pytest.mark.parametrize("mode", ["rgb_array", "human"])
@pytest.mark.parametrize("name", MAKERS)
def test_close_releases_every_pygame_object_and_a_closed_env_pickles(name, mode):
    env = MAKERS[name](mode)
    env.reset(seed=0)
    env.render()
    assert pygame_objects(env)
    env.close()
    assert pygame_objects(env) == []
    pickle.dumps(env)
    env.close()  # twice is harmless
