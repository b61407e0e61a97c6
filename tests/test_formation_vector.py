"""envs.formation_vector: FormationVectorEnv, one array program over many formation episodes."""

import math

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from dubins_env import formation_v0
from dubins_env.envs.formation_vector import FormationVectorEnv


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
        env.np_random = np.random.default_rng(10 + i)
        o, _ = env.reset()
        assert np.array_equal(np.stack([o[a] for a in env.possible_agents]), obs[i])
    rng = np.random.default_rng(0)
    for _ in range(40):
        actions = rng.uniform(-1, 1, (num, 6)).astype(np.float32)
        obs, rew, term, trunc, info = envs.step(actions)
        for i, env in enumerate(singles):
            o, r, *_ = env.step({a: actions[i, k : k + 1] for k, a in enumerate(env.possible_agents)})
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


def test_the_batched_oracle_flies_every_env_to_its_formation():
    from dubins_env.baselines.policies import OraclePolicy

    envs = FormationVectorEnv(num_envs=2, n_agents=6, scenario="paper-A", dt=0.25)
    obs, _ = envs.reset(seed=0)
    oracle = OraclePolicy()
    oracle.reset(envs)
    for e in range(2):  # planned in one batched call: paths of exactly v T to every slot
        for path in oracle.plans[e].values():
            assert path.length == pytest.approx(envs.arrival_time[e], rel=1e-12)
    while True:
        obs, _, term, _, info = envs.step(oracle.act(envs, obs))
        if term.all():
            break
    assert np.all(info["formation_error"] < 1e-3)


def test_bad_arguments():
    with pytest.raises(ValueError, match="num_envs"):
        FormationVectorEnv(num_envs=0)
    envs = FormationVectorEnv(num_envs=2, n_agents=3, formation="line")
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        envs.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((2, 3), np.nan))


@pytest.mark.parametrize("name", ["oracle", "shortest"])
def test_baselines_drive_the_vector_env_as_they_drive_one_env(name):
    from dubins_env.baselines.evaluation import run_episode
    from dubins_env.baselines.policies import make_policy

    envs = FormationVectorEnv(num_envs=3, n_agents=6, dt=0.1, autoreset_mode="SameStep")
    envs.reset(seed=[4, 5, 6])
    policy = make_policy(name)
    policy.reset(envs)
    obs, ends = None, [None] * 3
    for _ in range(400):
        obs, _, term, trunc, info = envs.step(policy.act(envs, obs))
        for e in np.flatnonzero(term | trunc):
            if ends[e] is None:
                ends[e] = info["final_info"]["formation_error"][e]
        if all(x is not None for x in ends):
            break
    for e, seed in enumerate([4, 5, 6]):
        single = run_episode(formation_v0.parallel_env(n_agents=6, dt=0.1), make_policy(name), seed=seed)
        assert ends[e] == pytest.approx(single["formation_error"], rel=1e-9, abs=1e-12)
    if name == "oracle":
        assert len(policy.plans) == 3 and all(len(p) == 6 for p in policy.plans)
        # the autoreset envs were re-planned: the second episodes end on their slots too
        seen = np.zeros(3, dtype=bool)
        for _ in range(400):
            obs, _, term, trunc, info = envs.step(policy.act(envs, obs))
            seen |= term
            if term.any():
                assert np.all(info["final_info"]["formation_error"][term] < 1e-3)
            if seen.all():
                break
        assert seen.all()


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"reward": "shaped", "feasibility_features": True, "speed": [1.0, 1.5, 0.5, 1, 1, 2]},
        {"scenario": "paper-B"},
        {"assignment": "optimal", "n_agents": 4},
        {"arrival_slack": 0.3, "radius": [1.0, 0.5, 2.0, 1, 1, 1]},
        {"arrival_time": 9.0},
    ],
)
def test_batched_resets_start_the_same_episodes_as_one_at_a_time(kw):
    # reset_many draws every fleet, then asks for all their feasible sets in one call and
    # finds their arrival times in numpy (resolve_arrival_times)
    from dubins_env.task.config import TaskConfig
    from dubins_env.task.formation_task import FormationTask

    config = TaskConfig(**kw)
    batched, single = FormationTask(config, num_envs=9), FormationTask(config, num_envs=9)
    envs = [1, 2, 4, 5, 8]
    batched.reset_many(envs, [np.random.default_rng(s) for s in envs])
    for e in envs:
        single.reset(e, np.random.default_rng(e))
    for name in ("poses", "slots", "arrival_time", "total_steps", "steps", "arrived", "first_arrival"):
        assert np.array_equal(getattr(batched.fleet, name), getattr(single.fleet, name)), name
    assert np.array_equal(batched.observe(), single.observe()) and np.array_equal(batched.state(), single.state())
    assert np.array_equal(batched.potential, single.potential)
    assert np.array_equal(batched.min_common_time, single.min_common_time)
    rngs = [np.random.default_rng(0), np.random.default_rng(1), None]  # the last one fails
    states = [r.bit_generator.state for r in rngs[:2]]
    before = batched.fleet.poses.copy()
    with pytest.raises(AttributeError):
        batched.reset_many([0, 3, 6], rngs)
    assert [r.bit_generator.state for r in rngs[:2]] == states and np.array_equal(batched.fleet.poses, before)


