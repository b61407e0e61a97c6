"""baselines.evaluation: evaluate() takes any policy with act(); graded success."""
import numpy as np
import pytest

from dubins_env.baselines.evaluation import evaluate
from dubins_env.baselines.policies import Policy


def test_a_user_policy_needs_only_act():
    class Straight(Policy):
        name = "straight"

        def act(self, env, observations):
            return {agent: np.zeros(1, np.float32) for agent in env.agents}

    result = evaluate(Straight(), episodes=1, scenario="paper-A")
    assert result["policy"] == "straight" and result["formation_error"] > 0.1
    with pytest.raises(ValueError, match="act"):
        evaluate(object(), episodes=1)


def test_graded_success_counts_each_tolerance_in_turning_radii_and_radians():
    from dubins_env.baselines.evaluation import graded_success

    info = {"position_errors": np.array([0.3, 0.05]), "heading_errors": np.array([0.05, 0.2])}
    assert graded_success(info, np.array([1.0, 1.0])) == {"0.5": True, "0.25": False, "0.1": False}
    assert graded_success(info, np.array([0.5, 1.0]))["0.5"] is False  # 0.3 > 0.5 turning radii of 0.5
    assert graded_success(info, np.array([4.0, 4.0])) == {"0.5": True, "0.25": True, "0.1": False}  # 0.2 rad > 0.1


def test_graded_success_tells_near_misses_apart_and_its_finest_is_the_success_rate():
    # an oracle whose commands are blurred ends near its slots, not on them: the coarse
    # tolerances count it, the finest (the env's own, with radius 1) does not
    from dubins_env.baselines.evaluation import evaluate
    from dubins_env.baselines.policies import make_policy

    class Blurred:
        name = "blurred-oracle"

        def __init__(self):
            self.inner, self.rng = make_policy("oracle"), np.random.default_rng(0)

        def reset(self, env):
            self.inner.reset(env)

        def act(self, env, observations):
            actions = self.inner.act(env, observations)
            return {a: np.clip(u + self.rng.normal(0, 0.05, np.shape(u)), -1, 1) for a, u in actions.items()}

    blurred = evaluate(Blurred(), episodes=6, scenario="random", dt=0.1)
    rates = blurred["success_rates"]
    assert list(rates) == ["0.5", "0.25", "0.1"] and rates["0.5"] >= rates["0.25"] >= rates["0.1"]
    assert rates["0.5"] > rates["0.1"] == blurred["success_rate"]
    exact = evaluate("oracle", episodes=3, scenario="random", dt=0.1)
    assert exact["success_rates"]["0.1"] == exact["success_rate"] == 1.0
