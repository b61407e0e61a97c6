"""FormationTask, through the envs: episode timing, arrival times, scores, rewards, observations,
arguments, and resets that check everything before anything changes."""
import math

import gymnasium as gym
import numpy as np
import pytest

from dubins_env import (
    formation_v0,  # (importing dubins_env registers the Gymnasium ids)
)
from dubins_env.envs.formation_vector import FormationVectorEnv
from planners import feasible_lengths
from planners.kinematics import step_count
from planners.paper import CASES, MIN_COMMON

BAD_OPTIONS = [
    ({"starts": np.full((3, 3), np.nan)}, "starts"),
    ({"starts": np.zeros((2, 3))}, "starts"),
    ({"starts": np.zeros(3)}, "starts"),  # one pose is not repeated for every vehicle
    ({"starts": "abc"}, "starts"),
    ({"starts": [[0, 0, 0]] * 2 + [[0, 0, 1j]]}, "starts"),
    ({"starts": np.zeros((3, 3), dtype=bool)}, "starts"),
    ({"starts": {"x": 0}}, "starts"),
    ({"slots": np.zeros((3, 2))}, "slots"),
    ({"slots": np.full((3, 3), np.inf)}, "slots"),
    ({"slots": np.full((3, 3), 1e30)}, "heading"),
    ({"slots": [[0, 0, 0], [1e30, 0, 0], [6, 0, 0]]}, "scale"),
    ({"starts": [[0, 0, 0], [3e12, 0, 0], [6, 0, 0]]}, "scale"),
    ({"arrival_time": 1e10}, "scale"),
    ({"arrival_time": -1}, "arrival_time"),
    ({"arrival_time": "soon"}, "arrival_time"),
    ({"arrival_time": True}, "arrival_time"),
    ({"arrival_time": float("nan")}, "arrival_time"),
    ({"starts": [[0, 0, 0], [3, 0, 0], [6, 0, 0]], "arrival_time": 0.0}, "arrival_time"),
    (5, "dict"),
]


def snapshot(env):
    return (env.poses.copy(), env.slots.copy(), env.time, env.arrival_time, env.min_common_time,
            env.np_random.bit_generator.state, env.state().copy())


@pytest.mark.parametrize("options, match", BAD_OPTIONS)
def test_a_rejected_reset_changes_nothing(options, match):
    env = formation_v0.parallel_env(n_agents=3, formation="line", reward="shaped", feasibility_features=True)
    twin = formation_v0.parallel_env(n_agents=3, formation="line", reward="shaped", feasibility_features=True)
    for e in (env, twin):
        e.reset(seed=0)
        for _ in range(3):
            e.step({a: np.full(1, 0.3, np.float32) for a in e.agents})
    before = snapshot(env)
    with pytest.raises(ValueError, match=match):
        env.reset(seed=None, options=options)
    after = snapshot(env)
    assert all(np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b for a, b in zip(before, after))
    # the episode goes on exactly as its twin's, which never saw the bad call
    for _ in range(3):
        a = env.step({v: np.full(1, -0.2, np.float32) for v in env.agents})
        b = twin.step({v: np.full(1, -0.2, np.float32) for v in twin.agents})
        assert all(np.array_equal(a[0][v], b[0][v]) and np.isfinite(a[0][v]).all() for v in a[0])
        assert a[1] == b[1]


def test_a_rejected_reset_in_the_middle_of_a_random_draw_restores_the_generator():
    # the draw happens before the arrival time is resolved: a failure there must not advance the rng
    # two vehicles 1.4 apart fit in the unit square only at opposite corners: the draws jam
    env = formation_v0.parallel_env(n_agents=2, formation="line", start_region=(0, 1, 0, 1), min_separation=1.4)
    env.reset(seed=0, options={"starts": [[0, 0, 0], [3, 0, 0]]})
    state = env.np_random.bit_generator.state
    with pytest.raises(ValueError, match="could not place"):
        env.reset()
    assert env.np_random.bit_generator.state == state


