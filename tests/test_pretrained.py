"""The shipped policies: each loads with the rl extra alone, says how it was made, and is scored by the CLI."""

import json
import pathlib

import pytest

pytest.importorskip("stable_baselines3", reason="the rl extra is not installed: pip install '.[rl]'")

from dubins_env.cli import main  # noqa: E402
from dubins_env.integrations.sb3 import load_policy  # noqa: E402

PRETRAINED = pathlib.Path(__file__).resolve().parents[1] / "examples" / "pretrained"
FILES = sorted(PRETRAINED.glob("*.zip"))


def test_there_is_a_policy_of_each_family_and_the_readme_names_each():
    names = {load_policy(str(f)).about["name"] for f in FILES}
    # imitation, imitation + PPO, from scratch (the protocol's SB3 route and the vector route)
    assert {"bc", "dagger", "bc+ppo", "ppo-shaped+feat", "vector-ppo"} <= names
    text = (PRETRAINED / "README.md").read_text()
    for f in FILES:
        assert f"`{f.name}`" in text
        assert f.stat().st_size < 1_000_000  # small files


@pytest.mark.parametrize("path", FILES, ids=[f.name for f in FILES])
def test_each_says_how_it_was_made_and_is_scored_by_the_cli(path, capsys):
    policy = load_policy(str(path))
    assert policy.about["command"].startswith(("python benchmarks/", "python examples/"))
    assert isinstance(policy.about["seed"], int)
    assert policy.env_kwargs["n_neighbours"] == 2 and policy.env_kwargs["dt"] == 0.1
    argv = ["evaluate", "--policy", str(path), "--scenario", "random-6", "--arrival-time", "separated"]
    assert main(argv + ["--episodes", "1", "--seed", "10000", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["policy"] == policy.name and result["dt"] == 0.1 and result["formation_error"] < 2.0


def test_a_policy_is_named_by_a_baseline_or_a_file():
    from dubins_env.baselines.policies import ShortestPolicy
    from dubins_env.integrations.sb3 import SB3Policy, policy_named

    baseline, observe = policy_named("shortest")
    assert isinstance(baseline, ShortestPolicy) and observe == {}
    loaded, observe = policy_named(str(FILES[0]))
    assert isinstance(loaded, SB3Policy) and observe["n_neighbours"] == 2 and observe["dt"] == 0.1
    with pytest.raises(ValueError, match="no policy file"):
        policy_named("missing.zip")
    with pytest.raises(ValueError):
        policy_named("nonsense")
