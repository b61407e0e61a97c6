"""Infos are finite and keep the same keys, types and shapes at every step of every env."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import dubins_env  # noqa: F401  (registers the ids)
from dubins_env import formation_v0
from dubins_env.baselines.evaluation import run_episode
from dubins_env.baselines.policies import OraclePolicy, ShortestPolicy
from dubins_env.envs.formation_vector import MASKED_BY_FINAL, FormationVectorEnv

RUNNING = (
    "time",
    "time_to_go",
    "collisions",
    "episode_end",
    "arrival_time",
    "min_common_time",
    "formation_error",
    "heading_rmse",
    "shape_error",
    "success",
    "position_errors",
    "heading_errors",
    "arrived",
    "arrival_times",
    "all_arrived",
    "arrival_spread",
)


def signature(value):
    """What must not change from step to step: the keys, and each value's type, dtype and shape."""
    if isinstance(value, dict):
        return {k: signature(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return ("ndarray", value.dtype.str, value.shape)
    return type(value).__name__


def assert_finite(value, where):
    if isinstance(value, dict):
        for k, v in value.items():
            assert_finite(v, f"{where}[{k!r}]")
    elif isinstance(value, (np.ndarray, float, int, np.number)) and not isinstance(value, bool):
        assert np.all(np.isfinite(value)), f"{where} is not finite: {value!r}"


GYM = [
    ("dubins_env/Arrival-v0", {}),
    ("dubins_env/Arrival-v0", {"reward": "shaped", "feasibility_features": True, "action_type": "discrete"}),
    ("dubins_env/Arrival-v0", {"arrival_time": "gap", "max_cycles": 7}),
    ("dubins_env/Formation-v0", {}),
    ("dubins_env/Formation-v0", {"n_agents": 3, "formation": "line", "on_collision": "terminate", "max_cycles": 40}),
]


@pytest.mark.parametrize("env_id, kw", GYM)
def test_gymnasium_infos_are_finite_and_constant_over_whole_episodes(env_id, kw):
    env = gym.make(env_id, dt=0.3, **kw)
    env.action_space.seed(0)
    _, info = env.reset(seed=0)
    shape = signature(info)
    assert set(RUNNING) <= set(info)
    for episode in range(3):
        steps, done = 0, False
        while not done:
            _, _, term, trunc, info = env.step(env.action_space.sample())
            done = term or trunc
            steps += 1
            assert signature(info) == shape, f"step {steps} of episode {episode}"
            assert_finite(info, f"info at step {steps}")
            assert info["episode_end"] is done
        _, info = env.reset()
        assert signature(info) == shape and info["episode_end"] is False
        assert_finite(info, "reset info")


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"scenario": "paper-C", "reward": "shaped", "feasibility_features": True},
        {"n_agents": 1, "formation": "line", "max_cycles": 9},
    ],
)
def test_pettingzoo_infos_are_finite_and_constant_over_whole_episodes(kw):
    env = formation_v0.parallel_env(dt=0.3, **kw)
    _, infos = env.reset(seed=1)
    shape = signature(infos[env.possible_agents[0]])
    rng = np.random.default_rng(0)
    for _episode in range(2):
        while env.agents:
            actions = {a: rng.uniform(-1, 1, 1).astype(np.float32) for a in env.agents}
            _, _, terms, truncs, infos = env.step(actions)
            assert set(infos) == set(terms)
            for agent, info in infos.items():
                assert signature(info) == shape
                assert_finite(info, agent)
                assert info["episode_end"] is (terms[agent] or truncs[agent])
        _, infos = env.reset()
        assert all(signature(i) == shape for i in infos.values())
    aec = formation_v0.env(dt=0.5)
    aec.reset(seed=0)
    shape = signature(aec.infos["vehicle_0"])
    for agent in aec.agent_iter():
        _, _, term, trunc, info = aec.last()
        assert signature(info) == shape
        assert_finite(info, agent)
        aec.step(None if term or trunc else aec.action_space(agent).sample())


