"""Episodes of the environments: timing, scores, rewards, actions, arrival times and argument checks."""
import math

import gymnasium as gym
import numpy as np
import pytest

import dubins_env  # noqa: F401
from dubins_env import formation_v0
from planners import feasible_lengths
from planners.kinematics import step_count
from planners.paper import CASES, MIN_COMMON


def _run(env, policy):
    obs, infos = env.reset(seed=3)
    trace = []
    while env.agents:
        actions = {a: policy(a, obs[a]) for a in env.agents}
        obs, rewards, terms, truncs, infos = env.step(actions)
        trace.append((obs, rewards, terms, truncs, infos))
    return trace


@pytest.mark.parametrize("dt", [0.05, 0.07, 0.5])
def test_episode_ends_exactly_at_the_arrival_time(dt):
    env = formation_v0.parallel_env(scenario="paper-A", dt=dt)
    env.reset(seed=0)
    T = env.arrival_time
    trace = _run(env, lambda a, o: np.zeros(1, np.float32))
    assert len(trace) == step_count(T, dt)
    assert env.time == T
    last = trace[-1]
    assert all(last[2].values()) and not any(last[3].values())
    assert all(not any(step[2].values()) for step in trace[:-1])


@pytest.mark.parametrize("case", "ABC")
def test_paper_scenarios_start_exactly_and_use_the_minimum_common_time(case):
    env = formation_v0.parallel_env(scenario=f"paper-{case}")
    env.reset(seed=0)
    assert np.array_equal(env.poses, np.array(CASES[case]))
    assert env.arrival_time == pytest.approx(MIN_COMMON[case], abs=5e-5)
    assert env.arrival_time == env.min_common_time


def test_formation_error_is_the_rms_position_error_at_T():
    env = formation_v0.parallel_env(scenario="paper-B", n_neighbours=2)
    trace = _run(env, lambda a, o: np.array([0.3], np.float32))
    info = trace[-1][4]["vehicle_0"]
    err = np.hypot(*(env.poses[:, :2] - env.slots[:, :2]).T)
    assert info["formation_error"] == pytest.approx(math.sqrt(np.mean(err**2)), rel=1e-12)
    d = env.poses[:, :2] - env.slots[:, :2]
    shape = d - d.mean(axis=0)
    assert info["shape_error"] == pytest.approx(math.sqrt(np.mean(np.sum(shape**2, axis=1))), rel=1e-12)
    dth = np.remainder(env.poses[:, 2] - env.slots[:, 2] + math.pi, 2 * math.pi) - math.pi
    assert info["heading_rmse"] == pytest.approx(math.sqrt(np.mean(dth**2)), rel=1e-12)
    assert info["success"] is False and info["time"] == env.arrival_time
    assert all(trace[-1][4][a]["formation_error"] == info["formation_error"] for a in trace[-1][4])


def test_multi_step_determinism_over_whole_episodes():
    def episode(seed):
        env = formation_v0.parallel_env(reward="shaped", feasibility_features=True, max_cycles=120)
        obs, _ = env.reset(seed=seed)
        for agent in env.possible_agents:
            env.action_space(agent).seed(seed)
        out = [obs]
        while env.agents:
            out.append(env.step({a: env.action_space(a).sample() for a in env.agents}))
        return out

    a, b, c = episode(7), episode(7), episode(8)
    assert len(a) == len(b) == 121
    for x, y in zip(a, b):
        assert repr(x) == repr(y)
    assert repr(a[1]) != repr(c[1])


def test_actions_are_clipped_and_bad_actions_raise():
    env = formation_v0.parallel_env(n_agents=2, formation="line", collision_radius=0.0)
    env.reset(seed=0)
    twin = formation_v0.parallel_env(n_agents=2, formation="line", collision_radius=0.0)
    twin.reset(seed=0)
    env.step({a: np.array([5.0]) for a in env.agents})
    twin.step({a: np.array([1.0]) for a in twin.agents})
    assert np.array_equal(env.poses, twin.poses)
    for bad in (np.array([np.nan]), np.array([np.inf])):
        with pytest.raises(ValueError, match="finite"):
            env.step({a: bad for a in env.agents})
    with pytest.raises(ValueError, match="one entry per live agent"):
        env.step({"vehicle_0": np.zeros(1)})
    with pytest.raises(ValueError, match=r"unknown \['vehicle_9'\]"):
        env.step({"vehicle_0": np.zeros(1), "vehicle_1": np.zeros(1), "vehicle_9": np.zeros(1)})
    with pytest.raises(ValueError, match="dict from agent name"):
        env.step([np.zeros(1), np.zeros(1)])
    with pytest.raises(ValueError, match="one number"):
        env.step({a: np.zeros(2) for a in env.agents})
    disc = formation_v0.parallel_env(n_agents=2, formation="line", action_type="discrete")
    disc.reset(seed=0)
    with pytest.raises(ValueError, match="0, 1 or 2"):
        disc.step({a: 3 for a in disc.agents})
    with pytest.raises(ValueError, match="integers"):
        disc.step({a: 1.5 for a in disc.agents})