def test_good_options_are_taken_as_given():
    env = formation_v0.parallel_env(n_agents=2, formation="line")
    starts = [[0, 0, 0], [0, 5, 1.5]]
    slots = np.array([[4.0, 0.0, 0.0], [4.0, 5.0, 0.0]])
    env.reset(options={"starts": starts, "slots": slots, "arrival_time": 20})
    assert np.array_equal(env.poses, np.array(starts, float)) and np.array_equal(env.slots, slots)
    assert env.arrival_time == 20.0 and isinstance(env.arrival_time, float)
    env.reset(options={"starts": np.array(starts, dtype=np.int64) * 2})  # integer arrays are numbers
    assert env.poses[1, 1] == 10.0


def test_gymnasium_envs_refuse_options_that_are_not_dicts():
    import gymnasium as gym

    import dubins_env  # noqa: F401

    for env_id in ("dubins_env/Arrival-v0", "dubins_env/Formation-v0"):
        env = gym.make(env_id).unwrapped
        env.reset(seed=0)
        with pytest.raises(ValueError, match="dict"):
            env.reset(options=5)


def test_vector_env_keeps_running_episodes_after_a_rejected_action():
    envs = FormationVectorEnv(2, n_agents=3, formation="line", dt=0.5)
    envs.reset(seed=0)
    poses = envs.poses.copy()
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((2, 3), np.nan))
    assert np.array_equal(envs.poses, poses)


def test_vector_env_refuses_a_bad_action_at_an_autoreset_without_skipping_an_episode():
    kw = {"num_envs": 2, "n_agents": 3, "formation": "line", "dt": 0.5}
    envs, twin = FormationVectorEnv(**kw), FormationVectorEnv(**kw)
    zeros = np.zeros((2, 3), np.float32)
    for e in (envs, twin):
        e.reset(seed=0)
        while not e.step(zeros)[2].any():
            pass
    with pytest.raises(ValueError, match="finite"):
        envs.step(np.full((2, 3), np.nan))  # the step that would reset the finished env
    a, b = envs.step(zeros), twin.step(zeros)
    assert np.array_equal(a[0], b[0]) and np.array_equal(envs.poses, twin.poses)


def test_steps_are_counted_so_long_episodes_end_exactly_at_T():

    # 20,000 steps of 0.05: summing dt would leave a sliver step at the end
    env = formation_v0.parallel_env(n_agents=1, formation=np.array([[0.0, 0.0, 0.0]]), arrival_time=1000.0,
                                    collision_radius=0.0)
    env.reset(options={"starts": [[5.0, 0.0, 0.0]]})
    assert step_count(1000.0, 0.05) == 20000 == len(env.remaining_durations())
    steps = 0
    while env.agents:
        _, _, _, _, infos = env.step({"vehicle_0": np.zeros(1)})
        steps += 1
        if steps in (1, 7777, 19999):
            assert infos["vehicle_0"]["time"] == steps * 0.05
    assert steps == 20000 and infos["vehicle_0"]["time"] == 1000.0
    # a remainder of a hair more than dt is folded into the last step, a real one gets a step of its own
    assert step_count(10 * 0.1 + 1e-12, 0.1) == 10 and step_count(1.05, 0.1) == 11 and step_count(1e-6, 0.1) == 1


@pytest.mark.parametrize("dt, k", [(0.01, 26214403), (0.3, 16777218), (1e-6, 16777218), (0.1, 25165824),
                                   (0.001, 32768014), (0.07, 999999937)])
def test_multiples_of_dt_beyond_two_to_the_24_steps_take_no_sliver_step(dt, k):
    # T / dt is k to a few ulps of k, which outgrow the fixed FOLD of 1e-9 beyond 2**24:
    # the episode took one more step, of length 0 or 1e-9 dt
    for t in (k * dt, float(f"{k * dt:.15g}")):
        assert step_count(t, dt) == k
    env = gym.make("dubins_env/Arrival-v0", dt=dt).unwrapped
    if k * dt < 1e9:  # within the supported scale of the flight
        env.reset(seed=0, options={"arrival_time": k * dt})
        durations = env.remaining_durations()
        assert len(durations) == k and durations[-1] > 0.5 * dt


