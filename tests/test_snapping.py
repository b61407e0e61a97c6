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
from planners.kinematics import advance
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
    if kind in ("LL0x", "RR0x"):
        # near-coincident same-side circles, offset across the line of the start's centres:
        # the goal's circle is then also within a hair of tangent to the start's other one
        phi = rng.choice([0.0, math.pi]) + rng.uniform(-1.0, 1.0) * 1e-9
        kind = kind[:3]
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


KINDS = [
    "LR2",
    "RL2",
    "LL0",
    "RR0",
    "LL0x",
    "RR0x",
    "LL4",
    "RR4",
    "t=0",
    "t=pi",
    "t=2pi",
    "q=0",
    "q=pi",
    "q=2pi",
    "p=4",
    "heading",
    "coincident",
    "ahead",
]


def _lengths(fs, n=5):
    out = []
    for lo, hi in fs.intervals:
        top = hi if math.isfinite(hi) else lo + 8.0
        out += [lo, top] + list(np.linspace(lo, top, n)[1:-1])
    return out


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", [0, 1, 2])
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


# The shortest path plus a full loop, seen as a CCC solution. Where the goal's circle is a
# hair (2e-10 .. 1e-6 radii, outside the snapping window) from the start's same-side
# circle and tangent to its other one, a "short" CCC solution is the shortest path with a
# zero arc turned into 2 pi: taken for l1 it closed the gap, the set read [lm, inf) and
# almost nothing in (lm, l2) could be flown (found by a stage-removal search of elongate).
LOOP_PAIRS = [
    ((0.0, 0.0, 0.0), (1.821019204360302, -2.8269759127886176, -1.9970778458944392), 2.0),
    (
        (1.1105144316227715, -2.879327059691785, -0.27060161002831196),
        (1.959779419771381, -1.1024949471120362, 2.520463498140702),
        1.0,
    ),
    ((0.0, 0.0, 0.0), (0.25667720437349806, 1.9664971872325436, 2.8820100056254465), 1.0),
]


@pytest.mark.parametrize("start, goal, r", LOOP_PAIRS)
def test_a_loop_of_the_shortest_path_does_not_close_the_gap(start, goal, r):
    fs = feasible_lengths(start, goal, r)
    assert fs.has_gap and fs.l1 - fs.lm <= SLIVER * r, fs
    assert 0.5 * (fs.lm + fs.l2) not in fs
    for s in [fs.lm, fs.l1] + np.linspace(fs.l2, fs.l2 + 7.0 * r, 8).tolist():
        verify_path(elongate(start, goal, s, r), start, goal, r, length=s)
    fb = batch.feasible_lengths(np.array([start]), np.array([goal]), r)
    assert fb.first_hi[0] == pytest.approx(fs.l1, rel=1e-12) and fb.second_lo[0] == pytest.approx(fs.l2, rel=1e-12)


def test_a_genuine_ccc_of_length_lm_plus_2pi_is_not_a_loop():
    # near-tangent LR circles (6e-9 radii apart): RLR's long solution R(pi/2) L(3pi/2) R(pi)
    # has length lm + 2 pi to 5e-10 but no arc of ~0; it is no loop of the shortest path,
    # and the gap up to l2 ~ lm + 2 pi stays (taking it for one put l2 at lm + 6e-9 and
    # claimed lengths such as lm + 1 that no path has)
    goal = (2.000000004746933, 1.9999999983497672, 0.0)
    fs = feasible_lengths(START, goal)
    assert fs.has_gap and fs.l2 > fs.lm + 5.0 and fs.lm + 1.0 not in fs
    for s in (fs.lm, fs.l1, fs.l2, fs.l2 + 1.0):
        verify_path(elongate(START, goal, s), START, goal, 1.0, length=s)


