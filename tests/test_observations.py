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


INTENT = {"n_agents": 6, "dt": 0.1, "n_neighbours": 2, "reward": "shaped"}


def _fly(steps: int, **kw):
    """Three random-6 envs flown ``steps`` steps with random commands (some beyond [-1, 1]):
    the observations and the world poses of every step, the commands as applied, the env."""
    from dubins_env.envs.formation_vector import FormationVectorEnv

    env = FormationVectorEnv(3, **kw)
    rng = np.random.default_rng(3)
    seen, poses, applied = [env.reset(seed=7)[0]], [env.task.fleet.poses.copy()], []
    for _ in range(steps):
        actions = rng.uniform(-1.3, 1.3, (3, kw["n_agents"])).astype(np.float32)
        seen.append(env.step(actions)[0])
        poses.append(env.task.fleet.poses.copy())
        applied.append(np.clip(actions, -1.0, 1.0))
    return seen, poses, applied, env


@pytest.mark.parametrize("features", [True, False])
def test_neighbour_intent_is_each_neighbours_last_command_and_spare_length(features):
    steps = 6
    on, poses, applied, env = _fly(steps, feasibility_features=features, neighbour_intent=True, **INTENT)
    off, _, _, plain = _fly(steps, feasibility_features=True, **INTENT)
    at, k, plain_at = env.config.layout, env.config.k, plain.config.layout
    assert at.intent.stop == at.size and at.intent.stop - at.intent.start == 2 * k == 4
    assert at.size == plain_at.size - 3 * (not features) + 2 * k
    for t in range(steps + 1):
        # turning the intent on moves nothing else
        before = off[t] if features else np.delete(off[t], np.arange(plain_at.size)[plain_at.feasibility], axis=-1)
        assert np.array_equal(on[t][..., : at.intent.start], before)
        spare = off[t][..., plain_at.feasibility.start]  # each vehicle's own (lm - b) / r
        for e in range(3):
            for i in range(6):
                x, y, theta = poses[t][e, i]
                intent = on[t][e, i, at.intent].reshape(k, 2)
                for m, (ahead, left) in enumerate(on[t][e, i, at.neighbours].reshape(k, 4)[:, :2]):
                    # which vehicle neighbour m is: the one at the place vehicle i sees it
                    world = np.array([x, y]) + ahead * np.array([np.cos(theta), np.sin(theta)])
                    world += left * np.array([-np.sin(theta), np.cos(theta)])
                    (j,) = np.flatnonzero(np.hypot(*(poses[t][e, :, :2] - world).T) < 1e-4)
                    assert j != i
                    assert intent[m, 0] == pytest.approx(applied[t - 1][e, j] if t else 0.0, abs=1e-7)
                    assert intent[m, 1] == spare[e, j]


def test_neighbour_intent_starts_at_no_command_and_is_checked():
    on, _, _, env = _fly(3, neighbour_intent=True, **INTENT)
    at = env.config.layout
    assert np.count_nonzero(on[-1][..., at.intent.start :: 2])  # the commands of the last step
    again, _ = env.reset(seed=8)
    assert not np.count_nonzero(again[..., at.intent.start :: 2])  # a new episode: no command yet
    assert formation_v0.parallel_env(n_neighbours=0, neighbour_intent=True).config.obs_dim == 7
    for bad in ("yes", 2, None):
        with pytest.raises(ValueError, match="neighbour_intent"):
            formation_v0.parallel_env(neighbour_intent=bad)


def test_neighbour_intent_is_the_same_in_the_parallel_env():
    from dubins_env.envs.formation_vector import FormationVectorEnv

    kw = dict(INTENT, feasibility_features=True, neighbour_intent=True)
    envs = FormationVectorEnv(2, **kw)
    obs, _ = envs.reset(seed=7)
    singles = [formation_v0.parallel_env(**kw) for _ in range(2)]
    for e, env in enumerate(singles):
        env.np_random = np.random.default_rng(7 + e)
    seen = [env.reset()[0] for env in singles]
    rng = np.random.default_rng(0)
    for _ in range(8):
        for e, env in enumerate(singles):
            assert np.array_equal(np.stack([seen[e][a] for a in env.possible_agents]), obs[e])
        actions = rng.uniform(-1.2, 1.2, (2, 6)).astype(np.float32)
        obs, *_ = envs.step(actions)
        seen = [
            env.step({a: actions[e, n : n + 1] for n, a in enumerate(env.possible_agents)})[0]
            for e, env in enumerate(singles)
        ]
    assert np.count_nonzero(obs[..., envs.config.layout.intent])