def _twins(make):
    a, b = make(), make()
    a.reset(seed=3)
    b.reset(seed=3)
    return a, b


@pytest.mark.parametrize("make", [
    lambda: formation_v0.parallel_env(n_agents=3, formation="line"),
    lambda: gym.make("dubins_env/Formation-v0", n_agents=3, formation="line").unwrapped,
    lambda: gym.make("dubins_env/Arrival-v0").unwrapped,
], ids=["parallel", "Formation-v0", "Arrival-v0"])
@pytest.mark.parametrize("options", [{"arrival_time": float("nan")}, {"arrival_time": 1e300}, {"slots": np.zeros((2, 2))}])
def test_a_refused_reset_with_a_seed_does_not_reseed(make, options):
    # the seed was applied before the options were checked: the running episode went on
    # unchanged, but every episode after it differed from a twin that never saw the call
    env, twin = _twins(make)
    with pytest.raises(ValueError):
        env.reset(seed=99, options=options)
    assert env.np_random.bit_generator.state == twin.np_random.bit_generator.state
    first, second = env.reset(), twin.reset()
    obs = (lambda o: np.concatenate(list(o.values()))) if isinstance(first[0], dict) else np.asarray
    assert np.array_equal(obs(first[0]), obs(second[0]))


def test_a_refused_arrival_reset_keeps_the_length_drawn_and_the_generator():
    env, twin = _twins(lambda: gym.make("dubins_env/Arrival-v0", dt=0.5).unwrapped)
    for options in ({"arrival_time": 1e300}, {"arrival_time": 6e8}, {"starts": [np.nan, 0.0, 0.0]},
                    {"slots": np.zeros((2, 3))}):
        with pytest.raises(ValueError):
            env.reset(options=options)
        assert env.length_drawn == twin.length_drawn
        assert env.np_random.bit_generator.state == twin.np_random.bit_generator.state
    a, b = env.step(np.zeros(1, np.float32)), twin.step(np.zeros(1, np.float32))
    assert np.array_equal(a[0], b[0]) and a[4]["length_drawn"] == b[4]["length_drawn"]


def test_arrival_v0_takes_a_start_and_a_goal_as_reset_options():
    from planners import feasible_lengths

    env = gym.make("dubins_env/Arrival-v0", arrival_time="min").unwrapped
    env.reset(seed=0, options={"starts": [1.0, 2.0, 0.5], "slots": [[-3.0, 0.0, 2.0]]})
    assert env.poses.tolist() == [[1.0, 2.0, 0.5]] and env.slots.tolist() == [[-3.0, 0.0, 2.0]]
    assert env.arrival_time == feasible_lengths((1.0, 2.0, 0.5), (-3.0, 0.0, 2.0)).lm
    with pytest.raises(ValueError, match="no gap"):
        env.reset(options={"starts": [0.0, 0.0, 0.0], "slots": [10.0, 0.0, 0.0], "arrival_time": "gap"})


def test_episodes_longer_than_the_step_counter_are_refused():
    with pytest.raises(ValueError, match="steps"):
        formation_v0.parallel_env(n_agents=2, formation="line", arrival_time=1e8, dt=0.01).reset(seed=0)
    env = formation_v0.parallel_env(n_agents=2, formation="line")
    env.reset(seed=0)
    before = snapshot(env)
    with pytest.raises(ValueError, match="steps"):
        env.reset(options={"arrival_time": 5e8})
    assert all(np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b for a, b in zip(before, snapshot(env)))


def test_the_oracle_flies_the_envs_own_step_schedule():
    env = formation_v0.parallel_env(scenario="paper-B", dt=0.3)
    env.reset(seed=0)
    d = env.remaining_durations()
    assert len(d) == step_count(env.arrival_time, 0.3) and np.sum(d) == pytest.approx(env.arrival_time)
    env.step({a: np.zeros(1) for a in env.agents})
    assert len(env.remaining_durations()) == len(d) - 1