@pytest.mark.parametrize(
    "goal",
    [
        (-0.9887539282295018, 1.1495516791315585, 4.562274143200443),
        (-0.8895388323317742, 1.456861469220204, 4.2379252631862645),
    ],
)
def test_l1_equal_to_l2_leaves_no_gap(goal):
    # an LSL arc 1e-8 short of pi (just outside O1): the paths that set l1 (RLR, last arc
    # 0) and l2 (RSL, straight 0) are twins, so [lm, l1] U [l2, inf) is [lm, inf); it was
    # read as an isolated lm and every length in (lm, l2) was refused, though each is flown
    fs = feasible_lengths(START, goal)
    assert fs.intervals == ((fs.lm, math.inf),)
    for s in np.linspace(fs.lm, fs.l2, 7):
        verify_path(elongate(START, goal, float(s)), START, goal, 1.0, length=float(s))


@pytest.mark.parametrize(
    "goal",
    [
        (0.08185064892934207, -1.9966446062926115, 3.223534972725626),
        (0.4613685205008793, 1.8872085933395748, 2.6620555713151273),
    ],
)
def test_two_pairs_near_tangent_at_once_are_made_tangent_together(goal):
    # both cross pairs (LR and RL) within the window: projecting onto one undid the other
    # (left 9e-12 off), the words disagreed, and a first interval of 1e-10 was not flown
    X, Y, b = relative(START, goal, 1.0)
    sb, cb = math.sin(b), math.cos(b)
    assert math.hypot(X + sb, Y - cb - 1.0) == pytest.approx(2.0, abs=1e-15)
    assert math.hypot(X - sb, Y + cb + 1.0) == pytest.approx(2.0, abs=1e-15)
    X0, Y0, _ = relative(START, goal, 1.0, snap=0.0)
    assert 0.0 < math.hypot(X - X0, Y - Y0) < 3 * SNAP
    fs = feasible_lengths(START, goal)
    for s in _lengths(fs):
        verify_path(elongate(START, goal, s), START, goal, 1.0, length=s)
    fb = batch.feasible_lengths(np.array([START]), np.array([goal]), 1.0)
    assert (fb.lm[0], fb.first_hi[0], fb.second_lo[0]) == pytest.approx((fs.lm, fs.l1, fs.l2), rel=1e-12)


def test_a_goal_near_both_start_circles_goes_onto_the_nearer_for_a_pair_and_its_mirror():
    # 1e-10 from the start, heading 1e-10 off: ~SNAP from both start circles; it went onto
    # the left one first, an arc of 1e-10 for the pair and a loop for its mirror image
    goal, mirror = (0.0, 1e-10, 1e-10), (0.0, -1e-10, -1e-10)
    a, b = feasible_lengths(START, goal), feasible_lengths(START, mirror)
    assert len(a.intervals) == len(b.intervals) == 2
    for (lo, hi), (lo2, hi2) in zip(a.intervals, b.intervals):
        assert lo2 == pytest.approx(lo, abs=1e-15) and hi2 == pytest.approx(hi, abs=1e-15)
    fb = batch.feasible_lengths(np.zeros((2, 3)), np.array([goal, mirror]), 1.0)
    assert fb.lm == pytest.approx([a.lm, b.lm], abs=1e-15)


@pytest.mark.parametrize("delta", [1e-7, 6e-8, 3e-8, 1e-8, 1e-9, 0.0, -1e-9, -1e-8, -6e-8, -1e-7])
def test_lengths_next_to_a_ccc_born_at_centres_4r_apart_are_built(delta):
    # region O4 with the right centres exactly 4r apart: the RLR word (middle arc pi) is
    # born there, and near it the arc family's RSL word touched tangency; unsnapped it
    # blinked out (d a few ulps below 2), so lengths within 1e-7 of the CCC's were not built
    start, goal = (
        (2.381618489681914, -0.1516372390300944, -1.679614974359004),
        (-0.9656657381226696, -1.9243762226358339, -1.081180480451791),
    )
    fs = feasible_lengths(start, goal)
    assert fs.region == "O4"
    s = 5.684750813272374 - delta
    path = elongate(start, goal, s)
    verify_path(path, start, goal, 1.0, length=s)
    assert path.length == pytest.approx(s, rel=1e-12)


