"""Every snapping threshold of planners.words, approached from both sides.

A pair is built exactly on a threshold (tangent circles, coincident circles, centres 4r
apart, an arc of 0, pi or 2 pi, a straight of 4r, a heading difference of 0, coincident
poses, a goal straight ahead) and moved off it by +-1e-13 .. 1e-6 radii. For every pair,
every length the feasible set contains, interval ends included, must be built by
``elongate`` as a path that ``verify_path`` accepts, to the stated length tolerance. A
set that jumps inside the snapping window (the words disagreeing about one geometry)
claims lengths no path has, and fails here.
"""
import math
import random

import numpy as np
import pytest

from planners import batch, elongate, feasible_lengths, verify_path
from planners.elongation import SLIVER
from planners.path import advance
from planners.words import SNAP, relative, word_params

TWO_PI = 2.0 * math.pi
OFFSETS = [0.0] + [s * d for d in (1e-13, 1e-12, 1e-11, 3e-11, 1e-10, 3e-10, 1e-9, 1e-7, 1e-6) for s in (1, -1)]
START = (0.0, 0.0, 0.0)


def _end(word, tpq):
    x, y, th = START
    for kind, length in zip(word, tpq):
        x, y, th = advance(x, y, th, kind, length, 1.0)
    return (x, y, th)


def _centre(side):
    return (0.0, 1.0) if side == "L" else (0.0, -1.0)


def _goal_with_centre(cx, cy, b, side):
    s = 1.0 if side == "L" else -1.0
    return (cx + s * math.sin(b), cy - s * math.cos(b), b)


def threshold_goal(kind, rng, offset):
    """A goal (start at the origin, radius 1) on threshold ``kind``, moved off it by ``offset``."""
    b, phi = rng.uniform(0, TWO_PI), rng.uniform(0, TWO_PI)
    if kind[:2] in ("LR", "RL", "LL", "RR"):  # centre distance 2, 0 or 4
        cx, cy = _centre(kind[0])
        d = float(kind[2:]) + offset
        if d < 0.0:
            d, phi = -d, phi + math.pi
        return _goal_with_centre(cx + d * math.cos(phi), cy + d * math.sin(phi), b, kind[1])
    if kind in ("t=0", "t=pi", "t=2pi", "q=0", "q=pi", "q=2pi", "p=4"):
        word = rng.choice(["LSL", "RSR", "LSR", "RSL"])
        tpq = [rng.uniform(0.1, 3.0) for _ in range(3)]
        value = {"0": 0.0, "pi": math.pi, "2pi": TWO_PI, "4": 4.0}[kind[2:]] + offset
        tpq["tpq".index(kind[0])] = abs(value)
        return _end(word, tpq)
    if kind == "heading":
        r = rng.uniform(0.0, 4.0)
        return (r * math.cos(phi), r * math.sin(phi), offset)
    if kind == "coincident":
        return (offset * math.cos(phi), offset * math.sin(phi), rng.choice([0.0, offset, b]))
    if kind == "ahead":
        return (rng.uniform(0.01, 5.0), offset, rng.choice([0.0, offset]))
    raise KeyError(kind)


KINDS = ["LR2", "RL2", "LL0", "RR0", "LL4", "RR4", "t=0", "t=pi", "t=2pi", "q=0", "q=pi", "q=2pi", "p=4",
         "heading", "coincident", "ahead"]


def _lengths(fs, n=5):
    out = []
    for lo, hi in fs.intervals:
        top = hi if math.isfinite(hi) else lo + 8.0
        out += [lo, top] + list(np.linspace(lo, top, n)[1:-1])
    return out


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", [0, 1])
def test_every_length_of_the_set_is_built_on_both_sides_of_every_threshold(kind, seed):
    for offset in OFFSETS:
        goal = threshold_goal(kind, random.Random(seed), offset)
        fs = feasible_lengths(START, goal)
        for s in _lengths(fs):
            path = elongate(START, goal, s)
            verify_path(path, START, goal, 1.0, length=s)
            sliver = fs.lm < s < fs.l1 and fs.l1 - fs.lm <= SLIVER
            assert abs(path.length - s) <= (SNAP if sliver else 1e-12 * max(s, 1.0)), (kind, offset, goal, s, fs)


def test_the_reported_near_tangent_pair_keeps_its_gap():
    # the start's left circle and the goal's right circle overlap by ~2.4e-11 radii: the
    # LR path (straight snapped to 0) is the shortest, and nothing between lm and l2 but a
    # sliver at lm can be flown; the set used to be [lm, inf) and elongate failed on most of it
    start, goal = (0.0, 0.0, -2.038507342997728), (-1.3828723841672874, -0.44530098404797097, 2.640165557267462)
    fs = feasible_lengths(start, goal)
    assert fs.has_gap and fs.l1 - fs.lm < 1e-9 and fs.l2 == pytest.approx(7.73132767617, abs=1e-9)
    assert fs.l2 - 0.01 not in fs
    for s in np.linspace(fs.l2, fs.l2 + 7.0, 50).tolist() + [fs.lm, fs.l1]:
        verify_path(elongate(start, goal, s), start, goal, 1.0, length=s)


def test_the_goal_is_snapped_to_exact_tangency_for_every_word():
    # within SNAP of tangency every word sees exactly tangent circles: the LSR straight is 0
    # and the short LRL is the same L-R path (its last arc 0), on both sides of tangency
    rng = random.Random(3)
    for offset in (-0.9 * SNAP, -1e-12, 1e-12, 0.9 * SNAP):
        X, Y, b = relative(START, threshold_goal("LR2", rng, offset), 1.0)
        words = word_params(X, Y, b)
        sb, cb = math.sin(b), math.cos(b)
        assert math.hypot(X + sb, Y - cb - 1.0) == pytest.approx(2.0, abs=1e-15)
        assert words["LSR"][1] == 0.0
        assert min(sum(words["LRL+"]), sum(words["LRL-"])) == pytest.approx(sum(words["LSR"]), abs=1e-12)


def test_batch_snaps_the_same_way():
    rng = random.Random(5)
    goals = [threshold_goal(kind, rng, offset) for kind in KINDS for offset in OFFSETS]
    fb = batch.feasible_lengths(np.zeros((len(goals), 3)), np.array(goals), np.ones(len(goals)))
    for i, goal in enumerate(goals):
        fs = feasible_lengths(START, goal)
        assert fb.lm[i] == pytest.approx(fs.lm, rel=1e-9, abs=1e-9), goal
        assert bool(np.isfinite(fb.first_hi[i])) == fs.has_gap, (goal, fs)
        if fs.has_gap:
            assert fb.first_hi[i] == pytest.approx(fs.intervals[0][1], rel=1e-9, abs=1e-9), (goal, fs)
            assert fb.second_lo[i] == pytest.approx(fs.intervals[1][0], rel=1e-9, abs=1e-9), (goal, fs)


def test_a_sliver_first_interval_is_built_to_snap():
    # the goal's right circle 3e-10 radii from the start's: [lm, l1] is 1e-11 wide, below
    # what the snapped words resolve; every length of it is built to SNAP, and verified
    goal = (0.2727447696768694, -0.03791357426529174, 6.0069404902946655)
    fs = feasible_lengths(START, goal)
    assert fs.has_gap and 0.0 < fs.l1 - fs.lm <= SLIVER
    for s in np.linspace(fs.lm, fs.l1, 7):
        path = elongate(START, goal, float(s))
        verify_path(path, START, goal, 1.0, length=float(s))
        assert abs(path.length - s) <= SNAP
