"""task.formation_task: resets that check everything before anything changes, episode ends, scores and rewards."""

import math

import gymnasium as gym
import numpy as np
import pytest

from dubins_env import formation_v0  # (importing dubins_env registers the Gymnasium ids)
from planners import feasible_lengths
from planners.kinematics import step_count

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
    return (
        env.poses.copy(),
        env.slots.copy(),
        env.time,
        env.arrival_time,
        env.min_common_time,
        env.np_random.bit_generator.state,
        env.state().copy(),
    )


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


def test_episodes_longer_than_the_step_counter_are_refused():
    with pytest.raises(ValueError, match="steps"):
        formation_v0.parallel_env(n_agents=2, formation="line", arrival_time=1e8, dt=0.01).reset(seed=0)
    env = formation_v0.parallel_env(n_agents=2, formation="line")
    env.reset(seed=0)
    before = snapshot(env)
    with pytest.raises(ValueError, match="steps"):
        env.reset(options={"arrival_time": 5e8})
    assert all(np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b for a, b in zip(before, snapshot(env)))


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
    env = formation_v0.parallel_env(
        n_agents=3, formation="line", collision_radius=0.0, radius=[1.0, 2.0, 0.5], heading_weight=weight
    )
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
