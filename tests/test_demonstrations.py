"""Demonstrations: oracle rollouts written as a Minari dataset, read back, and flown again."""

import numpy as np
import pytest

from dubins_env.baselines.demonstrations import env_kwargs_of, load_minari, record, replay, write_minari
from dubins_env.baselines.suites import suite_kwargs
from dubins_env.cli import main

pytest.importorskip("minari", reason="the offline extra is not installed: pip install '.[offline]'")

KWARGS = dict(suite_kwargs("random-3"), arrival_time="separated", feasibility_features=True, reward="shaped")


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    episodes = record("oracle", episodes=2, seed=7, **KWARGS)
    out = tmp_path_factory.mktemp("demos")
    write_minari(episodes, str(out), "dubins_env/test-oracle-v0", KWARGS)
    return episodes, out


def test_every_vehicle_is_an_episode_with_the_env_spaces(written):
    episodes, _ = written
    assert [(ep["seed"], ep["vehicle"]) for ep in episodes] == [(7, 0), (7, 1), (7, 2), (8, 0), (8, 1), (8, 2)]
    for ep in episodes:
        steps = len(ep["actions"])
        assert ep["observations"].shape == (steps + 1, 18) and ep["actions"].shape == (steps, 1)
        assert ep["rewards"].shape == ep["terminations"].shape == ep["truncations"].shape == (steps,)
        # the episode ends at T, where every vehicle terminates at once
        assert ep["terminations"][-1] and not ep["terminations"][:-1].any() and not ep["truncations"].any()
        assert len(ep["infos"]["time"]) == steps + 1 and ep["infos"]["episode_end"][-1]
        assert np.all(np.abs(ep["actions"]) <= 1.0)
    # the oracle meets the formation in both episodes
    assert all(ep["infos"]["success"][-1] for ep in episodes)


def test_the_dataset_round_trips(written):
    episodes, out = written
    dataset = load_minari(str(out), "dubins_env/test-oracle-v0")
    assert dataset.total_episodes == 6 and dataset.total_steps == sum(len(ep["actions"]) for ep in episodes)
    assert env_kwargs_of(dataset) == KWARGS
    metadata = list(dataset.storage.get_episode_metadata(range(6)))
    for ep, meta, stored in zip(episodes, metadata, dataset.iterate_episodes()):
        assert meta["seed"] == ep["seed"] and meta["options"]["vehicle"] == ep["vehicle"]
        np.testing.assert_array_equal(stored.observations, ep["observations"])
        np.testing.assert_array_equal(stored.actions, ep["actions"])
        np.testing.assert_array_equal(stored.rewards, ep["rewards"])
        np.testing.assert_array_equal(stored.terminations, ep["terminations"])
        np.testing.assert_array_equal(stored.infos["position_errors"], ep["infos"]["position_errors"])
    assert dataset.observation_space.shape == (18,) and dataset.action_space.shape == (1,)


def test_replaying_the_actions_reproduces_the_observations(written):
    _, out = written
    dataset = load_minari(str(out), "dubins_env/test-oracle-v0")
    metadata = list(dataset.storage.get_episode_metadata(range(dataset.total_episodes)))
    stored = list(dataset.iterate_episodes())
    for seed in (7, 8):
        mine = [k for k, meta in enumerate(metadata) if meta["seed"] == seed]
        actions = {int(metadata[k]["options"]["vehicle"]): stored[k].actions for k in mine}
        flown = replay(env_kwargs_of(dataset), seed, actions)
        for k in mine:
            np.testing.assert_array_equal(flown[int(metadata[k]["options"]["vehicle"])], stored[k].observations)
        # and other actions give other observations: the replay flies what it is given
        actions[0] = -actions[0]
        assert not np.array_equal(replay(env_kwargs_of(dataset), seed, actions)[0], stored[mine[0]].observations)


def test_the_command_writes_a_dataset_with_progress_and_keeps_an_existing_one(tmp_path, capsys):
    argv = ["demonstrations", "--scenario", "random-3", "--episodes", "2", "--out", str(tmp_path)]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "2/2 episodes" in err and "6 vehicle episodes (2 fleet episodes)" in out
    dataset = load_minari(str(tmp_path), "dubins_env/random-3-oracle-v0")
    assert env_kwargs_of(dataset)["arrival_time"] == "separated" and dataset.total_episodes == 6
    before = (tmp_path / "dubins_env" / "random-3-oracle-v0").stat().st_mtime_ns
    assert main(argv) == 2
    assert "exists" in capsys.readouterr().err
    assert (tmp_path / "dubins_env" / "random-3-oracle-v0").stat().st_mtime_ns == before
    # bad arguments are refused before anything flies or is written
    assert main(["demonstrations", "--scenario", "random-6", "--n-agents", "3", "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()
