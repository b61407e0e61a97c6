"""Behaviour cloning of the oracle into an SB3 PPO policy, its policy file and ``evaluate --policy FILE``."""

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3", reason="the rl extra is not installed: pip install '.[rl]'")
pytest.importorskip("minari", reason="the offline extra is not installed: pip install '.[offline]'")

import torch  # noqa: E402

from dubins_env.baselines.demonstrations import record, write_minari  # noqa: E402
from dubins_env.baselines.evaluation import evaluate  # noqa: E402
from dubins_env.baselines.suites import suite_kwargs  # noqa: E402
from dubins_env.cli import main  # noqa: E402
from dubins_env.integrations.imitation import actor_mean, clone_dataset, saturated_loss  # noqa: E402
from dubins_env.integrations.sb3 import load_policy, save_policy  # noqa: E402

KWARGS = dict(suite_kwargs("random-3"), feasibility_features=True, reward="shaped")


def test_the_saturated_loss_charges_a_full_turn_only_for_falling_short():
    target = torch.tensor([1.0, -1.0, 0.3, 1.0, -1.0])
    assert float(saturated_loss(torch.tensor([1.7, -3.0, 0.3, 1.0, -1.0]), target)) == 0.0
    # short of a full turn, or off an unsaturated label: the squared error
    assert float(saturated_loss(torch.tensor([0.5, -1.0, 0.3, 1.0, -1.0]), target)) == pytest.approx(0.25 / 5)
    assert float(saturated_loss(torch.tensor([1.0, -0.5, 0.8, 1.0, -1.0]), target)) == pytest.approx(0.5 / 5)


@pytest.fixture(scope="module")
def cloned(tmp_path_factory):
    out = tmp_path_factory.mktemp("demos")
    write_minari(record("oracle", episodes=6, seed=0, **KWARGS), str(out), "dubins_env/bc-test-v0", KWARGS)
    policy, history = clone_dataset(str(out), "dubins_env/bc-test-v0", seed=0, epochs=40, batch_size=256, lr=3e-3)
    return policy, history


def test_cloning_fits_the_demonstrations(cloned):
    policy, history = cloned
    assert [row["epoch"] for row in history] == list(range(1, 41))
    assert history[-1]["train_loss"] < 0.2 * history[0]["train_loss"]
    # the cloned policy acts on the env it observes with and moves the vehicles towards their slots:
    # better than a policy that turns at random
    assert policy.env_kwargs == KWARGS
    cloned = evaluate(policy, episodes=3, seed=0, **KWARGS)
    random = evaluate("random", episodes=3, seed=0, **KWARGS)
    assert cloned["formation_error"] < 0.5 * random["formation_error"]


def test_a_policy_file_keeps_the_actor_its_normalisation_and_arguments(cloned, tmp_path):
    policy, _ = cloned
    path = save_policy(str(tmp_path / "bc"), policy.model, policy.normalizer, KWARGS, {"seed": 0, "name": "bc"})
    assert path.endswith("bc.zip")
    # no pickle of the training run's arrays (numpy 2's do not load under numpy 1): load_policy makes
    # the spaces from the recorded env arguments
    import zipfile

    from dubins_env.integrations.sb3 import RUNTIME_STATE

    stored = json.loads(zipfile.ZipFile(path).read("data"))
    assert not set(RUNTIME_STATE) & set(stored) and stored["dubins_env"]["env_kwargs"] == KWARGS
    loaded = load_policy(path)
    assert loaded.env_kwargs == KWARGS and loaded.about == {"seed": 0, "name": "bc"} and loaded.name == "bc"
    obs = np.random.default_rng(0).normal(size=(50, 18)).astype(np.float32)
    with torch.no_grad():
        a = actor_mean(policy.model, torch.as_tensor(policy.normalizer.normalize_obs(obs)))
        b = actor_mean(loaded.model, torch.as_tensor(loaded.normalizer.normalize_obs(obs)))
    np.testing.assert_array_equal(a.numpy(), b.numpy())
    assert (
        evaluate(loaded, episodes=2, seed=3, **KWARGS)["per_episode"]
        == evaluate(policy, episodes=2, seed=3, **KWARGS)["per_episode"]
    )