def test_a_start_region_too_small_for_the_fleet_fails_at_once():
    # refused before a single draw (the message names the capacity), not after a long search
    with pytest.raises(ValueError, match="holds about 84 vehicles"):
        formation_v0.parallel_env(n_agents=90, formation="line").reset(seed=0)
    with pytest.raises(ValueError, match="could not place 82"):  # within the estimate, but the draws jam
        formation_v0.parallel_env(n_agents=82, formation="line").reset(seed=0)


def test_nearest_neighbours_in_blocks_are_those_of_one_pass():
    # memory stays linear in N because rows are taken a block at a time; the answer,
    # ties included, must not depend on the block
    from dubins_env.sim.neighbours import nearest
    rng = np.random.default_rng(4)
    z = rng.normal(size=(3, 400)) + 1j * rng.normal(size=(3, 400))
    z[0, 5] = z[0, 6] = z[0, 7]  # exact ties
    one_pass = nearest(z, 6, block=3 * 400 * 400)
    for block in (1, 999, 3 * 400 * 17):
        assert np.array_equal(nearest(z, 6, block=block), one_pass)
    d = np.abs(z[:, :, None] - z[:, None, :])
    d[:, np.arange(400), np.arange(400)] = np.inf
    assert np.allclose(np.take_along_axis(d, one_pass, axis=2), np.sort(d, axis=2)[:, :, :6])



@pytest.mark.parametrize("kw", [{}, {"feasibility_features": True, "n_neighbours": 3}, {"n_agents": 1}])
def test_observations_follow_the_named_layout_and_its_documented_table(kw):
    from dubins_env.envs import formation_parallel as multiagent
    from dubins_env.task.observations import observation_table

    env = formation_v0.parallel_env(**kw)
    obs, _ = env.reset(seed=1)
    at = env.config.layout
    o = obs["vehicle_0"]
    assert o.shape == (at.size,) == env.observation_space("vehicle_0").shape
    assert o[at.time_to_go] == pytest.approx(env.arrival_time - env.time)
    assert o[at.speed] == pytest.approx(env.speeds[0]) and o[at.radius] == pytest.approx(env.radii[0])
    assert o[at.slot][2:] @ o[at.slot][2:] == pytest.approx(1.0, abs=1e-6)  # sin, cos
    assert at.neighbours.stop - at.neighbours.start == 4 * env.config.k
    assert at.feasibility.stop - at.feasibility.start == (3 if env.config.feasibility_features else 0)
    assert observation_table() in multiagent.__doc__ and "{observation_table}" not in multiagent.__doc__


def test_arrival_times_are_checked_by_one_rule_in_every_env():
    import gymnasium as gym

    for bad in (True, "3", "gap", -1.0, float("nan"), [1.0]):
        with pytest.raises(ValueError, match="arrival_time must be 'min' or 'separated' or a positive finite number"):
            formation_v0.parallel_env(arrival_time=bad)
    for bad in (True, "3", "soon", 0.0, float("inf")):
        with pytest.raises(ValueError, match="arrival_time must be 'random' or 'min' or 'gap' or a positive"):
            gym.make("dubins_env/Arrival-v0", arrival_time=bad)
    env = gym.make("dubins_env/Arrival-v0")
    with pytest.raises(ValueError, match="arrival_time must be"):
        env.reset(seed=0, options={"arrival_time": True})


def test_arrival_v0_computes_the_feasible_set_of_its_problem_once_per_reset(monkeypatch):
    import gymnasium as gym

    import planners.feasible
    from dubins_env.envs import arrival

    calls = []
    real = planners.feasible.feasible_lengths

    def counted(*args, **kw):
        calls.append(args)
        return real(*args, **kw)

    monkeypatch.setattr(arrival, "feasible_lengths", counted)
    monkeypatch.setattr(planners.schedule, "feasible_lengths", counted)
    env = gym.make("dubins_env/Arrival-v0", arrival_time="random")
    for seed in range(5):
        calls.clear()
        env.reset(seed=seed)
        assert len(calls) == 1  # drawn once, and not again for the arrival time


