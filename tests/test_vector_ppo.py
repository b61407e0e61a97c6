"""PPO on the batched core (:mod:`dubins_env.integrations.vector_ppo`): SB3's statistics and
advantages, a policy file, determinism per seed, learning, and clear errors."""

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="the rl extra is not installed: pip install '.[rl]'")

import torch  # noqa: E402
from stable_baselines3.common.buffers import RolloutBuffer  # noqa: E402
from stable_baselines3.common.running_mean_std import RunningMeanStd  # noqa: E402

from dubins_env.baselines.evaluation import evaluate  # noqa: E402
from dubins_env.baselines.suites import suite_kwargs  # noqa: E402
from dubins_env.integrations import vector_ppo  # noqa: E402
from dubins_env.integrations.sb3 import load_policy, save_policy  # noqa: E402

KWARGS = dict(suite_kwargs("random-3"), feasibility_features=True, reward="shaped", shaping_gamma=0.995)


def test_the_running_statistics_are_sb3s():
    rng = np.random.default_rng(0)
    ours, theirs = vector_ppo.RunningNorm(4), RunningMeanStd(shape=(4,))
    for n in (1, 7, 300, 2):
        batch = rng.normal(3.0, 2.0, (n, 4))
        ours.update(batch)
        theirs.update(batch)
    np.testing.assert_allclose(ours.mean, theirs.mean, rtol=1e-12)
    np.testing.assert_allclose(ours.var, theirs.var, rtol=1e-12)
    frozen = ours.frozen()
    ours.update(rng.normal(size=(5, 4)))
    assert not np.allclose(frozen.mean, ours.mean)  # a frozen copy keeps the statistics of its moment


def test_the_advantages_are_sb3s_across_episode_starts():
    import gymnasium as gym

    rng = np.random.default_rng(1)
    steps, envs, gamma, lam = 9, 5, 0.99, 0.9
    rewards = rng.normal(size=(steps, envs)).astype(np.float32)
    values = rng.normal(size=(steps, envs)).astype(np.float32)
    starts = (rng.random((steps, envs)) < 0.3).astype(np.float32)
    last_values = rng.normal(size=envs).astype(np.float32)
    last_dones = (rng.random(envs) < 0.5).astype(np.float32)
    buffer = RolloutBuffer(
        steps, gym.spaces.Box(-1, 1, (2,)), gym.spaces.Box(-1, 1, (1,)), gamma=gamma, gae_lambda=lam, n_envs=envs
    )
    buffer.rewards, buffer.values, buffer.episode_starts = rewards.copy(), values.copy(), starts.copy()
    buffer.compute_returns_and_advantage(torch.as_tensor(last_values), last_dones)
    ours = vector_ppo._gae(
        torch.as_tensor(rewards),
        torch.as_tensor(values),
        torch.as_tensor(starts),
        torch.as_tensor(last_values),
        torch.as_tensor(last_dones),
        gamma,
        lam,
    )
    np.testing.assert_allclose(ours.numpy(), buffer.advantages, rtol=1e-5, atol=1e-6)


def _weights(policy):
    return torch.cat([p.detach().flatten() for p in policy.model.policy.parameters()])


def test_training_is_deterministic_per_seed_and_saves_a_policy_file(tmp_path):
    # max_cycles 40: episodes end by their time limit inside each rollout (the bootstrap path)
    kwargs = dict(KWARGS, max_cycles=40)
    a = vector_ppo.train(kwargs, 3_000, num_envs=4, n_steps=64, batch_size=256, n_epochs=2, seed=3)
    b = vector_ppo.train(kwargs, 3_000, num_envs=4, n_steps=64, batch_size=256, n_epochs=2, seed=3)
    c = vector_ppo.train(kwargs, 3_000, num_envs=4, n_steps=64, batch_size=256, n_epochs=2, seed=4)
    assert a.model.num_timesteps == 3 * 4 * 64 * 4  # whole rollouts: 4 of 768 vehicle-steps
    assert torch.equal(_weights(a), _weights(b)) and np.array_equal(a.normalizer.mean, b.normalizer.mean)
    assert not torch.equal(_weights(a), _weights(c))
    path = save_policy(str(tmp_path / "vector.zip"), a.model, a.normalizer, kwargs)
    loaded = load_policy(path)
    assert torch.equal(_weights(loaded), _weights(a))
    np.testing.assert_array_equal(loaded.normalizer.var, a.normalizer.var)
    assert evaluate(loaded, episodes=1, seed=0, **kwargs)["episodes"] == 1