def test_discrete_actions_are_the_dubins_extremals():
    env = formation_v0.parallel_env(n_agents=3, formation="line", action_type="discrete", collision_radius=0.0)
    env.reset(seed=0)
    before = np.array(env.poses)
    env.step({"vehicle_0": 0, "vehicle_1": 1, "vehicle_2": 2})
    turn = np.remainder(env.poses[:, 2] - before[:, 2] + math.pi, 2 * math.pi) - math.pi
    assert turn == pytest.approx([-0.05, 0.0, 0.05], abs=1e-12)


def test_shaped_reward_telescopes_to_the_sparse_reward_when_T_is_feasible():
    # potential-based shaping with Phi(terminal) = 0: the return is sparse - Phi(s0), and Phi(s0) = 0
    kw = dict(scenario="paper-B", collision_radius=0.0)
    shaped = _run(formation_v0.parallel_env(reward="shaped", **kw), lambda a, o: np.array([0.2], np.float32))
    sparse = _run(formation_v0.parallel_env(reward="sparse", **kw), lambda a, o: np.array([0.2], np.float32))
    for agent in shaped[0][1]:
        ret_shaped = sum(step[1][agent] for step in shaped)
        ret_sparse = sum(step[1][agent] for step in sparse)
        assert ret_shaped == pytest.approx(ret_sparse, abs=1e-9)
    # intermediate shaped rewards are not all zero: the potential moves when the vehicle strays
    assert any(abs(step[1]["vehicle_0"]) > 1e-6 for step in shaped[:-1])


@pytest.mark.parametrize("weight", [0.0, 1.0, 2.5])
def test_final_reward_is_minus_the_position_and_heading_miss(weight):
    env = formation_v0.parallel_env(n_agents=3, formation="line", collision_radius=0.0, radius=[1.0, 2.0, 0.5],
                                    heading_weight=weight)
    trace = _run(env, lambda a, o: np.array([0.3], np.float32))
    final = trace[-1]
    info = next(iter(final[4].values()))
    for i, agent in enumerate(env.possible_agents):
        miss = info["position_errors"][i] / env.radii[i] + weight * info["heading_errors"][i]
        assert final[1][agent] == pytest.approx(-miss, rel=1e-12)
        assert info["heading_errors"][i] > 0.01  # the heading term is really exercised
    assert all(r == 0.0 for step in trace[:-1] for r in step[1].values())


def test_shaped_potential_is_the_distance_to_the_feasible_set():
    env = gym.make("dubins_env/Arrival-v0", reward="shaped", arrival_time="gap").unwrapped
    env.reset(seed=4)
    fs = feasible_lengths(env.poses[0], env.slots[0])
    b = env.length_drawn
    assert fs.l1 < b < fs.l2
    assert env.task.potential[0, 0] == pytest.approx(-min(b - fs.l1, fs.l2 - b), rel=1e-12)


def test_arrival_time_modes():
    env = gym.make("dubins_env/Arrival-v0").unwrapped
    for seed in range(20):
        env.reset(seed=seed)
        fs = feasible_lengths(env.poses[0], env.slots[0])
        assert env.length_drawn in fs and env.length_drawn <= fs.lm + 2 * math.pi + 1e-9
        assert env.arrival_time == pytest.approx(env.length_drawn)
    env.reset(seed=0, options={"arrival_time": "min"})
    assert env.arrival_time == pytest.approx(feasible_lengths(env.poses[0], env.slots[0]).lm)
    env.reset(seed=0, options={"arrival_time": "gap"})
    assert env.length_drawn not in feasible_lengths(env.poses[0], env.slots[0])
    slow = gym.make("dubins_env/Arrival-v0", speed=2.0, arrival_time="min").unwrapped
    slow.reset(seed=0)
    assert slow.arrival_time == pytest.approx(feasible_lengths(slow.poses[0], slow.slots[0]).lm / 2.0)


