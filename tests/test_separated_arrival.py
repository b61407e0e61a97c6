"""Collision-free simultaneous arrival in the envs: arrival_time="separated", the
deconflicted oracle, separated assignment, the collision penalty and the safety scores."""

import math

import numpy as np
import pytest

from dubins_env import formation_v0
from dubins_env.baselines.evaluation import evaluate, run_episode
from dubins_env.baselines.policies import OraclePolicy
from dubins_env.task.scenarios import SEPARATION_MARGIN, planned_separation
from planners import (
    InfeasibleLengthError,
    assign_slots,
    min_separation,
    schedule_arrival,
    schedule_at,
)
from planners.paper import CASES, goals

BLIND_CONTACTS = {"A": 1, "B": 2, "C": 3}  # the paper's per-vehicle paths at dt 0.05, radius 0.25


@pytest.mark.parametrize("case", "ABC")
def test_the_oracle_on_separated_plans_has_no_contact_and_meets_the_formation(case):
    scenario = f"paper-{case}"
    for arrival_time in ("separated", "min"):  # at t_m it avoids every contact it can: here all
        result = evaluate(OraclePolicy(), episodes=1, scenario=scenario, dt=0.05, arrival_time=arrival_time)
        assert result["collisions"] == 0 and result["formation_error"] <= 1e-3
        assert result["collision_free_rate"] == result["safe_success_rate"] == 1.0
    blind = evaluate(OraclePolicy(deconflict=False), episodes=1, scenario=scenario, dt=0.05)
    assert blind["collisions"] == BLIND_CONTACTS[case] and blind["success_rate"] == 1.0
    assert blind["collision_free_rate"] == blind["safe_success_rate"] == 0.0


def test_separated_arrival_time_is_the_earliest_separated_plan_and_the_oracle_flies_it():
    env = formation_v0.parallel_env(scenario="paper-C", arrival_time="separated")
    env.reset(seed=0)
    u = env.unwrapped
    assert planned_separation(0.25) == 0.5 + SEPARATION_MARGIN
    plan = schedule_arrival(CASES["C"], goals(), separation=0.55)
    # (the env's t_m comes from its batched sets: the same to an ulp)
    assert u.arrival_time == plan.arrival_time and u.min_common_time == pytest.approx(plan.min_common_time, rel=1e-14)
    assert u.separated_plan.min_separation >= 0.55 and u.separated_plan.paths == plan.paths
    oracle = OraclePolicy()
    oracle.reset(env)
    assert oracle.plans == dict(enumerate(plan.paths)) and oracle.min_separation == plan.min_separation
    # without collisions there is nothing to keep apart: T is the blind minimum
    env = formation_v0.parallel_env(scenario="paper-C", arrival_time="separated", collision_radius=0.0)
    env.reset(seed=0)
    assert env.unwrapped.separated_plan is None
    assert env.unwrapped.arrival_time == pytest.approx(plan.min_common_time, rel=1e-14)
    oracle.reset(env)
    assert oracle.min_separation is None


def test_separated_arrival_as_a_reset_option_and_with_slack():
    env = formation_v0.parallel_env(n_agents=6)
    env.reset(seed=3, options={"arrival_time": "separated"})
    u = env.unwrapped
    assert u.separated_plan is not None and u.arrival_time >= u.min_common_time
    env = formation_v0.parallel_env(n_agents=6, arrival_time="separated", arrival_slack=0.2)
    env.reset(seed=3)
    u = env.unwrapped
    assert u.arrival_time >= 1.2 * u.min_common_time - 1e-9 and u.separated_plan.arrival_time == u.arrival_time


def test_separated_assignment_with_optimal_slots():
    env = formation_v0.parallel_env(n_agents=6, assignment="optimal", arrival_time="separated")
    env.reset(seed=2001)
    u = env.unwrapped
    plan = u.separated_plan
    assert plan.min_separation >= 0.55
    for path, slot in zip(plan.paths, u.slots):  # the plan goes to the slots the assignment chose
        assert np.allclose(path.end, slot, atol=1e-9)


def test_assign_slots_swaps_slots_to_arrive_earlier_kept_apart():
    env = formation_v0.parallel_env(n_agents=6)
    env.reset(seed=2001)  # a fleet whose blind optimum must wait for its separated plan
    starts, slots = env.unwrapped.poses, env.unwrapped.slots
    blind = assign_slots(starts, slots)
    kept = schedule_arrival(starts, slots[list(blind.slot_of)], separation=0.55)
    assert kept.arrival_time > blind.arrival_time
    chosen = assign_slots(starts, slots, separation=0.55)
    assert chosen.slot_of != blind.slot_of and blind.arrival_time <= chosen.arrival_time < kept.arrival_time
    again = schedule_arrival(starts, slots[list(chosen.slot_of)], separation=0.55)
    assert again.arrival_time == chosen.arrival_time and again.min_separation >= 0.55
    assert assign_slots(starts, slots, separation=0.0) == blind
    with pytest.raises(ValueError, match="separation"):
        assign_slots(starts, slots, separation=-1.0)


