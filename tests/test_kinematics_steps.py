"""planners.kinematics' step schedule (step_count, last_duration, step_durations) as the envs fly it."""

import gymnasium as gym
import numpy as np
import pytest

from dubins_env import formation_v0  # (importing dubins_env registers the Gymnasium ids)
from planners.kinematics import last_duration, step_count


def skip_ahead(env, steps):
    """Put a single env's running episode ``steps`` steps in, as if it had flown them (poses
    aside): the fleet's step count, and its time, ``steps * dt``."""
    fleet = env.task.fleet
    fleet.steps[0] = steps
    fleet.time[0] = steps * env.dt


def test_steps_are_counted_so_long_episodes_end_exactly_at_T():
    # 20,000 steps of 0.05: summing dt would leave a sliver step at the end (and be off k * dt from step 6 on)
    env = formation_v0.parallel_env(
        n_agents=1, formation=np.array([[0.0, 0.0, 0.0]]), arrival_time=1000.0, collision_radius=0.0
    )
    env.reset(options={"starts": [[5.0, 0.0, 0.0]]})
    assert step_count(1000.0, 0.05) == 20000 == len(env.remaining_durations())
    for steps in range(1, 1001):  # every step ends at k * dt exactly
        _, _, terms, _, infos = env.step({"vehicle_0": np.zeros(1)})
        assert infos["vehicle_0"]["time"] == steps * 0.05 and not terms["vehicle_0"]
    skip_ahead(env, 19998)  # and the last two steps of the 20,000
    assert env.remaining_durations().tolist() == [0.05, last_duration(1000.0, 0.05, 20000)]
    _, _, terms, _, infos = env.step({"vehicle_0": np.zeros(1)})
    assert infos["vehicle_0"]["time"] == 19999 * 0.05 and not terms["vehicle_0"]
    _, _, terms, _, infos = env.step({"vehicle_0": np.zeros(1)})
    assert terms["vehicle_0"] and not env.agents and infos["vehicle_0"]["time"] == 1000.0
    # a remainder of a hair more than dt is folded into the last step, a real one gets a step of its own
    assert step_count(10 * 0.1 + 1e-12, 0.1) == 10 and step_count(1.05, 0.1) == 11 and step_count(1e-6, 0.1) == 1


@pytest.mark.parametrize(
    "dt, k",
    [(0.01, 26214403), (0.3, 16777218), (1e-6, 16777218), (0.1, 25165824), (0.001, 32768014), (0.07, 999999937)],
)
def test_multiples_of_dt_beyond_two_to_the_24_steps_take_no_sliver_step(dt, k):
    # T / dt is k to a few ulps of k, which outgrow the fixed FOLD of 1e-9 beyond 2**24:
    # the episode took one more step, of length 0 or 1e-9 dt
    for t in (k * dt, float(f"{k * dt:.15g}")):
        assert step_count(t, dt) == k and last_duration(t, dt, k) > 0.5 * dt
    env = gym.make("dubins_env/Arrival-v0", dt=dt).unwrapped
    if k * dt < 1e9:  # within the supported scale of the flight
        env.reset(seed=0, options={"arrival_time": k * dt})
        # the schedule's end, not its k durations (8 GB for the last case): the env flies the last two steps
        skip_ahead(env, k - 2)
        durations = env.remaining_durations()
        assert len(durations) == 2 and durations[0] == dt and durations[-1] > 0.5 * dt
        _, _, term, _, info = env.step(np.zeros(1, np.float32))
        assert info["time"] == (k - 1) * dt and not term
        _, _, term, _, info = env.step(np.zeros(1, np.float32))
        assert info["time"] == k * dt and term


def test_the_oracle_flies_the_envs_own_step_schedule():
    env = formation_v0.parallel_env(scenario="paper-B", dt=0.3)
    env.reset(seed=0)
    d = env.remaining_durations()
    assert len(d) == step_count(env.arrival_time, 0.3) and np.sum(d) == pytest.approx(env.arrival_time)
    env.step({a: np.zeros(1) for a in env.agents})
    assert len(env.remaining_durations()) == len(d) - 1