def test_it_learns_the_formation():
    """60k vehicle-steps on random-3 take the formation error well below the untrained policy's
    (a sign error in the surrogate or the advantages would not)."""
    torch.set_num_threads(1)
    first = vector_ppo.train(KWARGS, 1, num_envs=8, n_steps=128, seed=0)
    calls = []
    trained = vector_ppo.train(
        KWARGS,
        60_000,
        num_envs=8,
        n_steps=128,
        seed=0,
        on_rollout=lambda steps, policy, returns: calls.append((steps, len(returns))),
    )
    assert [steps for steps, _ in calls] == [3072 * k for k in range(1, 21)]  # one call after every update
    # the returns come an env's 3 vehicles at a time; random-3 episodes last under 300 steps of
    # 0.1 (about 86), so each of the 8 envs finished at least 8 in the 2,560 steps
    assert all(n % 3 == 0 for _, n in calls) and sum(n for _, n in calls) >= 8 * 8 * 3
    before = evaluate(first, episodes=10, seed=10_000, **KWARGS)["formation_error"]
    after = evaluate(trained, episodes=10, seed=10_000, **KWARGS)["formation_error"]
    assert after < 0.5 * before, (before, after)


@pytest.mark.parametrize(
    "argument, message",
    [
        (dict(batch_size=10_000), "larger than a rollout"),
        (dict(n_epochs=0), "n_epochs"),
        (dict(num_envs=0), "num_envs"),
        (dict(action_type="discrete"), "continuous turn commands"),
        (dict(gamma=1.5), "gamma must be in"),
        (dict(learning_rate=0.0), "learning_rate"),
        (dict(ent_coef=float("nan")), "ent_coef"),
    ],
)
def test_bad_settings_are_refused(argument, message):
    env_kwargs = dict(KWARGS, **{k: v for k, v in argument.items() if k == "action_type"})
    settings = {k: v for k, v in argument.items() if k != "action_type"}
    with pytest.raises(ValueError, match=message):
        vector_ppo.train(env_kwargs, 100, **dict(dict(num_envs=2, n_steps=16, batch_size=64), **settings))


def test_the_example_trains_saves_and_scores(tmp_path, monkeypatch, capsys):
    import json
    import pathlib
    import runpy
    import sys

    script = pathlib.Path(__file__).resolve().parents[1] / "examples" / "train_vector_ppo.py"
    threads = torch.get_num_threads()  # the script sets torch's threads to 1
    monkeypatch.chdir(tmp_path)  # from any folder: it writes under that folder's out/
    monkeypatch.setattr(sys, "argv", [str(script), "--timesteps", "1000", "--episodes", "1", "--seed", "2"])
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        torch.set_num_threads(threads)
    captured = capsys.readouterr()
    result = json.loads(captured.out.strip().splitlines()[-1])
    assert result["episodes"] == 1 and result["policy_file"] == "out/vector_ppo/policy.zip"
    assert "steps 24,576 / 1,000: " in captured.err  # one rollout of 64 envs x 64 steps x 6 vehicles
    policy = load_policy(str(tmp_path / "out" / "vector_ppo" / "policy.zip"))
    assert policy.about["seed"] == 2 and policy.about["settings"]["n_epochs"] == vector_ppo.RECOMMENDED["n_epochs"]
    assert policy.env_kwargs["feasibility_features"] is True and policy.env_kwargs["reward"] == "shaped"
    curve = (tmp_path / "out" / "vector_ppo" / "learning_curve.csv").read_text().splitlines()
    assert curve[0] == "timesteps,episode_return"


def test_a_started_policy_trains_on_with_its_statistics_and_a_penalty_schedule(tmp_path):
    kwargs = dict(KWARGS, max_cycles=40)
    first = vector_ppo.train(kwargs, 500, num_envs=4, n_steps=32, batch_size=128, n_epochs=1, seed=0)
    path = save_policy(str(tmp_path / "first.zip"), first.model, first.normalizer, kwargs)
    shares = []

    def penalty(share):
        shares.append(share)
        return 3.0 * share

    start = load_policy(path)
    again = vector_ppo.train(
        kwargs,
        1000,
        num_envs=4,
        n_steps=32,
        batch_size=128,
        n_epochs=1,
        seed=0,
        start=start,
        collision_penalty=penalty,
    )
    assert torch.equal(_weights(start), _weights(first))  # the policy given is left as it was
    assert shares == [0.0, 384 / 1000, 768 / 1000]  # before each of the three rollouts
    np.testing.assert_array_equal(again.normalizer.mean, first.normalizer.mean)  # kept, not relearnt
    assert not torch.equal(_weights(again), _weights(first))
    with pytest.raises(ValueError, match="collision_penalty"):
        vector_ppo.train(kwargs, 100, num_envs=2, n_steps=16, batch_size=64, collision_penalty=lambda share: -1.0)
    with pytest.raises(ValueError, match="the same observations"):
        vector_ppo.train(dict(kwargs, feasibility_features=False), 100, start=load_policy(path))


