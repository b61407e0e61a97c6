"""baselines.evaluation: evaluate() takes any policy with act(); graded success."""

import numpy as np
import pytest

from dubins_env.baselines.evaluation import evaluate
from dubins_env.baselines.policies import OraclePolicy, Policy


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
    # near misses, on constructed final infos: the coarse tolerances count them, the finest does not
    from dubins_env.baselines.evaluation import graded_success
    from dubins_env.baselines.policies import make_policy
    from dubins_env.task.config import TaskConfig
    from dubins_env.task.formation_task import FormationTask

    one = np.ones(2)

    def graded(position, heading):
        return graded_success(
            {"position_errors": np.array([0.01, position]), "heading_errors": np.array([heading, 0.01])}, one
        )

    assert graded(0.05, 0.05) == {"0.5": True, "0.25": True, "0.1": True}
    assert graded(0.2, 0.05) == graded(0.05, 0.2) == {"0.5": True, "0.25": True, "0.1": False}
    assert graded(0.4, 0.05) == graded(0.05, 0.4) == {"0.5": True, "0.25": False, "0.1": False}
    assert graded(0.6, 0.05) == graded(0.05, 0.6) == {"0.5": False, "0.25": False, "0.1": False}
    assert graded(0.25, 0.25) == {"0.5": True, "0.25": True, "0.1": False}  # a tolerance is reached, not passed
    # the finest, in turning radii of 1, is the env's own success: the fleet's scores of
    # final poses around the slots (errors on both sides of every tolerance)
    task = FormationTask(TaskConfig(n_agents=3, formation="line"), num_envs=400)
    fleet, rng = task.fleet, np.random.default_rng(0)
    slots = rng.uniform(-5, 5, (400, 3, 3))
    scale = rng.choice([1.0, 2.5, 5.0], (400, 1))  # misses within each tolerance, about
    miss, turn = scale * rng.uniform(0, 0.12, (400, 3)), scale * rng.uniform(-0.12, 0.12, (400, 3))
    way = rng.uniform(-np.pi, np.pi, (400, 3))
    fleet.poses[:] = slots + np.stack([miss * np.cos(way), miss * np.sin(way), turn], -1)
    fleet.place_slots(np.arange(400), slots)
    scores = fleet.scores()
    outcomes = set()
    for e in range(400):
        at = graded_success(
            {"position_errors": scores["position_errors"][e], "heading_errors": scores["heading_errors"][e]},
            fleet.radii[e],
        )
        assert at["0.1"] == scores["success"][e]
        assert at["0.5"] >= at["0.25"] >= at["0.1"]
        outcomes.add(tuple(at.values()))
    assert outcomes == {(True, True, True), (True, True, False), (True, False, False), (False, False, False)}
    # and evaluate() reports them: an oracle whose commands are blurred ends near its slots,
    # on them in some episodes (one vehicle, three short episodes)

    class Blurred:
        name = "blurred-oracle"

        def __init__(self):
            self.inner, self.rng = make_policy("oracle"), np.random.default_rng(0)

        def reset(self, env):
            self.inner.reset(env)

        def act(self, env, observations):
            actions = self.inner.act(env, observations)
            return {a: np.clip(u + self.rng.normal(0, 0.05, np.shape(u)), -1, 1) for a, u in actions.items()}

    blurred = evaluate(Blurred(), episodes=3, n_agents=1, formation="line", scenario="random", dt=0.1)
    rates = blurred["success_rates"]
    assert list(rates) == ["0.5", "0.25", "0.1"] and rates["0.5"] >= rates["0.25"] >= rates["0.1"]
    assert rates["0.5"] > rates["0.1"] == blurred["success_rate"] > 0
    for key, rate in rates.items():
        assert rate == np.mean([row["success_at"][key] for row in blurred["per_episode"]])


def test_safe_success_rates_count_only_episodes_without_a_contact():
    # planned alone, the oracle meets the paper's formation but its vehicles touch (case A: one contact);
    # deconflicted it meets it without one
    alone = evaluate(OraclePolicy(deconflict=False), episodes=1, scenario="paper-A", dt=0.1)
    assert alone["collisions"] >= 1
    assert alone["success_rates"] == {"0.5": 1.0, "0.25": 1.0, "0.1": 1.0}
    assert alone["safe_success_rates"] == {"0.5": 0.0, "0.25": 0.0, "0.1": 0.0}
    kept = evaluate(OraclePolicy(), episodes=1, scenario="paper-A", dt=0.1)
    assert kept["collisions"] == 0 and kept["safe_success_rates"] == {"0.5": 1.0, "0.25": 1.0, "0.1": 1.0}
    assert kept["safe_success_rates"]["0.1"] == kept["safe_success_rate"]
