"""Training paths with Stable-Baselines3 and SuperSuit (the ``rl`` extra), on tiny budgets.

Skipped, with the reason, when the extra is not installed.
"""

import json
import pathlib
import pickle
import runpy
import sys

import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="the rl extra is not installed: pip install '.[rl]'")
pytest.importorskip("supersuit", reason="the rl extra is not installed: pip install '.[rl]'")

from dubins_env.envs.formation_vector import FormationVectorEnv  # noqa: E402
from dubins_env.integrations.sb3 import vehicle_vec_env  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
KEYS = {"policy", "scenario", "episodes", "formation_error", "success_rate", "arrival_spread", "collisions"}


@pytest.fixture
def in_process(monkeypatch, capsys):
    """Runs a script's command line in this process (as ``python script args`` from the repository's
    root would), sparing each test a Python and torch start-up; the scripts set torch's threads to 1,
    put back afterwards."""
    import torch

    threads = torch.get_num_threads()
    monkeypatch.chdir(ROOT)

    def run(argv, main=None):
        monkeypatch.setattr(sys, "argv", [str(a) for a in argv])
        capsys.readouterr()
        if main is None:
            runpy.run_path(str(argv[0]), run_name="__main__")
        else:
            main()
        captured = capsys.readouterr()
        run.err = captured.err  # what the script wrote to stderr
        return captured.out

    yield run
    torch.set_num_threads(threads)


@pytest.fixture
def _run(in_process):
    def run(script, *args, tmp):
        out = in_process([ROOT / "examples" / script, *args, "--out-dir", tmp])
        return json.loads(out.strip().splitlines()[-1])

    return run


def test_ppo_on_arrival_end_to_end(tmp_path, _run):
    # one rollout of 64 steps of 0.5: a few whole episodes (each a row of the learning curve)
    result = _run("train_sb3_arrival.py", "--timesteps", "64", "--dt", "0.5", "--episodes", "2", tmp=tmp_path)
    assert KEYS <= set(result) and result["episodes"] == 2 and result["n_agents"] == 1
    assert (tmp_path / "model.zip").exists() and (tmp_path / "learning_curve.png").exists()
    assert (tmp_path / "vecnormalize.pkl").exists()
    curve = (tmp_path / "learning_curve.csv").read_text().splitlines()
    assert curve[0] == "timesteps,episode_return" and len(curve) > 1


@pytest.mark.parametrize("backend", ["supersuit", "vector"])
def test_parameter_shared_ppo_on_formation_end_to_end(tmp_path, backend, _run):
    # one rollout of 33 steps of 0.5 for each of the 12 vehicles: whole episodes, ended and reset
    result = _run(
        "train_sb3_formation.py",
        "--backend",
        backend,
        "--timesteps",
        "400",
        "--num-envs",
        "2",
        "--dt",
        "0.5",
        "--episodes",
        "1",
        tmp=tmp_path,
    )
    assert KEYS <= set(result) and result["policy"] == f"ppo-{backend}"
    assert (tmp_path / f"model_{backend}.zip").exists() and (tmp_path / f"vecnormalize_{backend}.pkl").exists()
    assert len((tmp_path / f"learning_curve_{backend}.csv").read_text().splitlines()) > 1


