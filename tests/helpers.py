"""Strategies and independent geometry shared by the tests."""

import math

from hypothesis import strategies as st

coord = st.floats(-8.0, 8.0, allow_nan=False)
angle = st.floats(-7.0, 7.0, allow_nan=False)
poses = st.tuples(coord, coord, angle)


@st.composite
def pose_pairs(draw):
    """Start/goal pairs; half of them close together, where the feasible set has gaps."""
    start = draw(poses)
    if draw(st.booleans()):
        near = st.floats(-2.0, 2.0, allow_nan=False)
        goal = (start[0] + draw(near), start[1] + draw(near), draw(angle))
    else:
        goal = draw(poses)
    return start, goal


def left_arc_goal(start, angle_, radius=1.0):
    """The pose reached by a left arc of `angle_` radians from `start` (computed independently)."""
    x, y, th = start
    cx, cy = x - radius * math.sin(th), y + radius * math.cos(th)
    th2 = th + angle_
    return (cx + radius * math.sin(th2), cy - radius * math.cos(th2), th2)


def right_arc_goal(start, angle_, radius=1.0):
    x, y, th = start
    cx, cy = x + radius * math.sin(th), y - radius * math.cos(th)
    th2 = th - angle_
    return (cx - radius * math.sin(th2), cy + radius * math.cos(th2), th2)


def twins(make):
    """Two envs from ``make()``, each reset with seed 3: one to be tried, one to compare with."""
    a, b = make(), make()
    a.reset(seed=3)
    b.reset(seed=3)
    return a, b