@pytest.mark.parametrize("kw", [{}, {"reward": "shaped", "feasibility_features": True}, {"assignment": "optimal"}])
def test_formation_reset_computes_the_feasible_sets_once(monkeypatch, kw):
    # one batched call gives T (and T_min) and, when they are on, the features and the
    # shaping potential; before, the scalar sets for T were computed a second time (and a
    # third, after the optimal assignment had computed them all)
    import planners.batch
    import planners.feasible
    import planners.schedule
    from dubins_env.task import formation_task as task

    batched, scalar = [], []
    real_batch, real_scalar = planners.batch.feasible_lengths, planners.feasible.feasible_lengths

    def count_batch(*args, **kwargs):
        batched.append(len(args[0]))
        return real_batch(*args, **kwargs)

    def count_scalar(*args, **kwargs):
        scalar.append(args)
        return real_scalar(*args, **kwargs)

    monkeypatch.setattr(task.batch, "feasible_lengths", count_batch)
    monkeypatch.setattr(planners.schedule, "feasible_lengths", count_scalar)
    env = formation_v0.parallel_env(n_agents=4, **kw)
    for seed in range(3):
        batched.clear()
        scalar.clear()
        env.reset(seed=seed)
        # the optimal assignment's N x N sets hold the chosen pairs' sets: no call of its own
        assert batched == ([16] if kw.get("assignment") == "optimal" else [4]) and not scalar
    # and the sets it used are those of the poses: T is the minimum common time of them
    from planners import schedule_arrival
    assert env.arrival_time == pytest.approx(schedule_arrival(env.poses, env.slots).arrival_time, rel=1e-12)


# -- episodes, scores and rewards ----------------------------------------------------------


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


def test_arrival_times_are_recorded_when_vehicles_reach_their_slots():
    env = formation_v0.parallel_env(n_agents=1, formation=np.array([[2.0, 0.0, 0.0]]), arrival_time=3.0)
    env.reset(seed=0, options={"starts": np.array([[0.0, 0.0, 0.0]])})
    while env.agents:
        _, _, _, _, infos = env.step({a: np.zeros(1) for a in env.agents})
    info = infos["vehicle_0"]
    assert info["arrival_times"][0] == pytest.approx(1.9, abs=1e-9)  # first step end within 0.1 of x = 2
    assert info["arrival_spread"] == 0.0 and info["success"] is False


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


def _nearest_by_sorting(z, k):
    """The reference: every pair, sorted by (np.abs distance, index)."""
    e, n = z.shape
    d = np.abs(z[:, None, :] - z[:, :, None])
    d[:, np.arange(n), np.arange(n)] = np.inf
    return np.argsort(d, axis=2, kind="stable")[:, :, :k]


