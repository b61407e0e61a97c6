"""planners.kinematics: one heading range, [-pi, pi), and the steps that paths take."""

import math

import numpy as np
import pytest

from planners import Path, Segment
from planners.kinematics import (
    SMALL,
    advance,
    straight_step,
    wrap_angle,
    wrap_angles,
    wrap_exact,
)

PI = math.pi
TWO_PI = 2.0 * math.pi
ANGLES = [
    0.0,
    -0.0,
    PI,
    -PI,
    TWO_PI,
    -TWO_PI,
    3 * PI,
    -3 * PI,
    1e6,
    -1e6,
    1e4,
    5e-324,
    -5e-324,
    1e-300,
    -1e-300,
    1e-12,
    math.nextafter(PI, math.inf),
    math.nextafter(PI, 0.0),
    math.nextafter(-PI, 0.0),
    7.0,
    -7.0,
    2.5,
]


def _edges():
    """Angles on and a few ulps around every multiple of pi up to 2000 pi, and random ones."""
    k = np.arange(-2000, 2001)
    out = []
    for base in (k * PI, k * TWO_PI, (k + 0.5) * TWO_PI):
        up, down = base.copy(), base.copy()
        out.append(base)
        for _ in range(6):
            up, down = np.nextafter(up, np.inf), np.nextafter(down, -np.inf)
            out += [up, down]
    rng = np.random.default_rng(0)
    out += [
        rng.uniform(-20, 20, 20000),
        rng.uniform(-1e4, 1e4, 20000),
        10.0 ** rng.uniform(-320, 8, 20000) * rng.choice([-1.0, 1.0], 20000),
    ]
    return np.concatenate(out)


def _bits(a):
    return np.asarray(a, dtype=float).view(np.int64)


def test_wrap_angle_is_in_minus_pi_to_pi_and_is_the_ieee_remainder_but_at_plus_pi():
    for theta in ANGLES + _edges().tolist():
        got = wrap_angle(theta)
        assert -PI <= got < PI, theta
        want = math.remainder(theta, TWO_PI)
        if want == PI:
            assert got == -PI, theta
        else:  # the same double, the sign of a zero included
            assert math.copysign(1.0, got) == math.copysign(1.0, want) and got == want, theta
    assert wrap_angle(PI) == -PI and wrap_angle(-PI) == -PI and wrap_angle(3 * PI) == -PI


def test_wrap_angle_leaves_an_angle_inside_the_range_as_it_is():
    for theta in (0.0, -0.0, 1e-300, -1e-300, 1.0, -3.0, math.nextafter(PI, 0.0), -PI):
        assert _bits(wrap_angle(theta)) == _bits(theta)


@pytest.mark.parametrize("size", [SMALL - 1, SMALL, 1000])
def test_wrap_angles_is_in_the_range_and_is_the_old_formula_to_the_bit(size):
    # below SMALL entries one remainder over the array, from SMALL on the remainder only
    # where theta + pi is outside [0, 2 pi): both must be the formula the env always used
    angles = np.resize(np.array(ANGLES), size)
    got = wrap_angles(angles)
    assert np.all((got >= -PI) & (got < PI))
    assert np.array_equal(_bits(got), _bits(np.remainder(angles + PI, TWO_PI) - PI))
    rng = np.random.default_rng(size)
    wide = np.concatenate([rng.uniform(-PI, PI, size), rng.uniform(-50, 50, size), _edges()[:size]])
    for arr in (wide[:size], wide):  # below and above SMALL
        assert np.array_equal(_bits(wrap_angles(arr)), _bits(np.remainder(arr + PI, TWO_PI) - PI))
    inside = rng.uniform(-PI, PI, (3, size))  # no angle outside: the passes alone, shape kept
    assert np.array_equal(_bits(wrap_angles(inside)), _bits(np.remainder(inside + PI, TWO_PI) - PI))


