"""The BenchMARL task family and training path (the ``benchmarl`` extra), on tiny budgets.

Skipped, with the reason, when the extra is not installed (it pins torchrl 0.11, so it has
its own virtual environment: see the README's "With BenchMARL" command).
"""

import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

REASON = (
    "the benchmarl extra is not installed: pip install torch==2.13.0 && pip install '.[benchmarl]' "
    "(its own venv: it pins torchrl 0.11)"
)
pytest.importorskip("benchmarl", reason=REASON)
torch = pytest.importorskip("torch", reason=REASON)

from dubins_env import formation_v0  # noqa: E402
from dubins_env.baselines.evaluation import evaluate  # noqa: E402
from dubins_env.envs.torchrl_env import FormationTorchEnv  # noqa: E402
from dubins_env.integrations import benchmarl as bt  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
TINY = dict(
    on_policy_collected_frames_per_batch=200,
    on_policy_n_envs_per_worker=2,
    on_policy_minibatch_size=100,
    on_policy_n_minibatch_iters=1,
    off_policy_collected_frames_per_batch=200,
    off_policy_n_envs_per_worker=2,
    off_policy_n_optimizer_steps=2,
    off_policy_train_batch_size=16,
    off_policy_memory_size=1000,
    evaluation=False,
)


def test_the_task_family_and_its_registry(tmp_path):
    import benchmarl.environments as registry

    names = [bt.task_name(m) for m in bt.FormationBenchmarlTask]
    assert names == ["random-6", "random-12", "paper-A", "paper-B", "paper-C"] == list(bt.TASK_CONFIGS)
    keys = bt.register()
    assert keys == [f"dubins_formation/{n.lower().replace('-', '_')}" for n in names] and bt.register() == keys
    assert registry.task_config_registry["dubins_formation/paper_b"] is bt.FormationBenchmarlTask.PAPER_B
    assert registry.tasks.count(bt.FormationBenchmarlTask) == 1
    # the config is the env's keyword arguments; get_task() with none gives the family's
    task = bt.FormationBenchmarlTask.RANDOM_12.get_task()
    assert task.config == bt.TASK_CONFIGS["random-12"] and task.config is not bt.TASK_CONFIGS["random-12"]
    assert bt.task("random-6", dt=0.2).config["dt"] == 0.2 and bt.TASK_CONFIGS["random-6"]["dt"] == 0.1
    with pytest.raises(ValueError, match="random-6"):
        bt.task("random_6")
    # or from a yaml file, as BenchMARL's own tasks
    path = tmp_path / "mine.yaml"
    path.write_text("defaults:\n  - _self_\nscenario: random\nn_agents: 4\nformation: line\ndt: 0.2\nmax_cycles: 50\n")
    mine = bt.FormationBenchmarlTask.RANDOM_6.get_from_yaml(str(path))
    assert mine.config == {"scenario": "random", "n_agents": 4, "formation": "line", "dt": 0.2, "max_cycles": 50}
    env = mine.get_env_fun(num_envs=2, continuous_actions=True, seed=0, device="cpu")()
    assert env.n_agents == 4 and mine.max_steps(env) == 50 and mine.get_env_transforms(env) == []
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match="must hold a mapping of formation_v0 arguments; it holds list"):
        bt.FormationBenchmarlTask.RANDOM_6.get_from_yaml(str(path))
    # every config builds its env, batched over BenchMARL's num_envs, with both action kinds
    for name in names:
        task = bt.task(name)
        env = task.get_env_fun(num_envs=3, continuous_actions=name != "paper-C", seed=0, device="cpu")()
        assert isinstance(env, FormationTorchEnv) and env.batch_size == (3,)
        assert env.discrete == (name == "paper-C")
        assert task.max_steps(env) == 300 and task.group_map(env) == env.group_map
        assert list(task.state_spec(env).keys()) == ["state"]
        assert set(task.observation_spec(env)["vehicle"].keys()) == {"observation"}
        assert set(task.info_spec(env)["vehicle"].keys()) == {"info"}
        assert task.action_mask_spec(env) is None and not task.has_render(env)


def test_longest_episodes_fit_the_step_cap():
    # evaluation rollouts run max_steps = max_cycles steps; every T / dt of 2,000 episodes of
    # the random tasks (and the paper cases) is well under it, so the cap cuts no episode
    for name in bt.TASK_CONFIGS:
        kw = bt.env_kwargs(bt.TASK_CONFIGS[name])
        env = FormationTorchEnv(num_envs=1 if name.startswith("paper") else 2000, seed=0, **kw)
        assert env.envs.arrival_time.max() / kw["dt"] < 0.75 * kw["max_cycles"]