def test_episodes_prepared_ahead_are_the_episodes_each_env_would_draw():
    # the vector env prepares the next episodes of the envs that end soonest, PREPARE_AHEAD at a
    # time, from their own generators: every env must still replay one env reset by reset,
    # through autoresets, a masked reset that keeps the generators and one that reseeds
    from dubins_env.envs import formation_vector

    num, cycles = 5, 7
    envs = FormationVectorEnv(num_envs=num, n_agents=6, max_cycles=cycles, reward="shaped")
    obs, _ = envs.reset(seed=20)
    singles = [formation_v0.parallel_env(max_cycles=cycles, reward="shaped") for _ in range(num)]
    for i, env in enumerate(singles):
        env.np_random = np.random.default_rng(20 + i)
        env.reset()
    rng = np.random.default_rng(1)
    ended = np.zeros(num, dtype=bool)
    prepared, reseeded = 0, False
    for t in range(60):
        reseed = t >= 30 and not reseeded and bool(envs._ahead)  # an env with an episode ready
        if t == 20 or reseed:  # env 1 restarts from its generator; later one is reseeded
            e = min(envs._ahead) if reseed else 1
            mask = np.zeros(num, dtype=bool)
            mask[e] = True
            seed = [99 if i == e else None for i in range(num)] if reseed else None
            obs, _ = envs.reset(seed=seed, options={"reset_mask": mask})
            if reseed:
                singles[e].np_random = np.random.default_rng(99)
                reseeded = True
            singles[e].reset()
            ended[e] = False
        prepared = max(prepared, len(envs._ahead))
        actions = rng.uniform(-1, 1, (num, 6)).astype(np.float32)
        obs, rew, term, trunc, info = envs.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:  # NEXT_STEP: this step reset env i
                o, _ = env.reset()
            else:
                o, *_ = env.step({a: actions[i, k : k + 1] for k, a in enumerate(env.possible_agents)})
            assert np.array_equal(np.stack([o[a] for a in env.possible_agents]), obs[i]), (t, i)
        ended = term | trunc
    assert reseeded and formation_vector.PREPARE_AHEAD >= num and prepared == num - 1  # all others were ready


def test_a_reset_that_raises_changes_no_env_and_no_generator():
    # env 1's seeded episode would take more than 1e9 steps: the whole reset is refused, the
    # other envs are not reset and nobody's generator is replaced, so what follows is what
    # would have followed without the call
    kw = dict(n_agents=1, start_region=(0, 1.2e8, 0, 1.2e8), dt=0.1)
    envs, twin = FormationVectorEnv(3, **kw), FormationVectorEnv(3, **kw)
    envs.reset(seed=[0, 0, 2])
    twin.reset(seed=[0, 0, 2])
    states = [r.bit_generator.state for r in envs._rngs]
    poses = envs.poses.copy()
    with pytest.raises(ValueError, match="would take"):
        envs.reset(seed=[5, 1, 7])
    assert [r.bit_generator.state for r in envs._rngs] == states and np.array_equal(envs.poses, poses)
    mask = np.array([True, False, True])
    a, _ = envs.reset(options={"reset_mask": mask})
    b, _ = twin.reset(options={"reset_mask": mask})
    assert np.array_equal(a, b)