@pytest.mark.parametrize("layout", ["uniform", "lattice", "line", "crowd", "far", "coincident", "offset"])
def test_the_neighbour_grid_of_large_fleets_is_exact_ties_included(layout):
    # fleets from GRID_FROM vehicles look for neighbours on a grid (about N log N); the answer
    # is the one of every pair, nearest first and ties by index, whatever the layout
    from dubins_env.sim.neighbours import GRID_FROM, nearest

    rng = np.random.default_rng(7)
    n = 3 * GRID_FROM
    if layout == "uniform":
        z = rng.uniform(-20, 20, n) + 1j * rng.uniform(-20, 20, n)
    elif layout == "lattice":  # exact ties everywhere
        z = 2.0 * (np.arange(n) % 25 + 1j * (np.arange(n) // 25))
    elif layout == "line":  # a formation line: one cell high
        z = 2.0 * np.arange(n) + 1j * rng.normal(0, 1e-3, n)
    elif layout == "crowd":  # half the fleet within 0.01: the crowded cells are answered from every pair
        z = np.where(np.arange(n) < n // 2, rng.normal(0, 0.01, n), rng.uniform(-50, 50, n)) + 1j * rng.uniform(-1, 1, n)
    elif layout == "far":  # a few vehicles far from the rest: their k-th nearest is beyond the grid's reach
        z = rng.uniform(-10, 10, n) + 1j * rng.uniform(-10, 10, n)
        z[:3] = [30.0, 37.0, 44.0]
    elif layout == "offset":  # far from the origin: binning must not round a vehicle into the wrong cell
        z = 1e7 * (1 + 1j) + rng.uniform(-20, 20, n) + 1j * rng.uniform(-20, 20, n)
    else:
        z = np.zeros(n, complex)
        z[::2] = 1 + 1j
    for k in (1, 3, 5):
        assert np.array_equal(nearest(z[None], k), _nearest_by_sorting(z[None], k)), k


def test_the_neighbour_grid_is_exact_on_clustered_fleets_with_strays():
    # clusters leave strays whose k-th nearest is beyond the 3 x 3 cells: the 5 x 5 cells
    # vouch for those within two cells (a nearer vehicle could lie just outside them at any
    # further distance), the rest are answered from every pair
    from dubins_env.sim.neighbours import nearest

    rng = np.random.default_rng(3)
    for trial in range(60):
        n, m = int(rng.integers(200, 400)), int(rng.integers(1, 20))
        centres = rng.uniform(-50, 50, m) + 1j * rng.uniform(-50, 50, m)
        z = centres[rng.integers(0, m, n)] + rng.normal(0, rng.uniform(0.2, 3), n) + 1j * rng.normal(0, rng.uniform(0.2, 3), n)
        stray = rng.random(n) < 0.05
        z[stray] = rng.uniform(-60, 60, stray.sum()) + 1j * rng.uniform(-60, 60, stray.sum())
        for k in (1, 2, 3, 4):
            assert np.array_equal(nearest(z[None], k), _nearest_by_sorting(z[None], k)), (trial, k)


def _reference_starts(rng, n, region, min_separation, max_tries=200):
    """random_starts as its docstring states it: scalar rng.uniform calls, in their order."""
    xmin, xmax, ymin, ymax = region
    out = []
    for _ in range(max_tries * n + 1000):
        x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
        if any((px - x) ** 2 + (py - y) ** 2 < min_separation**2 for px, py, _ in out):
            continue
        out.append((x, y, rng.uniform(0.0, 2 * math.pi)))
        if len(out) == n:
            return np.array(out)
    raise ValueError("jammed")


@pytest.mark.parametrize("case", [(6, (-5.0, 5.0, -5.0, 5.0), 1.0), (12, (-3.0, 3.0, -2.0, 4.0), 1.0),
                                  (1, (-1.0, 1.0, -1.0, 1.0), 0.0), (8, (-2.0, 2.0, -2.0, 2.0), 1.3),
                                  (11, (-2.0, 2.0, -2.0, 2.0), 1.3), (3, (0.0, 1e-9, 0.0, 1.0), 0.0)])
@pytest.mark.parametrize("bits", [np.random.PCG64, np.random.MT19937])
def test_random_starts_draw_what_scalar_uniform_calls_draw(case, bits):
    """The starts, and where they leave the generator, are those of rng.uniform called one draw
    at a time (the fast path computes the same numbers; a jam raises after the same draws)."""
    from dubins_env.task.scenarios import random_starts

    for seed in range(40):
        mine, theirs = np.random.Generator(bits(seed)), np.random.Generator(bits(seed))
        try:
            got = random_starts(mine, *case, max_tries=20)
        except ValueError:
            got = None
        try:
            want = _reference_starts(theirs, *case, max_tries=20)
        except ValueError:
            want = None
        assert (got is None) == (want is None)
        if got is not None:
            assert got.tobytes() == want.tobytes()
        assert mine.random() == theirs.random()