def test_rl_benchmark_protocol_end_to_end(tmp_path, in_process, monkeypatch):
    # the protocol on a smoke-test budget: its training on 2 envs at a time instead of 16 (one
    # rollout of 256 steps still) and its learning-curve points on 1 episode instead of 10
    monkeypatch.syspath_prepend(str(ROOT / "benchmarks"))
    monkeypatch.delitem(sys.modules, "rl_benchmark", raising=False)
    import rl_benchmark as b

    assert (b.NUM_ENVS, b.CURVE_EPISODES) == (16, 10)
    monkeypatch.setattr(b, "NUM_ENVS", 2)
    monkeypatch.setattr(b, "CURVE_EPISODES", 1)
    in_process(
        [
            "rl_benchmark.py",
            "--timesteps",
            "2000",
            "--seeds",
            "0",
            "--variants",
            "shaped+feat",
            "--episodes",
            "1",
            "--collision-penalty",
            "2",
            "--policy-files",
            ROOT / "examples" / "pretrained" / "bc-random6.zip",
            "--out-dir",
            tmp_path,
        ],
        main=b.main,
    )
    results = json.loads((tmp_path / "results.json").read_text())
    rows = results["results"]
    assert list(rows) == ["random", "shortest", "oracle", "bc (bc-random6.zip)", "PPO shaped+feat, penalty 2 (2k)"]
    # a policy file is a row of the same suites, with the command that made it
    assert set(rows["bc (bc-random6.zip)"][0]) == set(rows["oracle"][0])
    assert results["policy_files"]["bc (bc-random6.zip)"]["command"].startswith("python benchmarks/imitation.py")
    assert set(rows["oracle"][0]) == {"paper-A", "paper-B", "paper-C", "random-3", "random-6", "random-12"}
    assert max(s["formation_error"] for s in rows["oracle"][0].values()) < 1e-2  # the oracle really flies the plan
    assert results["curves"]["shaped+feat, penalty 2"][0][0][0] > 0  # (steps, formation_error, heading_rmse) rows
    assert "| PPO shaped+feat, penalty 2 (2k) |" in (tmp_path / "table.md").read_text()
    run = tmp_path / "runs" / "shaped+feat-penalty2-0"
    assert (tmp_path / "learning_curves.png").exists() and (run / "model.zip").exists()
    # the run is also one policy file, which evaluate scores with the observations it was trained on
    from dubins_env.integrations.sb3 import load_policy

    policy = load_policy(str(run / "policy.zip"))
    assert policy.env_kwargs["feasibility_features"] and policy.env_kwargs["n_neighbours"] == 2
    assert policy.about["timesteps"] == 2000 and policy.name == "ppo-shaped+feat"
    # the penalty read off the env PPO trained on (a flag taken and dropped would show 0 here)
    assert policy.about["collision_penalty"] == 2.0 and policy.about["command"].endswith("--collision-penalty 2")
    with open(run / "vecnormalize.pkl", "rb") as fh:
        trained_behind = pickle.load(fh)
    obs = np.random.default_rng(0).normal(size=(4, 18)).astype(np.float32)
    np.testing.assert_allclose(policy.normalizer.normalize_obs(obs), trained_behind.normalize_obs(obs), rtol=1e-6)


def test_vehicle_vec_env_resets_in_the_same_step():
    envs = FormationVectorEnv(num_envs=2, n_agents=3, formation="line", dt=2.0, arrival_time=3.0)
    venv = vehicle_vec_env(envs)
    assert venv.num_envs == 6
    obs = venv.reset()
    assert obs.shape == (6, envs.config.obs_dim)
    venv.step_async(np.zeros((6, 1)))
    obs, rewards, dones, infos = venv.step_wait()
    assert not dones.any() and rewards.shape == (6,)
    venv.step_async(np.zeros((6, 1)))  # T = 3: the second step (shortened to 1) ends every episode
    obs, rewards, dones, infos = venv.step_wait()
    assert dones.all() and all("terminal_observation" in info for info in infos)
    assert np.all(envs.task.fleet.time == 0.0)  # already reset: SB3's same-step convention
    assert np.allclose(obs[:, 4], envs.arrival_time.repeat(3))  # fresh episodes: full time to go


@pytest.mark.parametrize("env_id", ["dubins_env/Arrival-v0", "dubins_env/Formation-v0"])
def test_sb3_check_env_and_a_monitored_rollout(env_id):
    import gymnasium as gym
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    import dubins_env  # noqa: F401

    check_env(gym.make(env_id).unwrapped, warn=True)
    venv = DummyVecEnv([lambda: Monitor(gym.make(env_id, dt=0.5))] * 2)
    venv.seed(0)
    venv.reset()
    episodes = 0
    for _ in range(120):
        _, rewards, dones, infos = venv.step(np.stack([venv.action_space.sample() for _ in range(2)]))
        for done, info in zip(dones, infos):
            if done:
                episodes += 1
                assert info["episode_end"] and np.isfinite(info["episode"]["r"]) and info["formation_error"] >= 0
    assert episodes >= 4