def test_log_info_scores_only_the_episodes_that_ended():
    env = FormationTorchEnv(num_envs=4, seed=0, **{**bt.env_kwargs(bt.TASK_CONFIGS["random-6"]), "dt": 0.5})
    td = env.rollout(60, break_when_any_done=False)
    logged = bt.FormationTaskClass.log_info(td)
    done = td["next", "done"].squeeze(-1)
    errors = td["next", "vehicle", "info", "formation_error"][..., 0][done]
    assert logged["collection/vehicle/episode/formation_error"] == pytest.approx(float(errors.mean()))
    assert bt.FormationTaskClass.log_info(td[:, :3]) == {}  # no episode ends in 3 steps


@pytest.mark.parametrize("algorithm", bt.ALGORITHMS)
def test_critics_read_what_they_should(algorithm, tmp_path):
    # MAPPO's and MASAC's centralised critics read the env's state(); IPPO's reads each
    # vehicle's own observation; every actor reads only its vehicle's observation
    exp = bt.experiment(algorithm, frames=200, out_dir=str(tmp_path), experiment_overrides=TINY)
    loss = exp.losses["vehicle"]
    critic = loss.critic_network if algorithm != "masac" else loss.qvalue_network
    expected = {"mappo": ["state"], "ippo": [("vehicle", "observation")], "masac": [("vehicle", "action"), "state"]}
    assert list(critic.in_keys) == expected[algorithm]
    assert list(exp.policy.in_keys) == [("vehicle", "observation")]
    if algorithm == "mappo":
        # BenchMARL's default critic values every vehicle alike; share_param_critic=False each on its own
        values = critic(exp.test_env.reset())["vehicle", "state_value"]
        assert torch.equal(values, values[:, :1].expand_as(values))
        own = bt.experiment(
            algorithm,
            frames=200,
            out_dir=str(tmp_path / "own"),
            experiment_overrides=TINY,
            algorithm_overrides={"share_param_critic": False},
        )
        values = own.losses["vehicle"].critic_network(own.test_env.reset())["vehicle", "state_value"]
        assert values.shape == (10, 6, 1) and not torch.equal(values, values[:, :1].expand_as(values))


def test_the_policy_adapter_acts_on_fleets_of_any_size(tmp_path):
    exp = bt.experiment("mappo", frames=200, out_dir=str(tmp_path), experiment_overrides=TINY)
    policy = bt.BenchMARLPolicy.from_experiment(exp)
    assert policy.n_agents == 6 and policy.shared and not policy.discrete
    kw = dict(n_neighbours=2, feasibility_features=True, dt=0.1)
    for n in (3, 6, 12):
        env = formation_v0.parallel_env(n_agents=n, formation="wedge", **kw)
        obs, _ = env.reset(seed=n)
        actions = policy.act(env, obs)
        assert list(actions) == env.agents and all(env.action_space(a).contains(actions[a]) for a in actions)
        # with shared parameters a vehicle's action is its own observation's: acting one vehicle
        # at a time (padded) gives the same actions
        for a in list(obs)[:4]:
            alone = policy.act(env, {a: obs[a]})
            assert np.allclose(alone[a], actions[a], atol=1e-6)
    # without shared parameters only the trained fleet size can be acted
    env = formation_v0.parallel_env(n_agents=12, formation="wedge", **kw)
    obs, _ = env.reset(seed=0)
    with pytest.raises(
        ValueError, match=r"one network per vehicle for 6 vehicles \(vehicle_0 .. vehicle_5\); the env has 12"
    ):
        bt.BenchMARLPolicy(exp.policy, n_agents=6, shared=False).act(env, obs)
    # a discrete policy is not scored on continuous actions (its 0/1/2 would be read as turn commands)
    with pytest.raises(ValueError, match="this policy gives discrete actions and the env takes continuous ones"):
        bt.BenchMARLPolicy(exp.policy, n_agents=6, discrete=True).act(env, obs)
    # too few vehicles for the observation layout: a clear error, not a shape error deep in torch
    small = formation_v0.parallel_env(n_agents=2, formation="line", **kw)
    with pytest.raises(ValueError, match="reads observations of 18 numbers; these have 14"):
        policy.act(small, small.reset(seed=0)[0])
    for bad, match in (
        (dict(n_agents=0), "n_agents must be an integer >= 1"),
        (dict(n_agents=2.7), "n_agents must be an integer >= 1"),
        (dict(n_agents=6, deterministic="yes"), "deterministic must be True or False"),
        (dict(n_agents=6, normalization=(np.zeros(18),)), r"normalization must be \(loc, scale\)"),
        (dict(n_agents=6, normalization=(np.zeros(18), np.zeros(18))), "scale > 0"),
    ):
        with pytest.raises(ValueError, match=match):
            bt.BenchMARLPolicy(exp.policy, **bad)
    with pytest.raises(ValueError, match="no observations"):
        policy.act(env, {})
    # deterministic by default: the same observations give the same actions
    assert all(np.array_equal(policy.act(env, obs)[a], policy.act(env, obs)[a]) for a in obs)
    # it scores like the baselines
    result = evaluate(policy, episodes=1, seed=0, **kw)
    assert result["policy"] == "benchmarl" and set(result["success_rates"]) == {"0.5", "0.25", "0.1"}