def test_undefined_arrival_times_and_spread_are_minus_one_with_a_mask():
    # the shortest paths arrive early and hold a circle: some vehicles pass their slot, some never do
    env = formation_v0.parallel_env(scenario="paper-B")
    info = run_episode(env, ShortestPolicy(), seed=0)
    arrived, times = info["arrived"], info["arrival_times"]
    assert arrived.dtype == bool and arrived.any() and not arrived.all()
    assert np.all(times[~arrived] == -1.0) and np.all((times[arrived] >= 0) & (times[arrived] <= info["time"]))
    assert info["all_arrived"] is False and info["arrival_spread"] == -1.0
    # the oracle brings everyone: the spread is defined, and the same whatever the convention
    info = run_episode(formation_v0.parallel_env(scenario="paper-A"), OraclePolicy(), seed=0)
    assert info["all_arrived"] is True and info["arrived"].all()
    assert info["arrival_spread"] == pytest.approx(np.ptp(info["arrival_times"]), abs=0) and info["arrival_spread"] >= 0


def test_results_are_placeholders_until_the_final_step_which_holds_the_scores_at_T():
    env = formation_v0.parallel_env(scenario="paper-A", dt=0.5)
    _, infos = env.reset(seed=0)
    finals = []
    while True:
        info = infos["vehicle_0"]
        finals.append(info["episode_end"])
        assert info["time_to_go"] == env.arrival_time - env.time and info["time"] == env.time
        if info["episode_end"]:
            break
        assert info["formation_error"] == info["heading_rmse"] == info["shape_error"] == -1.0
        assert info["success"] is False and info["position_error"] == -1.0
        assert np.all(info["position_errors"] == -1.0) and np.all(info["heading_errors"] == -1.0)
        _, _, _, _, infos = env.step({a: np.zeros(1, np.float32) for a in env.agents})
    assert finals[-1] is True and not any(finals[:-1]) and info["time"] == env.arrival_time
    err = np.hypot(*(env.poses[:, :2] - env.slots[:, :2]).T)
    assert np.array_equal(info["position_errors"], err)
    assert info["formation_error"] == math.sqrt(np.mean(err**2))
    assert [i["position_error"] for i in infos.values()] == err.tolist()


def test_evaluation_reports_the_spread_only_where_everyone_arrived():
    from dubins_env.baselines.evaluation import evaluate

    short = evaluate("shortest", episodes=1, scenario="paper-B")
    assert short["arrival_spread"] is None and math.isnan(short["per_episode"][0]["arrival_spread"])
    oracle = evaluate("oracle", episodes=1, scenario="paper-A")
    assert oracle["arrival_spread"] == pytest.approx(0.0, abs=0.051)


# -- the vector env ----------------------------------------------------------------------------


def assert_same_infos(ours, peer, where):
    """``ours`` holds every key of Gymnasium's ``peer`` with the same values, dtypes and masks
    (the masks of the episode results mark the final step, where the peer's are all True)."""
    assert {k for k in ours if not k.startswith("_")} == {k for k in peer if not k.startswith("_")}, where
    for key, value in peer.items():
        if key == "final_info":
            assert_same_infos(ours[key], value, where + " final_info")
        elif key == "final_obs":
            assert all((a is None and b is None) or np.array_equal(a, b) for a, b in zip(ours[key], value)), where
        elif key.startswith("_") and "episode_end" in ours and key[1:] in MASKED_BY_FINAL:
            assert np.array_equal(ours[key], value & ours["episode_end"]), (where, key)
        else:
            assert ours[key].dtype == value.dtype and ours[key].shape == value.shape, (where, key)
            assert np.array_equal(ours[key], value), (where, key)