@pytest.mark.parametrize("frames", [3, (1, 4)])  # (1, 4): a random skip, drawn from the env's np_random
def test_supersuit_frame_skip_over_whole_episodes(frames):
    import supersuit

    from dubins_env import formation_v0

    env = supersuit.frame_skip_v0(formation_v0.parallel_env(dt=0.2, scenario="paper-B"), frames)
    rng = np.random.default_rng(0)
    for seed in (0, 1):
        env.reset(seed=seed)
        steps, infos = 0, {}
        while env.agents:
            actions = {a: rng.uniform(-1, 1, 1).astype(np.float32) for a in env.agents}
            _, rewards, terms, truncs, infos = env.step(actions)
            steps += 1
        assert all(terms.values()) and infos["vehicle_0"]["episode_end"] and infos["vehicle_0"]["time_to_go"] == 0.0
        assert steps < 8.73 / 0.2  # several frames a step
    if not isinstance(frames, int):
        return  # SuperSuit's AEC frame skip takes a fixed number of frames only
    aec = supersuit.frame_skip_v0(formation_v0.env(dt=0.5, n_agents=3, formation="line"), frames)
    aec.reset(seed=0)
    ended = 0
    for agent in aec.agent_iter():
        _, _, term, trunc, info = aec.last()
        ended += bool(term or trunc)
        aec.step(None if term or trunc else aec.action_space(agent).sample())
    # (SuperSuit's AEC frame skip hands on the info of the frame before the last one)
    assert ended == 3 and aec.unwrapped.time == aec.unwrapped.arrival_time


@pytest.mark.parametrize("backend", ["supersuit", "vector"])
def test_one_vehicle_in_one_env_trains_from_any_folder_with_progress(tmp_path, backend, in_process, monkeypatch):
    # SuperSuit's uint8 dones made SB3's VecNormalize raise IndexError for one vehicle in one env;
    # without --out-dir the example writes under out/ of the folder it runs in
    monkeypatch.chdir(tmp_path)
    out = in_process(
        [ROOT / "examples" / "train_sb3_formation.py", "--backend", backend, "--n-agents", "1", "--num-envs", "1"]
        + ["--timesteps", "300", "--dt", "0.5", "--episodes", "1"]
    )
    result = json.loads(out.strip().splitlines()[-1])
    assert result["n_agents"] == 1 and result["episodes"] == 1
    assert (tmp_path / "out" / "sb3_formation" / f"model_{backend}.zip").exists()
    progress = [line for line in in_process.err.splitlines() if line.startswith("steps ")]
    assert len(progress) >= 2 and "/ 300:" in progress[0] and "mean return" in progress[-1]


def test_supersuit_vec_env_seeds_and_gives_bool_dones():
    from stable_baselines3.common.vec_env import VecNormalize

    from dubins_env import formation_v0
    from dubins_env.integrations.sb3 import supersuit_vec_env

    inner = supersuit_vec_env(formation_v0.parallel_env(n_agents=1, formation="line", dt=0.5))
    starts = []
    for seed in (3, 3, 4):  # PPO(seed=...) seeds through seed(), which SuperSuit's ConcatVecEnv lacks
        inner.seed(seed)
        starts.append(inner.reset())
    assert np.array_equal(starts[0], starts[1]) and not np.array_equal(starts[0], starts[2])
    venv = VecNormalize(inner)
    venv.reset()
    ended = 0
    for _ in range(40):
        _, _, dones, _ = venv.step(np.zeros((1, 1), np.float32))
        assert dones.dtype == bool
        ended += int(dones.sum())
    assert ended >= 1  # whole episodes, ended and reset through VecNormalize
    with pytest.raises(ValueError, match="num_envs must be a positive integer"):
        supersuit_vec_env(formation_v0.parallel_env(), 0)


def test_supersuit_black_death_v3_cannot_end_our_episodes():
    # the README's Training section and docs/training.md say so: black_death_v3 ends an episode only where an agent is
    # terminated AND truncated, and ours terminate at T (or are truncated at max_cycles), never both.
    # If this fails, a SuperSuit release has fixed the wrapper: change those paragraphs.
    import supersuit

    from dubins_env import formation_v0

    for kw in ({}, {"max_cycles": 5}):
        env = supersuit.black_death_v3(formation_v0.parallel_env(dt=0.5, n_agents=3, formation="line", **kw))
        env.reset(seed=0)
        inner = env.unwrapped
        steps = 0
        while inner.agents:
            _, _, terms, truncs, _ = env.step({a: np.zeros(1, np.float32) for a in env.agents})
            steps += 1
        assert steps == 5 if kw else inner.time == inner.arrival_time  # truncated, or terminated at T
        assert env.agents and not any(terms.values()) and not any(truncs.values())  # the end is missed
        with pytest.raises(ValueError, match="finished episode"):
            env.step({a: np.zeros(1, np.float32) for a in env.agents})