def test_a_policy_without_shared_parameters_maps_its_networks_by_vehicle_name(tmp_path):
    exp = bt.experiment(
        "mappo", frames=200, out_dir=str(tmp_path), experiment_overrides={**TINY, "share_policy_params": False}
    )
    policy = bt.BenchMARLPolicy.from_experiment(exp)
    assert not policy.shared
    kw = dict(n_neighbours=2, feasibility_features=True, dt=0.1)
    env = formation_v0.parallel_env(**kw)
    obs, _ = env.reset(seed=0)
    forward = policy.act(env, obs)
    backward = policy.act(env, dict(reversed(list(obs.items()))))
    assert all(np.array_equal(forward[a], backward[a]) for a in obs)
    renamed = {f"vehicle_{i + 1}": obs[f"vehicle_{i}"] for i in range(6)}
    with pytest.raises(ValueError, match="one network per vehicle for 6 vehicles"):
        policy.act(env, renamed)


def test_bad_arguments_are_refused(tmp_path):
    with pytest.raises(ValueError, match="algorithm must be one of"):
        bt.experiment("qmix", frames=200, out_dir=str(tmp_path))
    with pytest.raises(ValueError, match="frames must be an integer >= 1"):
        bt.experiment("mappo", frames=0, out_dir=str(tmp_path))
    with pytest.raises(ValueError, match="MappoConfig has no field 'clip'"):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), algorithm_overrides={"clip": 0.1})
    with pytest.raises(ValueError, match="ExperimentConfig has no field 'lr_typo'"):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), experiment_overrides={"lr_typo": 1.0})
    for seed in (1.7, "3", True, -1):
        with pytest.raises(ValueError, match="seed must be an integer >= 0"):
            bt.experiment("mappo", seed=seed, frames=200, out_dir=str(tmp_path))
    with pytest.raises(ValueError, match="ExperimentConfig has no field 'validate'"):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), experiment_overrides={"validate": 1})
    with pytest.raises(ValueError, match="as restore="):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), experiment_overrides={"restore_file": "/x.pt"})
    with pytest.raises(ValueError, match="experiment_overrides must be a dict"):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), experiment_overrides=[("lr", 1)])
    with pytest.raises(ValueError, match="algorithm must be one of"):
        bt.experiment(["mappo"], frames=200, out_dir=str(tmp_path))
    # a task config formation_v0 would not take is refused when the task is made
    for overrides, match in (
        (dict(bogus=3), r"unknown formation task config keys \['bogus'\]; allowed: \['action_type'"),
        (dict(dt=-1), "dt must be > 0"),
        (dict(action_type="bogus"), r"action_type must be one of \('continuous', 'discrete'\); got 'bogus'"),
        (dict(normalize_observations="False"), "normalize_observations must be True or False"),
    ):
        with pytest.raises(ValueError, match=match):
            bt.task("random-6", **overrides)
    with pytest.raises(ValueError, match="must be a mapping"):
        bt.FormationBenchmarlTask.RANDOM_6.get_task(config=[1, 2])
    # an action_type in the config must agree with BenchMARL's choice
    discrete = bt.task("random-6", action_type="discrete")
    with pytest.raises(ValueError, match="the task's action_type is 'discrete' but BenchMARL asks for continuous"):
        discrete.get_env_fun(num_envs=1, continuous_actions=True, seed=0, device="cpu")
    assert discrete.get_env_fun(num_envs=1, continuous_actions=False, seed=0, device="cpu")().discrete
    with pytest.raises(ValueError, match="checkpoint file"):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), restore=str(tmp_path / "missing.pt"))
    with pytest.raises(ValueError, match="README.md' is not a checkpoint torch can read"):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), restore=str(ROOT / "README.md"))
    torch.save({"weights": torch.zeros(2)}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="is a torch file but not a BenchMARL experiment's checkpoint"):
        bt.experiment("mappo", frames=200, out_dir=str(tmp_path), restore=str(tmp_path / "other.pt"))
    task = bt.task("random-6", max_cycles=None)
    env = task.get_env_fun(num_envs=1, continuous_actions=True, seed=0, device="cpu")()
    with pytest.raises(ValueError, match="needs max_cycles"):
        task.max_steps(env)


