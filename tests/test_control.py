import math

import numpy as np
import pytest

from dubins_env.baselines.control import (
    SERIES_BELOW,
    chord_derivative,
    end_jacobian,
    rollout,
    shoot,
    turn_command,
)
from dubins_env.sim.fleet import Fleet
from planners import Path, Segment, shortest_path


def test_turn_command_matches_the_path_heading_change():
    path = Path((0, 0, 0), 1.0, [Segment("L", 0.02, 1.0), Segment("S", 0.03, math.inf)])
    assert turn_command(path, 0.05) == pytest.approx(0.02 / 0.05)
    path = shortest_path((0, 0, 0), (0, -2, math.pi))  # a right semicircle
    assert turn_command(path, 0.1) == pytest.approx(-1.0)


def test_rollout_flies_what_the_env_flies():
    rng = np.random.default_rng(1)
    durations = np.array([0.1] * 9 + [0.04])
    commands = rng.uniform(-1, 1, 10)
    commands[3] = 0.0  # a straight
    fleet = Fleet(1, 1, 0.1, 0.1, 0.1, 1.5, 0.7)
    fleet.poses[0, 0] = (0.3, -0.2, 2.0)
    z, theta, *_ = rollout((0.3, -0.2, 2.0), 1.5, 0.7, commands, durations)
    for k, (u, d) in enumerate(zip(commands, durations)):
        fleet.integrate(np.array([[u]]), np.array([d]))
        assert fleet.poses[0, 0, :2] == pytest.approx((z[k + 1].real, z[k + 1].imag), abs=1e-13)
        assert math.remainder(fleet.poses[0, 0, 2] - theta[k + 1], 2 * math.pi) == pytest.approx(0.0, abs=1e-13)


@pytest.mark.parametrize(
    "phi", [0.0, 1e-9, 1e-6, 1e-3, 0.05, 2 * SERIES_BELOW - 1e-9, 2 * SERIES_BELOW, 0.5, 3.0, -0.7]
)
def test_the_chord_derivative_agrees_with_a_central_difference(phi):
    # chord(phi) = ds sin(phi / 2) / (phi / 2), differentiated in extended precision
    ds = 0.37

    def chord(p):
        h = np.longdouble(p) / 2
        return np.longdouble(ds) * (np.sin(h) / h if h != 0 else np.longdouble(1))

    step = np.longdouble(1e-6)
    want = float((chord(np.longdouble(phi) + step) - chord(np.longdouble(phi) - step)) / (2 * step))
    got = float(chord_derivative(np.array([ds]), np.array([phi]))[0])
    assert got == pytest.approx(want, rel=1e-6, abs=1e-12)


def test_the_end_jacobian_agrees_with_finite_differences_of_the_rollout():
    rng = np.random.default_rng(2)
    durations = np.full(12, 0.1)
    u = rng.uniform(-1, 1, 12)
    u[[2, 7]] = [0.0, 1e-7]  # a straight and a near-straight: the small-angle branch
    v, r = 1.0, 0.8
    z, theta, ds, phi, chords, mid = rollout((0.0, 0.0, 0.5), v, r, u, durations)
    jac = end_jacobian(z, ds, phi, chords, mid) * ds / r  # d(end)/d(u_k)
    for k in range(12):
        e = np.zeros(12)
        e[k] = 1e-6
        zp = rollout((0.0, 0.0, 0.5), v, r, u + e, durations)[0][-1]
        zm = rollout((0.0, 0.0, 0.5), v, r, u - e, durations)[0][-1]
        assert jac[k] == pytest.approx((zp - zm) / 2e-6, rel=1e-6, abs=1e-9)


def test_shoot_lands_on_a_reachable_target_exactly():
    rng = np.random.default_rng(0)
    durations = np.full(30, 0.05)
    truth = rng.uniform(-0.9, 0.9, 30)
    z, theta, *_ = rollout((0.0, 0.0, 0.0), 1.0, 1.0, truth, durations)
    target = (z[-1].real, z[-1].imag, theta[-1])
    u, miss = shoot((0.0, 0.0, 0.0), target, 1.0, 1.0, durations, np.zeros(30))
    assert miss < 1e-10 and np.all(np.abs(u) <= 1.0)


def test_shoot_never_raises_linalg_errors():
    # one long step left: three residuals, one command (the normal matrix is singular)
    u, miss = shoot((0.0, 0.0, 0.0), (3.0, 4.0, 1.0), 1.0, 1.0, np.array([9.0]), np.array([0.0]))
    assert u.shape == (1,) and -1 <= u[0] <= 1 and np.isfinite(miss)
