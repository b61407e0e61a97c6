"""The oracle teacher: the oracle's command at any state, from that state alone."""

import numpy as np
import pytest

from dubins_env import formation_v0
from dubins_env.baselines.control import shoot
from dubins_env.baselines.evaluation import evaluate
from dubins_env.baselines.policies import RandomPolicy
from dubins_env.baselines.teacher import OracleTeacher, nearest_length, path_commands, teacher_command
from planners import elongate
from planners.separation import flights, pair_minima

KW = dict(scenario="random", n_agents=3, formation="wedge", dt=0.1, n_neighbours=2)
SLACK = dict(KW, n_agents=1, formation="line", arrival_slack=1.0)  # one vehicle, with time to get back


def test_the_teacher_flies_to_the_formation_on_its_own():
    result = evaluate(OracleTeacher(deconflict=False), episodes=1, seed=1, **KW)
    assert result["success_rates"] == {"0.5": 1.0, "0.25": 1.0, "0.1": 1.0}


def test_its_command_depends_on_the_state_alone_and_recovers_from_a_state_off_any_plan():
    env = formation_v0.parallel_env(**SLACK)
    obs, _ = env.reset(seed=4)
    wanderer, teacher = RandomPolicy(seed=0), OracleTeacher(deconflict=False)
    wanderer.reset(env)
    for _ in range(8):  # off any plan the oracle would have made at reset
        obs, *_ = env.step(wanderer.act(env, obs))
    teacher.reset(env)
    first = teacher.commands(env)
    np.testing.assert_array_equal(first, OracleTeacher(deconflict=False).commands(env))  # no memory
    np.testing.assert_array_equal(first, teacher.commands(env))
    while env.agents:
        obs, _, _, _, infos = env.step(teacher.act(env, obs))
    info = next(iter(infos.values()))
    assert info["success"], info["position_errors"]
    assert teacher.labels > 10


def test_the_correction_that_ends_nearer_is_flown():
    # near the end of a flight the exact-length plan can be a loop (or a wiggle in a gap of the
    # feasible set) that the few steps left cannot correct; the straight flight, corrected, may end
    # nearer: the teacher takes the first command of whichever ends nearer
    durations = np.full(6, 0.1)  # 0.6 of flight left
    for pose, slot, nearer in [((0, 0, 0.0), (0.55, 0.05, 0), "straight"), ((0, 0, 0.2), (0.6, 0.0, 0), "path")]:
        path = nearest_length(elongate, pose, slot, 0.6, 1.0)
        on_path, path_miss = shoot(pose, slot, 1.0, 1.0, durations, path_commands(path, 1.0, durations))
        straight, straight_miss = shoot(pose, slot, 1.0, 1.0, durations, np.zeros(6))
        assert (straight_miss < path_miss) == (nearer == "straight")
        assert nearer == "path" or on_path[0] != straight[0]  # here the choice changes the command
        want = straight[0] if nearer == "straight" else on_path[0]
        assert teacher_command(pose, slot, 1.0, 1.0, durations, path) == want


def test_the_deconflicting_teacher_keeps_farther_apart_than_the_teacher_alone():
    # the paper's case C: planned alone, vehicles touch (in flight too: 1 contact, against none
    # deconflicted, both meeting the formation to 0.1); the teacher's plans keep them farther apart
    env = formation_v0.parallel_env(scenario="paper-C", dt=0.1)
    env.reset(seed=0)
    closest = {}
    for deconflict in (False, True):
        plans = OracleTeacher(deconflict=deconflict).plans(env)
        assert [p.length for p in plans] == pytest.approx([float(env.speeds[0]) * env.arrival_time] * 6)
        pairs = [(i, j) for i in range(6) for j in range(i + 1, 6)]
        closest[deconflict] = float(pair_minima(flights(plans, env.speeds), pairs, env.arrival_time)[0].min())
    assert closest[False] < 2 * env.config.collision_radius and closest[True] > closest[False] + 0.05


def test_the_teacher_refuses_what_it_cannot_steer():
    with pytest.raises(ValueError, match="deconflict must be True or False"):
        OracleTeacher(deconflict="yes")
    env = formation_v0.parallel_env(**KW, action_type="discrete")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action_type='continuous'"):
        OracleTeacher().reset(env)


def test_path_commands_are_the_turn_commands_of_the_path_tails():
    from dubins_env.baselines.control import turn_command
    from planners import feasible_lengths

    rng = np.random.default_rng(2)
    for _ in range(40):
        start, goal = rng.uniform(-4, 4, 3), rng.uniform(-4, 4, 3)
        length = feasible_lengths(start, goal, 1.0).lm + rng.uniform(0.0, 6.0)
        path = nearest_length(elongate, start, goal, length, 1.0)
        durations = np.full(int(path.length / 0.15) + 3, 0.1)  # the last steps lie beyond the path's end
        ends = np.minimum(np.concatenate([[0.0], np.cumsum(1.5 * durations)]), path.length)
        want = [turn_command(path.tail(a), b - a) for a, b in zip(ends[:-1], ends[1:])]
        np.testing.assert_allclose(path_commands(path, 1.5, durations), want, rtol=0, atol=1e-10)