def test_schedule_at_keeps_apart_when_it_can_and_reports_when_it_cannot():
    t_m = schedule_arrival(CASES["B"], goals()).arrival_time
    plan = schedule_at(CASES["B"], goals(), t_m, separation=0.55)
    assert plan.arrival_time == t_m and plan.min_separation >= 0.55
    for path in plan.paths:
        assert path.length == pytest.approx(t_m, rel=1e-12)
    assert min_separation(plan.paths, horizon=t_m).distance == pytest.approx(plan.min_separation, abs=1e-12)
    # slots 1 apart cannot be 1.5 apart: the farthest choice, said by its min_separation
    starts, slots = [(0.0, 0.0, 0.0), (0.0, 5.0, 0.0)], [(6.0, 0.0, 0.0), (6.0, 1.0, 0.0)]
    t = schedule_arrival(starts, slots).arrival_time
    far = schedule_at(starts, slots, t, separation=1.5)
    assert 1.0 - 1e-9 <= far.min_separation < 1.5
    with pytest.raises(InfeasibleLengthError):
        schedule_at(starts, slots, 0.5 * t, separation=1.5)
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="arrival_time"):
            schedule_at(starts, slots, bad)


def test_the_collision_penalty_costs_each_vehicle_of_a_contact_that_begins():
    def episode(penalty):
        env = formation_v0.parallel_env(scenario="paper-B", collision_penalty=penalty)
        obs, _ = env.reset(seed=0)
        policy = OraclePolicy(deconflict=False)
        policy.reset(env)
        total = {a: 0.0 for a in env.possible_agents}
        while env.agents:
            obs, rewards, _, _, infos = env.step(policy.act(env, obs))
            for a, r in rewards.items():
                total[a] += r
        return total, next(iter(infos.values()))["collisions"]

    free, contacts = episode(0.0)
    paid, again = episode(1.5)
    assert contacts == again == 2
    lost = {a: free[a] - paid[a] for a in free}
    assert sum(lost.values()) == pytest.approx(1.5 * 2 * contacts)  # two vehicles per contact
    # here one vehicle is in both contacts: 3.0, 1.5, 1.5 and nothing for the other three
    assert sorted(lost.values()) == pytest.approx([0.0, 0.0, 0.0, 1.5, 1.5, 3.0], abs=1e-12)
    with pytest.raises(ValueError, match="collision_penalty"):
        formation_v0.parallel_env(collision_penalty=-1.0)


def test_oracle_arguments_are_checked():
    with pytest.raises(ValueError, match="deconflict"):
        OraclePolicy(deconflict="yes")
    for bad in (-0.1, math.nan, "far", 1e300):
        with pytest.raises(ValueError, match="margin"):
            OraclePolicy(margin=bad)
    for bad in (True, 1.5, "2"):
        with pytest.raises(ValueError, match="episodes"):
            evaluate("random", episodes=bad)
    for bad in (None, "a", -1, True):
        with pytest.raises(ValueError, match="seed"):
            evaluate("random", episodes=1, seed=bad)
    assert evaluate("random", episodes=np.int64(1), seed=np.int64(3), n_agents=2, formation="line")["episodes"] == 1


def test_the_deconflicted_oracle_keeps_its_planned_distance_in_flight():
    # the flown poses at every step end stay at least 2 collision radii apart (case B: no
    # two UAVs start closer than that; in case A two start 0.469 apart)
    env = formation_v0.parallel_env(scenario="paper-B", arrival_time="separated", dt=0.05)
    obs, _ = env.reset(seed=0)
    oracle = OraclePolicy()
    oracle.reset(env)
    closest = math.inf
    while env.agents:
        obs, _, _, _, _ = env.step(oracle.act(env, obs))
        xy = env.unwrapped.poses[:, :2]
        d = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) + np.eye(6) * 1e9
        closest = min(closest, float(d.min()))
    assert closest >= 0.5 and oracle.min_separation >= 0.55 - 1e-12
    assert run_episode(env, oracle, seed=0)["collisions"] == 0


def test_a_replanned_vehicle_keeps_away_from_the_others():
    # this 12-vehicle episode re-plans three times mid-flight; a vehicle re-planned alone
    # ran into another (1 contact), the one kept farthest from the others' paths does not
    env = formation_v0.parallel_env(n_agents=12, formation="wedge", arrival_time="separated")
    oracle = OraclePolicy()
    info = run_episode(env, oracle, seed=89)
    assert oracle.replans >= 1 and oracle.min_separation >= 0.55
    assert info["collisions"] == 0 and info["formation_error"] <= 1e-3