@pytest.mark.parametrize("mode", ["NextStep", "SameStep", "Disabled"])
def test_vector_env_is_gymnasiums_sync_vector_env_of_formation_v0_step_for_step(mode):
    kw = {"dt": 0.4, "reward": "shaped"}
    ours = gym.make_vec("dubins_env/Formation-v0", num_envs=3, autoreset_mode=mode, **kw)
    peer = gym.make_vec(
        "dubins_env/Formation-v0",
        num_envs=3,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": AutoresetMode(mode)},
        **kw,
    )
    assert isinstance(ours.unwrapped, FormationVectorEnv)
    assert ours.metadata["autoreset_mode"] == peer.metadata["autoreset_mode"] == AutoresetMode(mode)
    assert ours.single_observation_space == peer.single_observation_space
    assert ours.single_action_space == peer.single_action_space
    assert ours.observation_space == peer.observation_space and ours.action_space == peer.action_space
    obs_a, info_a = ours.reset(seed=[3, 4, 5])
    obs_b, info_b = peer.reset(seed=[3, 4, 5])
    rng = np.random.default_rng(0)
    ends = 0
    for step in range(120):  # several episodes of each env, ending at different steps
        assert np.array_equal(obs_a, obs_b)
        assert_same_infos(info_a, info_b, f"step {step}")
        actions = rng.uniform(-1, 1, (3, 6)).astype(np.float32)
        obs_a, rew_a, term_a, trunc_a, info_a = ours.step(actions)
        obs_b, rew_b, term_b, trunc_b, info_b = peer.step(actions)
        assert np.array_equal(rew_a, rew_b)
        assert np.array_equal(term_a, term_b) and np.array_equal(trunc_a, trunc_b)
        ends += int(term_a.sum())
        if mode == "Disabled" and term_a.any():
            assert_same_infos(info_a, info_b, f"step {step}")
            with pytest.raises(ValueError, match="reset"):
                ours.step(actions)
            obs_a, info_a = ours.reset(options={"reset_mask": term_a | trunc_a})
            obs_b, info_b = peer.reset(options={"reset_mask": term_b | trunc_b})
    assert ends >= 6


def test_vector_infos_keep_their_keys_and_dtypes_at_every_step():
    envs = FormationVectorEnv(num_envs=4, n_agents=3, formation="line", dt=0.5, max_cycles=12)
    _, info = envs.reset(seed=0)
    shape = signature(info)
    for _ in range(40):
        _, _, term, trunc, info = envs.step(envs.action_space.sample())
        assert signature(info) == shape
        assert_finite(info, "vector info")
        assert np.array_equal(info["episode_end"], term | trunc) and np.array_equal(
            info["_formation_error"], info["episode_end"]
        )


def test_vector_reset_takes_seed_lists_and_reset_masks():
    envs = FormationVectorEnv(num_envs=3, n_agents=6)
    obs, _ = envs.reset(seed=[7, None, 9])
    single = formation_v0.parallel_env()
    o, _ = single.reset(seed=9)
    assert np.array_equal(obs[2], np.stack([o[a] for a in single.possible_agents]))
    again, _ = envs.reset(seed=[7, 1, 9])
    assert np.array_equal(again[0], obs[0]) and np.array_equal(again[2], obs[2])
    for _ in range(5):
        envs.step(np.zeros((3, 6), np.float32))
    before = envs.poses.copy()
    mask = np.array([False, True, False])
    obs, info = envs.reset(seed=[None, 9, None], options={"reset_mask": mask})
    assert np.array_equal(envs.poses[[0, 2]], before[[0, 2]])  # the others run on
    assert np.array_equal(obs[1], np.stack([o[a] for a in single.possible_agents]))  # env 1 now runs seed 9
    assert np.array_equal(info["_time"], mask) and info["time"][1] == 0.0 and info["time_to_go"][1] > 0
    _, _, _, _, info = envs.step(np.zeros((3, 6), np.float32))
    assert info["time"] == pytest.approx([6 * 0.05, 0.05, 6 * 0.05])