def test_evaluate_scores_a_policy_file_with_its_own_observations(cloned, tmp_path, capsys):
    policy, _ = cloned
    path = save_policy(str(tmp_path / "bc.zip"), policy.model, policy.normalizer, KWARGS, {"name": "bc"})
    argv = ["evaluate", "--policy", path, "--scenario", "random-3", "--episodes", "2", "--json"]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    want = evaluate(policy, episodes=2, seed=0, **KWARGS)
    assert result["policy"] == "bc" and result["dt"] == 0.1
    assert result["formation_error"] == pytest.approx(want["formation_error"], rel=1e-12)
    assert set(result["safe_success_rates"]) == {"0.5", "0.25", "0.1"}
    # a missing file, a file that is not a policy: one line, exit 2
    assert main(["evaluate", "--policy", str(tmp_path / "none.zip")]) == 2
    assert "no policy file" in capsys.readouterr().err
    (tmp_path / "junk.zip").write_bytes(b"not a zip")
    assert main(["evaluate", "--policy", str(tmp_path / "junk.zip")]) == 2
    assert "is not a policy saved by" in capsys.readouterr().err
    assert main(["evaluate", "--policy", "orcale"]) == 2
    assert "a baseline (oracle, shortest, random) or a policy file" in capsys.readouterr().err


def test_dagger_adds_the_teachers_labels_of_the_states_the_policy_visits():
    from dubins_env.baselines.teacher import OracleTeacher
    from dubins_env.integrations.imitation import dagger, make_ppo, visited_states
    from dubins_env.integrations.sb3 import ObservationNorm, SB3Policy

    teacher = OracleTeacher(deconflict=False)
    # flown by the teacher itself, the labels are the commands it flew, and it meets the formation
    obs, labels, finals = visited_states(teacher, OracleTeacher(deconflict=False), KWARGS, episodes=1, seed=3)
    assert obs.shape == (len(labels), 18) and labels.shape == (len(labels), 1)
    assert finals[0]["success"] and teacher.labels == len(labels)
    model, _ = make_ppo(KWARGS, num_envs=1)
    policy = SB3Policy(model, normalizer=ObservationNorm(obs.mean(axis=0), obs.var(axis=0)))
    before = [p.detach().clone() for p in policy.model.policy.action_net.parameters()]
    start_obs, start_act = obs[:10], labels[:10]
    rows = dagger(policy, start_obs, start_act, KWARGS, rounds=1, episodes=1, epochs=2, seed=0, teacher=teacher)
    assert [r["round"] for r in rows] == [1] and rows[0]["pairs"] == 10 + rows[0]["labels"]
    assert rows[0]["labels"] > 0 and rows[0]["labels"] % 3 == 0  # three vehicles, every step of the episode
    after = list(policy.model.policy.action_net.parameters())
    assert any(not torch.equal(a, b) for a, b in zip(before, after))  # and the policy was trained on them


def test_fine_tuning_trains_the_critic_alone_first_then_the_actor(cloned):
    from dubins_env.integrations.imitation import fine_tune

    policy, _ = cloned
    cloned_actor = [p.detach().clone() for p in policy.model.policy.action_net.parameters()]
    small = dict(n_steps=16, batch_size=32, n_epochs=2)
    kept = fine_tune(policy, KWARGS, timesteps=2 * 96, num_envs=2, critic_warmup=5, **small)
    assert all(torch.equal(a, b) for a, b in zip(cloned_actor, kept.model.policy.action_net.parameters()))
    assert not all(
        torch.equal(a, b)
        for a, b in zip(policy.model.policy.value_net.parameters(), kept.model.policy.value_net.parameters())
    )
    tuned = fine_tune(policy, KWARGS, timesteps=3 * 96, num_envs=2, critic_warmup=1, **small)
    assert not all(torch.equal(a, b) for a, b in zip(cloned_actor, tuned.model.policy.action_net.parameters()))
    # the cloned policy itself is left as it was, and the tuned one acts with its normalisation and arguments
    assert all(torch.equal(a, b) for a, b in zip(cloned_actor, policy.model.policy.action_net.parameters()))
    assert tuned.name == "bc+ppo" and tuned.normalizer is policy.normalizer and tuned.env_kwargs == KWARGS
    assert np.isfinite(evaluate(tuned, episodes=1, seed=0, **KWARGS)["formation_error"])