def test_wrap_angles_rounds_as_its_docstring_says():
    # what the module docstring warns of: just below -pi, theta + pi is -1 ulp and its
    # remainder rounds to 2 pi, so the env's wrap gives +pi; the exact wrap does not
    below = np.nextafter(-PI, -np.inf)
    assert wrap_angles(np.array([below]))[0] == PI
    assert wrap_exact(np.array([below]))[0] == wrap_angle(below) == math.remainder(below, TWO_PI) < PI
    assert wrap_angles(np.array([1e-20]))[0] == 0.0 and wrap_exact(np.array([1e-20]))[0] == 1e-20


def test_wrap_exact_is_wrap_angle_to_the_bit():
    angles = np.concatenate([ANGLES, _edges(), [2**25 * TWO_PI, -(2**25) * TWO_PI * 1.5, 1e300, np.nan]])
    got = wrap_exact(angles)
    want = np.array([wrap_angle(v) for v in angles.tolist()])
    assert np.array_equal(_bits(got), _bits(want))  # NaN too: the same NaN passes through
    assert np.all((got[:-1] >= -PI) & (got[:-1] < PI))
    assert wrap_exact(np.zeros((2, 3))).shape == (2, 3) and _bits(wrap_exact(-0.0)) == _bits(-0.0)
    with pytest.raises(ValueError):  # as math.remainder does
        wrap_exact(np.array([1.0, np.inf]))


def test_straight_step_is_the_step_of_advance_and_of_pose_at():
    # a straight is x + ds cos(theta): the chord form at a zero turn rounds differently for
    # about a quarter of all lengths, so Path.pose_at must not take it for straights
    rng = np.random.default_rng(3)
    for _ in range(200):
        x, y, th = rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-PI, PI)
        length = float(rng.uniform(0, 10))
        assert advance(x, y, th, "S", length, math.inf) == straight_step(x, y, th, length)
        line = Path((x, y, th), 1.0, (Segment("S", length, math.inf),))
        assert tuple(line.pose_at(length)) == tuple(line.end) == straight_step(x, y, th, length)
        path = Path((x, y, th), 1.0, (Segment("L", 1.0, 1.0), Segment("S", length, math.inf)))
        s = 1.0 + 0.5 * length
        knot = path.pose_at(1.0)  # the straight's start, and its length so far as pose_at takes it
        assert tuple(path.pose_at(s)) == straight_step(knot.x, knot.y, knot.theta, s - 1.0)


def test_path_headings_are_in_the_range():
    # an arc of exactly pi from heading 0 ends on pi: the one range makes that -pi
    path = Path((0.0, 0.0, 0.0), 1.0, (Segment("L", PI, 1.0),))
    assert path.end.theta == -PI
    sampled = Path(
        (0.0, 0.0, 3.0), 0.5, (Segment("L", 9.0, 0.5), Segment("S", 1.0, math.inf), Segment("R", 7.0, 0.5))
    ).sample(0.01)
    assert np.all((sampled[:, 2] >= -PI) & (sampled[:, 2] < PI))


def test_arc_rollout_is_the_arc_step_summed():
    from planners.kinematics import arc_rollout, arc_step

    rng = np.random.default_rng(4)
    ds = rng.uniform(0.0, 0.2, 300)
    phi = rng.uniform(-0.3, 0.3, 300)
    phi[::7] = 0.0  # straights among the arcs
    z, heading, chords, mid = arc_rollout(1.5, -2.0, 0.3, ds, phi)
    assert z.shape == heading.shape == (301,) and chords.shape == mid.shape == (300,)
    assert z[0] == complex(1.5, -2.0) and heading[0] == 0.3
    x, y, th = 1.5, -2.0, 0.3
    for k in range(300):  # one step at a time, as the env flies
        x, y, th = arc_step(x, y, th, ds[k], 0.5 * phi[k])
        assert abs(z[k + 1] - complex(x, y)) < 1e-12 and abs(heading[k + 1] - th) < 1e-12
    assert np.allclose(np.abs(np.diff(z)), chords, rtol=0, atol=1e-13)  # differences of a running sum near 30