@pytest.mark.parametrize(
    "seed, options, match",
    [
        ([1, 2], None, "seed"),
        ("0", None, "seed"),
        (-1, None, "seed"),
        ([1.5, 2, 3], None, "seed"),
        (None, {"reset_mask": [True, False, True]}, "reset_mask"),
        (None, {"reset_mask": np.zeros(3, dtype=bool)}, "reset_mask"),
        (None, {"reset_mask": np.ones(2, dtype=bool)}, "reset_mask"),
        (None, {"starts": np.zeros((6, 3))}, "reset_mask"),
    ],
)
def test_vector_reset_refuses_bad_seeds_and_options(seed, options, match):
    envs = FormationVectorEnv(num_envs=3, n_agents=6)
    with pytest.raises(ValueError, match=match):
        envs.reset(seed=seed, options=options)


def test_make_vec_layouts_and_max_episode_steps():
    joint = gym.make_vec("dubins_env/Formation-v0", num_envs=2, vectorization_mode="vector_entry_point")
    single = gym.make("dubins_env/Formation-v0")
    assert joint.single_observation_space == single.observation_space
    per = gym.make_vec("dubins_env/Formation-v0", num_envs=2, observation_layout="per_vehicle", max_episode_steps=3)
    obs, _ = per.reset(seed=0)
    assert obs.shape == (2, 6, 19)
    for _ in range(3):
        _, _, term, trunc, _ = per.step(np.zeros((2, 6), np.float32))
    assert trunc.all() and not term.any()
    with pytest.raises(ValueError, match="observation_layout"):
        FormationVectorEnv(2, observation_layout="flat")
    with pytest.raises(ValueError, match="render"):
        gym.make_vec("dubins_env/Formation-v0", num_envs=2, render_mode="rgb_array")


# -- the global state --------------------------------------------------------------------------


def test_state_is_every_vehicle_pose_slot_speed_radius_and_time_to_go():
    kw = {"n_agents": 4, "formation": "line", "speed": [1.0, 1.5, 2.0, 1.0], "radius": [1, 2, 1, 3]}
    env = formation_v0.parallel_env(**kw)
    env.reset(seed=3)
    for _ in range(4):
        state = env.state()
        assert state.dtype == np.float32 and state.shape == env.state_space.shape == (41,)
        assert env.state_space.contains(state)
        per = state[:-1].reshape(4, 10).astype(float)
        p, s = env.poses, env.slots
        assert per[:, :2] == pytest.approx(p[:, :2], rel=1e-6)
        assert per[:, 2:4] == pytest.approx(np.c_[np.sin(p[:, 2]), np.cos(p[:, 2])], abs=1e-6)
        assert per[:, 4:6] == pytest.approx(s[:, :2], rel=1e-6)
        assert per[:, 6:8] == pytest.approx(np.c_[np.sin(s[:, 2]), np.cos(s[:, 2])], abs=1e-6)
        assert np.array_equal(per[:, 8], env.speeds) and np.array_equal(per[:, 9], env.radii)
        assert state[-1] == pytest.approx(env.arrival_time - env.time, rel=1e-6)
        env.step({a: np.full(1, 0.5, np.float32) for a in env.agents})
    aec = formation_v0.env(**kw)
    aec.reset(seed=3)
    assert aec.state_space == env.state_space
    env.reset(seed=3)
    assert np.array_equal(aec.state(), env.state())
    vec = FormationVectorEnv(2, **kw)
    vec.reset(seed=3)
    env.reset(seed=3)
    assert vec.state().shape == (2, 41) and np.array_equal(vec.state()[0], env.state())


def test_np_random_is_the_seeded_generator_of_the_starts():
    env = formation_v0.parallel_env()
    env.reset(seed=5)
    assert isinstance(env.np_random, np.random.Generator) and env.np_random_seed == 5
    draw = env.np_random.integers(1 << 30)
    env.reset(seed=5)
    assert env.np_random.integers(1 << 30) == draw
    env.np_random = np.random.default_rng(5)
    assert env.np_random_seed == -1
    assert env.unwrapped.np_random is env.np_random