def test_the_nearness_charges_observed_neighbours_between_contact_and_the_radius():
    from dubins_env.task.config import TaskConfig

    config = TaskConfig(**dict(KWARGS, collision_radius=0.25))  # contact at 0.5
    nearness = vector_ppo._nearness(config, 1.0)
    raw = np.zeros((1, 3, config.obs_dim), dtype=np.float32)
    at = config.layout.neighbours
    # vehicle 0: neighbours at 0.4 (inside contact: 1) and 0.75 (half way: 0.5); vehicle 1: at
    # 0.6 (0.8) and 3.0 (0); vehicle 2: both at 1.0 and beyond (0)
    raw[0, 0, at] = [0.4, 0.0, 0, 1, 0.0, -0.75, 0, 1]
    raw[0, 1, at] = [0.36, 0.48, 0, 1, 3.0, 0.0, 0, 1]
    raw[0, 2, at] = [1.0, 0.0, 0, 1, 0.0, 5.0, 0, 1]
    np.testing.assert_allclose(nearness(raw), [[1.5, 0.8, 0.0]], atol=1e-6)


def test_a_proximity_penalty_lowers_the_training_returns_only_where_vehicles_came_near():
    settings = dict(num_envs=4, n_steps=48, batch_size=128, n_epochs=1, seed=3)
    kwargs = dict(KWARGS, max_cycles=40)  # the random-3 starts are 1 apart: some begin within 2 of another
    plain, charged = [], []
    vector_ppo.train(kwargs, 100, on_rollout=lambda s, p, returns: plain.extend(returns), **settings)
    vector_ppo.train(
        kwargs,
        100,
        proximity_penalty=2.0,
        proximity_radius=2.0,
        on_rollout=lambda s, p, returns: charged.extend(returns),
        **settings,
    )
    # the first rollout flies the same actions (the same seed, the same network before any update)
    plain, charged = np.array(plain), np.array(charged)
    assert len(plain) == len(charged) > 0
    assert np.all(charged <= plain + 1e-6) and np.any(charged < plain - 1e-3)
    with pytest.raises(ValueError, match="beyond the contact distance"):
        vector_ppo.train(kwargs, 100, proximity_penalty=1.0, proximity_radius=0.5, **settings)
    with pytest.raises(ValueError, match="needs neighbours"):
        vector_ppo.train(dict(kwargs, n_neighbours=0), 100, proximity_penalty=1.0, **settings)
    with pytest.raises(ValueError, match="proximity_penalty"):
        vector_ppo.train(kwargs, 100, proximity_penalty=-1.0, **settings)


def test_a_safety_filter_flies_inside_the_env_and_its_overrides_cost():
    import io

    from dubins_env.baselines.safety import SafetyFilter

    settings = dict(num_envs=4, n_steps=48, batch_size=128, n_epochs=1, seed=3)
    kwargs = dict(KWARGS, max_cycles=40)
    plain, charged, log = [], [], io.StringIO()
    vector_ppo.train(kwargs, 100, on_rollout=lambda s, p, returns: plain.extend(returns), **settings)
    everywhere = SafetyFilter(clearance=100.0)  # every vehicle is near: each command it can better, it overrides
    vector_ppo.train(
        kwargs,
        100,
        safety_filter=everywhere,
        intervention_penalty=0.5,
        on_rollout=lambda s, p, returns: charged.extend(returns),
        progress=log,
        **settings,
    )
    share = float(log.getvalue().split("the filter overrode ")[1].split("%")[0])
    assert share > 50.0
    # other commands were flown, and each override cost 0.5: the returns fall by far more than
    # any change of the formation error could explain
    assert np.mean(charged) < np.mean(plain) - 5.0
    with pytest.raises(ValueError, match="give a safety_filter"):
        vector_ppo.train(kwargs, 100, intervention_penalty=1.0, **settings)
    with pytest.raises(ValueError, match="safety_filter must be a SafetyFilter"):
        vector_ppo.train(kwargs, 100, safety_filter="on", **settings)


def test_a_policy_observing_its_neighbours_intent_is_scored_with_it(tmp_path, capsys):
    from dubins_env.cli import main
    from dubins_env.integrations.sb3 import observed_with

    kwargs = dict(KWARGS, max_cycles=40, neighbour_intent=True)
    trained = vector_ppo.train(kwargs, 500, num_envs=4, n_steps=32, batch_size=128, n_epochs=1, seed=0)
    assert trained.model.observation_space.shape == (7 + 4 * 2 + 3 + 2 * 2,)
    path = save_policy(str(tmp_path / "intent.zip"), trained.model, trained.normalizer, kwargs)
    assert observed_with(load_policy(path))["neighbour_intent"] is True  # the file keeps what it observes
    assert main(["evaluate", "--policy", path, "--scenario", "random-3", "--episodes", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["episodes"] == 1  # without it the observations would not fit