def test_slack_and_fixed_arrival_times():
    base = formation_v0.parallel_env(scenario="paper-B")
    base.reset(seed=0)
    slack = formation_v0.parallel_env(scenario="paper-B", arrival_slack=0.1)
    slack.reset(seed=0)
    assert slack.arrival_time >= 1.1 * base.arrival_time - 1e-12
    for s, g in zip(slack.poses, slack.slots):
        assert slack.arrival_time in feasible_lengths(s, g)
    fixed = formation_v0.parallel_env(scenario="paper-B", arrival_time=5.0)
    fixed.reset(seed=0)
    assert fixed.arrival_time == 5.0 and fixed.min_common_time == base.arrival_time


def test_observation_layout():
    env = formation_v0.parallel_env(n_agents=2, formation=np.array([[3.0, 4.0, 0.5], [0.0, -9.0, 0.0]]),
                                    feasibility_features=True, n_neighbours=5, collision_radius=0.0)
    obs, _ = env.reset(seed=0, options={"starts": np.array([[1.0, 1.0, math.pi / 2], [-4.0, 1.0, 0.0]])})
    o = obs["vehicle_0"]
    assert o.shape == (7 + 4 * 1 + 3,) and o.dtype == np.float32
    # slot (3, 4) seen from (1, 1) facing +y: 3 ahead, 2 to the right
    assert o[:4] == pytest.approx([3.0, -2.0, math.sin(0.5 - math.pi / 2), math.cos(0.5 - math.pi / 2)], abs=1e-6)
    assert o[4] == pytest.approx(env.arrival_time) and o[5] == 1.0 and o[6] == 1.0
    # the neighbour at (-4, 1) facing +x: 5 to the right, relative heading -pi/2
    assert o[7:11] == pytest.approx([0.0, 5.0, -1.0, 0.0], abs=1e-6)
    fs = feasible_lengths((1.0, 1.0, math.pi / 2), (3.0, 4.0, 0.5))
    b = env.arrival_time
    assert o[11] == pytest.approx(fs.lm - b, abs=1e-5)
    assert o[12] == pytest.approx(min(100.0, fs.l1 - b), abs=1e-5)


def test_read_only_state():
    env = formation_v0.parallel_env()
    env.reset(seed=0)
    for name in ("poses", "slots", "speeds", "radii"):
        with pytest.raises(ValueError):
            getattr(env, name)[0] = 1.0
    assert env.dt == 0.05 and env.time == 0.0 and env.arrival_time > 0
    assert env.poses.shape == (6, 3) and env.slots.shape == (6, 3)


def test_arrival_times_are_recorded_when_vehicles_reach_their_slots():
    env = formation_v0.parallel_env(n_agents=1, formation=np.array([[2.0, 0.0, 0.0]]), arrival_time=3.0)
    env.reset(seed=0, options={"starts": np.array([[0.0, 0.0, 0.0]])})
    while env.agents:
        _, _, _, _, infos = env.step({a: np.zeros(1) for a in env.agents})
    info = infos["vehicle_0"]
    assert info["arrival_times"][0] == pytest.approx(1.9, abs=1e-9)  # first step end within 0.1 of x = 2
    assert info["arrival_spread"] == 0.0 and info["success"] is False


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"n_agents": 0}, "n_agents"),
        ({"formation": "blob"}, "formation"),
        ({"dt": -1.0}, "dt"),
        ({"speed": [1.0, 2.0]}, "speed"),
        ({"radius": 0.0}, "radius"),
        ({"arrival_time": "soon"}, "arrival_time"),
        ({"arrival_time": -3.0}, "arrival_time"),
        ({"max_cycles": 0}, "max_cycles"),
        ({"action_type": "joystick"}, "action_type"),
        ({"reward": "dense"}, "reward"),
        ({"heading_weight": -1.0}, "heading_weight"),
        ({"heading_weight": float("nan")}, "heading_weight"),
        ({"scenario": "paper-D"}, "scenario"),
        ({"n_agents": 4, "formation": "line", "scenario": "paper-A"}, "6 vehicles"),
        ({"obstacles": [[[0, 0], [1, 1]]]}, "obstacle"),
        ({"on_collision": "bounce"}, "on_collision"),
        ({"render_mode": "ascii"}, "render_mode"),
    ],
)
def test_bad_arguments_raise_value_error(kw, match):
    with pytest.raises(ValueError, match=match):
        formation_v0.parallel_env(**kw)