def test_autoresets_of_many_touching_envs_drop_their_contacts_at_once():
    # every env resets while in contact: the contacts of all of them go in one pass (one
    # filter of the key array per env made this quadratic in the number of envs)
    envs = FormationVectorEnv(
        2000, 6, start_region=(-1, 1, -1, 1), min_separation=0.0, collision_radius=3.0, max_cycles=1, n_neighbours=0
    )
    envs.reset(seed=0)
    zeros = np.zeros((2000, 6))
    envs.step(zeros)
    assert envs.task.collisions.touching.all()
    envs.step(zeros)  # autoresets every env
    keys = envs.task.collisions.keys
    assert np.array_equal(np.unique(keys // envs.task.collisions.stride), np.arange(2000))  # only the new contacts


def _refusing(task, refusals):
    """Make ``task.prepare`` refuse its next ``refusals`` calls (as an episode beyond the supported scale is)."""
    real, left = task.prepare, [refusals]

    def prepare(envs, rngs):
        if left[0]:
            left[0] -= 1
            raise ValueError("the episode reaches beyond the supported scale (1e+09): a test's refusal")
        return real(envs, rngs)

    task.prepare = prepare
    return left


def test_same_step_starts_the_envs_a_masked_reset_left_unstarted():
    envs = FormationVectorEnv(3, n_agents=2, autoreset_mode=AutoresetMode.SAME_STEP, max_cycles=4)
    envs.reset(seed=0, options={"reset_mask": np.array([True, False, True])})
    actions = np.zeros((3, 2), dtype=np.float32)
    obs, rew, term, trunc, info = envs.step(actions)  # raised TypeError before
    assert info["time"].tolist() == [envs.config.dt, 0.0, envs.config.dt] and rew[1] == 0.0 and not term[1]
    for _ in range(3):
        obs, rew, term, trunc, info = envs.step(actions)
    assert trunc.tolist() == [True, False, True] and info["_final_obs"].tolist() == [True, False, True]
    assert info["time"].tolist() == [0.0, 3 * envs.config.dt, 0.0]  # 0 and 2 began again in the same step
    never = FormationVectorEnv(2, n_agents=2, autoreset_mode=AutoresetMode.SAME_STEP)  # never reset at all
    assert never.step(np.zeros((2, 2)))[4]["time"].tolist() == [0.0, 0.0]


def test_a_refused_autoreset_changes_nothing_in_same_step_mode():
    envs = FormationVectorEnv(2, n_agents=2, autoreset_mode=AutoresetMode.SAME_STEP, max_cycles=2)
    envs.reset(seed=1)
    actions = np.zeros((2, 2), dtype=np.float32)
    envs.step(actions)
    before = (envs.task.fleet.poses.copy(), envs.task.fleet.time.copy(), [r.bit_generator.state for r in envs._rngs])
    _refusing(envs.task, 10**6)  # every episode refused: the last step's autoreset cannot be made
    with pytest.raises(ValueError, match="env 0: its next episode and the 20 drawn after it were refused"):
        with pytest.warns(UserWarning, match="drawing another"):
            envs.step(actions)
    assert np.array_equal(envs.task.fleet.poses, before[0]) and np.array_equal(envs.task.fleet.time, before[1])
    assert [r.bit_generator.state for r in envs._rngs] == before[2]


def test_a_refused_next_episode_is_drawn_anew_not_again_at_every_step():
    envs = FormationVectorEnv(2, n_agents=2, max_cycles=2)  # NEXT_STEP
    envs.reset(seed=2)
    actions = np.zeros((2, 2), dtype=np.float32)
    envs.step(actions)
    _, _, _, trunc, _ = envs.step(actions)
    assert trunc.all()
    left = _refusing(envs.task, 3)  # the first draws of the next episodes are refused
    with pytest.warns(UserWarning, match="its next episode was refused"):
        _, _, _, _, info = envs.step(actions)  # stuck before: the same refused draw at every step
    assert left == [0] and info["time"].tolist() == [0.0, 0.0] and not envs.task.done.any()
    envs.step(actions)  # and on it goes
    assert envs.task.fleet.time.tolist() == [envs.config.dt] * 2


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
