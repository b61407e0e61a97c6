"""sim.fleet: the batched simulation core, exact arc integration, the frame features and the arrival record."""

import math

import numpy as np
import pytest

from dubins_env import formation_v0
from dubins_env.sim.fleet import Fleet


@pytest.mark.parametrize("dt", [0.05, 0.3, 1.7])
@pytest.mark.parametrize("u", [1.0, -0.4, 0.0])
def test_constant_command_flies_the_analytic_arc(dt, u):
    speeds, radii = np.array([1.0, 2.5]), np.array([1.0, 3.0])
    env = formation_v0.parallel_env(
        n_agents=2, formation="line", speed=speeds, radius=radii, arrival_time=40.0, collision_radius=0.0
    )
    env.reset(seed=1)
    start = np.array(env.poses)
    steps = 0
    while env.agents and steps < 20:
        env.step({a: np.array([u], np.float32) for a in env.agents})
        steps += 1
    t = env.time
    u32 = float(np.float32(u))  # the command as the action space carries it
    for i in range(2):
        x0, y0, th0 = start[i]
        k = u32 / radii[i]
        s = speeds[i] * t
        if k == 0:
            want = (x0 + s * math.cos(th0), y0 + s * math.sin(th0))
        else:
            want = (x0 + (math.sin(th0 + k * s) - math.sin(th0)) / k, y0 - (math.cos(th0 + k * s) - math.cos(th0)) / k)
        assert env.poses[i, :2] == pytest.approx(want, abs=1e-9)
        assert abs(math.remainder(env.poses[i, 2] - (th0 + k * s), 2 * math.pi)) < 1e-9
        assert -math.pi <= env.poses[i, 2] < math.pi


def test_long_flights_do_not_drift_and_headings_stay_wrapped():
    fleet = Fleet(1, 1, 0.05, 0.1, 0.1)
    fleet.poses[0, 0] = (3.0, -2.0, 0.5)
    u, d = np.ones((1, 1)), np.full(1, 0.05)
    for _ in range(20000):  # 1,000 rad, about 160 turns; within 1e-14 a step (the rounding is about 1.5e-16)
        fleet.integrate(u, d)
    th = 0.5 + 0.05 * 20000
    cx, cy = 3.0 - math.sin(0.5), -2.0 + math.cos(0.5)
    assert fleet.poses[0, 0, :2] == pytest.approx((cx + math.sin(th), cy - math.cos(th)), abs=2e-10)
    assert -math.pi <= fleet.poses[0, 0, 2] < math.pi


@pytest.mark.parametrize("n, k", [(1, 3), (2, 1), (6, 0), (6, 3), (6, 5), (12, 3), (40, 2)])
def test_frame_features_match_a_plain_loop(n, k):
    rng = np.random.default_rng(n * 10 + k)
    fleet = Fleet(3, n, 0.1, 0.1, 0.1)
    fleet.poses[:] = np.concatenate([rng.uniform(-5, 5, (3, n, 2)), rng.uniform(-math.pi, math.pi, (3, n, 1))], -1)
    for e in range(3):
        fleet.place_slots(e, np.concatenate([rng.uniform(-5, 5, (n, 2)), rng.uniform(-3, 3, (n, 1))], -1))
    k = min(k, n - 1)
    got = fleet.frame_features(k)
    assert got.shape == (3, n, 4 * (k + 1))

    def seen(me, other):  # position and heading of `other` in the frame of `me`
        dx, dy = other[0] - me[0], other[1] - me[1]
        c, s = math.cos(me[2]), math.sin(me[2])
        return [c * dx + s * dy, -s * dx + c * dy, math.sin(other[2] - me[2]), math.cos(other[2] - me[2])]

    for e in range(3):
        p = fleet.poses[e]
        for i in range(n):
            others = sorted((math.dist(p[i, :2], p[j, :2]), j) for j in range(n) if j != i)[:k]
            want = seen(p[i], fleet.slots[e, i]) + [v for _, j in others for v in seen(p[i], p[j])]
            assert got[e, i] == pytest.approx(want, abs=1e-12)


def test_arrival_times_are_recorded_when_vehicles_reach_their_slots():
    env = formation_v0.parallel_env(n_agents=1, formation=np.array([[2.0, 0.0, 0.0]]), arrival_time=3.0)
    env.reset(seed=0, options={"starts": np.array([[0.0, 0.0, 0.0]])})
    while env.agents:
        _, _, _, _, infos = env.step({a: np.zeros(1) for a in env.agents})
    info = infos["vehicle_0"]
    assert info["arrival_times"][0] == pytest.approx(1.9, abs=1e-9)  # first step end within 0.1 of x = 2
    assert info["arrival_spread"] == 0.0 and info["success"] is False