# Pairs from a stage-removal search of elongate. The first four are found only by the
# last stage of the arc family, the split of a cell at a word's break, where no grid cell
# has a sign change: removing that stage fails them. The last two needed an extremum
# search between grid samples, which acted before the split; that search found no case of
# its own in 16,000 near-degenerate lengths and on a coarse grid, and was removed.
LATE_STAGE_PAIRS = [
    ((0.0, 0.0, 0.0), (0.06834523864915154, -1.2529043344539434e-05, -0.025402100959236888), 1.0, 0.06835096400511083),
    (
        (-0.3285263583532574, -0.21099847829196516, -0.39829363339203105),
        (-0.09116585942883662, -0.30248087919643596, -0.36579480364409456),
        1.0,
        0.2545068102887022,
    ),
    (
        (-0.3285263583532574, -0.21099847829196516, -0.39829363339203105),
        (-0.09116585942883662, -0.30248087919643596, -0.36579480364409456),
        1.0,
        0.25455406408357717,
    ),
    (
        (-1.212309901620296, 3.585505605405414, -1.2075906258759825),
        (-1.0152814329050994, 3.043248868559737, -1.2075858497320666),
        2.0,
        0.5773216856547503,
    ),
    (
        (-1.6171966179194202, 0.9425021666164621, 1.4004185848050366),
        (-3.5882381964021572, 1.2816114349832808, 4.5420112380928295),
        1.0,
        3.141592672524876,
    ),
    ((0.0, 0.0, 0.0), (0.002383697892476873, -2.6403155737320105e-06, 6.280887344283622), 1.0, 0.0023836999157562555),
]


@pytest.mark.parametrize("start, goal, r, s", LATE_STAGE_PAIRS)
def test_lengths_found_only_by_the_later_stages_of_the_arc_family(start, goal, r, s):
    path = elongate(start, goal, s, r)
    verify_path(path, start, goal, r, length=s)
    assert path.length == pytest.approx(s, rel=1e-12)


@pytest.mark.parametrize("eps", [3e-10, 1e-9, 1e-8, 1e-7, 1e-6])
def test_goals_a_hair_off_the_start_circle_and_tangent_to_the_other(eps):
    # the family of the loop pairs above: the goal's right circle eps from the start's
    # (just outside the window), offset along +x so that it is also within a hair of
    # tangent to the start's left circle; a minor arc (b in (pi, 2 pi)) is the shortest
    rng = random.Random(int(-math.log10(eps) * 10))
    for _ in range(8):
        b = rng.uniform(math.pi + 0.1, TWO_PI - 0.1)
        phi = eps / 4.0 * rng.uniform(0.0005, 15.0)
        goal = _goal_with_centre(eps * math.cos(phi), -1.0 + eps * math.sin(phi), b, "R")
        fs = feasible_lengths(START, goal)
        for s in _lengths(fs, n=4):
            path = elongate(START, goal, s)
            verify_path(path, START, goal, 1.0, length=s)


@pytest.mark.parametrize(
    "start, goal, r, s",
    [
        (
            (5.024327932683676, 0.2341578586028028, -1e-10),
            (5.024327932983676, 0.23415785860280286, -2e-10),
            1.0,
            2.7500016052636694e-10,
        ),
        (
            (0.6404761187582135, -3.6722301222086484, 6.283185307079586),
            (0.6404761189082135, -3.6722301222086484, 6.283185306979586),
            0.5,
            1.1500003706969565e-10,
        ),
        (
            (19.12930795095715, 6.3022501457874185, 0.0),
            (19.12930795155715, 6.3022501457874185, -1e-10),
            2.0,
            4.600001482787826e-10,
        ),
    ],
)
def test_a_sliver_a_hair_wider_than_snap_is_built(start, goal, r, s):
    # near-coincident poses (1e-10 .. 3e-10 radii apart, headings 1e-10 off): the first
    # interval is 1.000001e-10 radii wide, just over the old SLIVER of SNAP, and its
    # inside raised RuntimeError
    fs = feasible_lengths(start, goal, r)
    assert SNAP * r < fs.l1 - fs.lm <= SLIVER * r and s in fs
    path = elongate(start, goal, s, r)
    verify_path(path, start, goal, r, length=s)
    assert abs(path.length - s) <= SNAP * r