@pytest.mark.parametrize("algorithm", bt.ALGORITHMS)
def test_train_benchmarl_end_to_end(algorithm, tmp_path):
    # trains on a tiny budget, checkpoints, scores with evaluate; the checkpoint restores the policy
    args = [
        sys.executable,
        str(ROOT / "examples" / "train_benchmarl.py"),
        "--algorithm",
        algorithm,
        "--task",
        "random-6",
        "--seed",
        "0",
        "--frames",
        "400",
        "--frames-per-batch",
        "200",
        "--n-envs",
        "2",
        "--minibatch-iters",
        "1",
        "--optimizer-steps",
        "2",
        "--episodes",
        "2",
    ]
    proc = subprocess.run(
        args + ["--out-dir", str(tmp_path / "train")], capture_output=True, text=True, cwd=ROOT, timeout=900
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    trained = [line for line in proc.stdout.splitlines() if line.startswith("trained ")]
    assert trained and trained[0].startswith("trained 400 frames; checkpoint ")
    checkpoint = trained[0].split("checkpoint ")[1]
    result = json.loads(proc.stdout[proc.stdout.index("{") :])
    assert result["policy"] == algorithm and result["episodes"] == 2
    assert result["formation_error"] > 0 and set(result["success_rates"]) == {"0.5", "0.25", "0.1"}
    saved = json.loads(next((tmp_path / "train").glob("*/evaluation.json")).read_text())
    assert saved["formation_error"] == result["formation_error"]
    # another seed: only the checkpoint's weights can give the same scores
    restored = subprocess.run(
        [a if a != "0" else "5" for a in args] + ["--out-dir", str(tmp_path / "restored"), "--restore", checkpoint],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert restored.returncode == 0, restored.stderr[-3000:]
    assert "trained " not in restored.stdout
    again = json.loads(restored.stdout[restored.stdout.index("{") :])
    assert again["formation_error"] == result["formation_error"]  # the same policy, the same episodes
    assert result["arrival_time"] == "min" and set(result["safe_success_rates"]) == {"0.5", "0.25", "0.1"}
    if algorithm == "ippo":  # scored at the separated arrival time instead: the episodes' T are others
        separated = subprocess.run(
            [a if a != "0" else "5" for a in args]
            + ["--out-dir", str(tmp_path / "separated"), "--restore", checkpoint, "--arrival-time", "separated"],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=900,
        )
        assert separated.returncode == 0, separated.stderr[-3000:]
        later = json.loads(separated.stdout[separated.stdout.index("{") :])
        assert later["arrival_time"] == "separated" and later["formation_error"] != result["formation_error"]
    if algorithm == "masac":
        # a checkpoint of another algorithm: one line that says so, not BenchMARL's internals
        wrong = subprocess.run(
            [a if a != "masac" else "mappo" for a in args]
            + ["--out-dir", str(tmp_path / "w"), "--restore", checkpoint],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=900,
        )
        lines = [line for line in wrong.stderr.splitlines() if line.strip() and "Warning" not in line]
        assert wrong.returncode == 1 and "Traceback" not in wrong.stderr, wrong.stderr[-3000:]
        assert "is not a checkpoint of mappo on random-6" in lines[-1] and "(its folder says masac)" in lines[-1]


def test_the_readme_benchmarl_example_runs_as_written(tmp_path, monkeypatch):
    import re

    page = (ROOT / "docs" / "benchmarl.md").read_text()  # the README links it
    blocks = [b for b in re.findall(r"```python\n(.*?)```", page, re.S) if "benchmarl" in b]
    assert len(blocks) == 1
    monkeypatch.chdir(tmp_path)  # BenchMARL writes its experiment folder here
    env: dict = {}
    exec(blocks[0].replace("print(", "_ = ("), env)  # noqa: S102 - our own README
    assert env["experiment"].total_frames == 6000
    assert env["result"]["episodes"] == 5 and env["result"]["formation_error"] > 0
    assert set(env["result"]["success_rates"]) == {"0.5", "0.25", "0.1"}


def test_the_rl_protocol_gains_benchmarl_rows_and_merges_runs(tmp_path):
    script = str(ROOT / "benchmarks" / "rl_benchmark.py")
    proc = subprocess.run(
        [
            sys.executable,
            script,
            "--timesteps",
            "2400",
            "--seeds",
            "0",
            "--variants",
            "--algorithms",
            "ippo",
            "--episodes",
            "1",
            "--out-dir",
            str(tmp_path / "bm"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    results = json.loads((tmp_path / "bm" / "results.json").read_text())
    assert list(results["results"]) == ["random", "shortest", "oracle", "IPPO shaped+feat (2k)"]
    curve = results["curves"]["IPPO"][0]
    assert curve[0][0] == 4096 * 6 and len(curve) == 2  # one batch of the protocol's 4096 frames, then the end
    assert (tmp_path / "bm" / "learning_curves.png").exists()
    # a later run takes the learned rows of earlier ones into its table
    merged = subprocess.run(
        [
            sys.executable,
            script,
            "--baselines-only",
            "--episodes",
            "1",
            "--include",
            str(tmp_path / "bm" / "results.json"),
            "--out-dir",
            str(tmp_path / "merged"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert merged.returncode == 0, merged.stderr[-2000:]
    table = (tmp_path / "merged" / "table.md").read_text()
    assert "| IPPO shaped+feat (2k) |" in table and "**arrival_spread**" in table
    again = json.loads((tmp_path / "merged" / "results.json").read_text())
    assert again["results"]["IPPO shaped+feat (2k)"] == results["results"]["IPPO shaped+feat (2k)"]
    bad = subprocess.run(
        [
            sys.executable,
            script,
            "--baselines-only",
            "--episodes",
            "2",
            "--include",
            str(tmp_path / "bm" / "results.json"),
            "--out-dir",
            str(tmp_path / "bad"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert bad.returncode != 0 and "scored 1 episodes per suite, this run 2" in bad.stderr


@pytest.mark.parametrize("normalize", [True, False])
def test_the_adapter_acts_as_the_policy_does_inside_benchmarl(normalize, tmp_path):
    # BenchMARL's policy on its own (transformed) evaluation env, and the adapter on the raw
    # observations of the same env, choose the same actions: the adapter normalises as the task does
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    exp = bt.experiment(
        "mappo",
        frames=200,
        out_dir=str(tmp_path),
        experiment_overrides=TINY,
        task_overrides={"normalize_observations": normalize},
    )
    policy = bt.BenchMARLPolicy.from_experiment(exp)
    assert (policy.normalization is not None) == normalize
    td = exp.test_env.reset()
    raw = exp.test_env.base_env.envs.task.observe()  # (E, N, D) before any transform
    seen = td["vehicle", "observation"].numpy()
    state = exp.test_env.base_env.envs.state()
    if normalize:  # the observations and the state the critics read
        (loc, scale), (state_loc, state_scale) = bt.observation_statistics(**bt.env_kwargs(exp.task.config))
        assert np.allclose(seen, (raw - loc) / scale, atol=1e-5) and not np.allclose(seen, raw)
        assert np.allclose(td["state"].numpy(), (state - state_loc) / state_scale, atol=1e-5)
        assert np.all(scale > 0) and np.all(state_scale > 0)
    else:
        assert np.array_equal(seen, raw) and np.array_equal(td["state"].numpy(), state)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        inside = exp.policy(td.clone())["vehicle", "action"].numpy()
    for e in range(raw.shape[0]):
        obs = {f"vehicle_{i}": raw[e, i] for i in range(raw.shape[1])}
        acted = policy.act(None, obs)
        assert np.allclose(np.stack([acted[a] for a in obs]), inside[e], atol=1e-5)


def test_observation_statistics_are_fixed_by_the_task():
    kw = bt.env_kwargs(bt.TASK_CONFIGS["random-6"])
    (loc, scale), (state_loc, state_scale) = bt.observation_statistics(**kw)
    again = bt.observation_statistics(**{**kw, "action_type": "discrete"})  # the same observations
    env = formation_v0.parallel_env(**kw)
    assert loc.shape == scale.shape == env.observation_space("vehicle_0").shape
    assert state_loc.shape == state_scale.shape == env.state_space.shape
    assert all(np.array_equal(a, b) for a, b in zip((loc, scale, state_loc, state_scale), (*again[0], *again[1])))
    bt._STATS.clear()
    fresh = bt.observation_statistics(**kw)  # recomputed from the seeded rollout: the same
    assert np.array_equal(loc, fresh[0][0]) and np.array_equal(state_scale, fresh[1][1])
    loc[:] = 0  # a copy: the cache is not changed
    assert not np.array_equal(bt.observation_statistics(**kw)[0][0], loc)
