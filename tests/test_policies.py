"""Baselines: the oracle flies the elongated paths, shortest arrives early, random is seeded."""

import numpy as np
import pytest

from dubins_env import formation_v0
from dubins_env.baselines.evaluation import evaluate, run_episode
from dubins_env.baselines.policies import OraclePolicy, ShortestPolicy


@pytest.mark.parametrize("case", "ABC")
def test_oracle_meets_the_formation_on_the_paper_cases(case):
    result = evaluate("oracle", episodes=1, scenario=f"paper-{case}", dt=0.05)
    assert result["formation_error"] <= 1e-3
    assert result["heading_rmse"] <= 1e-3
    assert result["success_rate"] == 1.0
    assert result["arrival_spread"] == pytest.approx(0.0, abs=0.051)  # all arrive in the last step


def test_oracle_error_shrinks_with_dt():
    # dt 8 times finer (0.8 -> 0.1: a fine run costs its steps, 400 of 0.025 were 3 of the 4.6 s)
    coarse = np.mean([evaluate("oracle", episodes=1, scenario=f"paper-{c}", dt=0.8)["formation_error"] for c in "ABC"])
    fine = np.mean([evaluate("oracle", episodes=1, scenario=f"paper-{c}", dt=0.1)["formation_error"] for c in "ABC"])
    assert fine < coarse / 4


def test_oracle_on_random_formations_with_heterogeneous_vehicles():
    env = formation_v0.parallel_env(
        n_agents=4,
        formation="line",
        speed=[1.0, 1.5, 0.8, 1.2],
        radius=[1.0, 0.7, 1.3, 1.0],
        start_region=(-8, 8, -8, 8),
        dt=0.1,
    )
    for seed in range(3):
        info = run_episode(env, OraclePolicy(), seed=seed)
        assert info["formation_error"] <= 1e-3, seed


def test_shortest_arrives_early_and_misses_the_formation_at_T():
    oracle = evaluate("oracle", episodes=1, scenario="paper-B")
    short = evaluate("shortest", episodes=1, scenario="paper-B")
    assert short["formation_error"] > 100 * oracle["formation_error"] and short["success_rate"] == 0.0
    info = run_episode(formation_v0.parallel_env(scenario="paper-B"), ShortestPolicy(), seed=0)
    early = info["arrival_times"][info["arrived"]]
    assert np.sum(early < info["arrival_time"] - 0.5) >= 3  # at their slots well before T


def test_random_policy_is_reproducible():
    a = evaluate("random", episodes=2, seed=5, scenario="paper-C")
    b = evaluate("random", episodes=2, seed=5, scenario="paper-C")
    c = evaluate("random", episodes=2, seed=6, scenario="paper-C")
    assert repr(a["per_episode"]) == repr(b["per_episode"]) and repr(a["per_episode"]) != repr(c["per_episode"])


def test_oracle_and_shortest_need_continuous_actions():
    env = formation_v0.parallel_env(action_type="discrete")
    env.reset(seed=0)
    for policy in (OraclePolicy(), ShortestPolicy()):
        with pytest.raises(ValueError, match="continuous"):
            policy.reset(env)


def test_optimal_assignment_in_the_env():
    fixed = formation_v0.parallel_env(scenario="paper-A")
    fixed.reset(seed=0)
    best = formation_v0.parallel_env(scenario="paper-A", assignment="optimal")
    best.reset(seed=0)
    assert best.arrival_time < fixed.arrival_time - 1.0
    assert sorted(map(tuple, best.slots)) == sorted(map(tuple, fixed.slots))
    info = run_episode(best, OraclePolicy(), seed=0)
    assert info["formation_error"] <= 1e-3


def test_the_oracle_says_when_dt_is_too_coarse():
    with pytest.raises(ValueError, match="too coarse for the oracle"):
        evaluate("oracle", episodes=1, scenario="paper-A", dt=5.0)  # T = 9.72: two steps
    assert np.isfinite(evaluate("oracle", episodes=1, scenario="paper-A", dt=3.0)["formation_error"])


def test_the_oracle_keeps_its_plans_for_the_caller_to_draw():
    env = formation_v0.parallel_env(scenario="paper-B")
    env.reset(seed=0)
    oracle = OraclePolicy()
    oracle.reset(env)
    assert sorted(oracle.plans) == list(range(6))
    for i, path in oracle.plans.items():
        assert path.length == pytest.approx(float(env.speeds[i]) * env.arrival_time, rel=1e-12)


@pytest.mark.parametrize("seed", ["x", 1.5, True, -1, [1]])
def test_make_policy_refuses_a_bad_seed_at_the_call(seed):
    from dubins_env.baselines.policies import RandomPolicy, make_policy

    for name in ("random", "oracle", "shortest"):
        with pytest.raises(ValueError, match="seed must be None or an integer >= 0"):
            make_policy(name, seed=seed)  # (a random policy failed only at its reset)
    with pytest.raises(ValueError, match="seed must be"):
        RandomPolicy(seed)


def test_a_policy_reset_on_one_env_refuses_to_act_on_another():
    one = formation_v0.parallel_env(n_agents=2)
    other = formation_v0.parallel_env(n_agents=4)
    obs, _ = one.reset(seed=0)
    other.reset(seed=0)
    policy = OraclePolicy()
    with pytest.raises(ValueError, match="call reset\\(env\\) with this env"):
        policy.act(one, obs)  # never reset
    policy.reset(one)
    with pytest.raises(ValueError, match="OraclePolicy plans for the env it was reset on"):
        policy.act(other, obs)  # was IndexError
    assert set(policy.act(one, obs)) == {"vehicle_0", "vehicle_1"}
