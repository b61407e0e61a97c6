"""planners.kinematics' step schedule (step_count, last_duration, step_durations) as the envs fly it."""
import gymnasium as gym
import numpy as np
import pytest

from dubins_env import formation_v0  # (importing dubins_env registers the Gymnasium ids)
from planners.kinematics import step_count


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


def test_the_oracle_flies_the_envs_own_step_schedule():
    env = formation_v0.parallel_env(scenario="paper-B", dt=0.3)
    env.reset(seed=0)
    d = env.remaining_durations()
    assert len(d) == step_count(env.arrival_time, 0.3) and np.sum(d) == pytest.approx(env.arrival_time)
    env.step({a: np.zeros(1) for a in env.agents})
    assert len(env.remaining_durations()) == len(d) - 1
