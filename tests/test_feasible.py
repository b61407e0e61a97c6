"""The feasible set: falsified by random curvature-bounded paths, and its stated structure."""

import math
import random

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners import (
    Path,
    Segment,
    elongate,
    feasible_lengths,
    shortest_length,
    shortest_path,
    verify_path,
)

from .helpers import left_arc_goal, pose_pairs, right_arc_goal

TWO_PI = 2 * math.pi


def random_path(rng: random.Random, start, radius=1.0):
    """A random curvature-bounded path: arcs of any radius >= r, and straights."""
    segs = []
    for _ in range(rng.randint(1, 5)):
        kind = rng.choice("LRS")
        if kind == "S":
            segs.append(Segment("S", rng.uniform(0, 2 * radius) * rng.random(), math.inf))
        else:
            rad = radius if rng.random() < 0.4 else rng.uniform(radius, 3 * radius)
            segs.append(Segment(kind, rad * rng.uniform(0, TWO_PI) * rng.random(), rad))
    return Path(start, radius, segs)


@pytest.mark.parametrize("seed", range(8))
def test_lengths_of_random_paths_are_feasible(seed):
    # A set with a gap that is too wide, or an lm that is too large, fails here.
    rng = random.Random(seed)
    gaps = 0
    for _ in range(2500):
        start = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-7, 7))
        r = rng.choice([0.5, 1.0, 2.0])
        path = random_path(rng, start, r)
        fs = feasible_lengths(start, path.end, r)
        assert path.length in fs, (start, path.segments, fs)
        gaps += fs.has_gap
    assert gaps > 500  # the test must visit many pairs that have a gap


@pytest.mark.parametrize("seed", range(4))
def test_wiggles_just_past_l1_are_feasible(seed):
    # Perturbed short CCC paths with a slightly larger radius land just above l1 in length.
    rng = random.Random(100 + seed)
    for _ in range(1500):
        start = (0.0, 0.0, rng.uniform(-3, 3))
        k1, k2 = rng.choice(["LR", "RL"])
        rad = 1.0 + rng.uniform(0, 0.05)
        a, b, c = (rng.uniform(0, 1.2) for _ in range(3))
        segs = [Segment(k1, a * rad, rad), Segment(k2, b * rad, rad), Segment(k1, c * rad, rad)]
        path = Path(start, 1.0, segs)
        fs = feasible_lengths(start, path.end)
        assert path.length in fs, (segs, fs)


def test_nabla_o_structure_from_the_definitions():
    fs = feasible_lengths((-2.3376, 0.27, 0.2919), (0.0, 1.0, 0.0))  # the paper's case B, UAV 2
    assert fs.region == "nablaO" and fs.has_gap
    assert fs.intervals == ((fs.lm, fs.l1), (fs.l2, math.inf))
    assert fs.lm < fs.l1 < fs.l2 <= fs.lm + TWO_PI
    mid = 0.5 * (fs.l1 + fs.l2)
    assert mid not in fs and fs.l1 in fs and fs.l2 in fs and fs.lm in fs
    assert fs.next_feasible(mid) == fs.l2 and fs.prev_feasible(mid) == fs.l1
    assert fs.next_feasible(0.0) == fs.lm and fs.prev_feasible(0.0) is None
    assert fs.next_feasible(fs.l2 + 1.0) == fs.l2 + 1.0


def test_coincident_poses():
    for r in (0.5, 1.0, 3.0):
        fs = feasible_lengths((1.0, 2.0, 0.5), (1.0, 2.0, 0.5 + TWO_PI), r)
        assert fs.intervals == ((0.0, 0.0), (TWO_PI * r, math.inf))
        assert (fs.lm, fs.l1, fs.l2, fs.region) == (0.0, 0.0, TWO_PI * r, "nablaO")
        assert 0.0 in fs and 1.0 not in fs and TWO_PI * r in fs


def test_short_pure_arc_is_an_isolated_length():
    # A minor arc on the start's turning circle admits no longer path up to lm + 2*pi.
    for th in (0.0, 2.0):
        for goal in (left_arc_goal((0, 0, th), 1.0), right_arc_goal((0, 0, th), 1.0)):
            fs = feasible_lengths((0, 0, th), goal)
            assert fs.lm == pytest.approx(1.0) and fs.l1 == pytest.approx(1.0)
            assert fs.l2 == pytest.approx(1.0 + TWO_PI)
            assert 1.5 not in fs


def test_straight_ahead_short_has_the_bump_as_l1():
    # l1 is the symmetric RLR bump over the straight: chord 4 sin(phi) = d, length 4 phi.
    for d in (0.5, 2.0, 3.5):
        fs = feasible_lengths((0, 0, 0), (d, 0, 0))
        assert fs.l1 == pytest.approx(4 * math.asin(d / 4), rel=1e-12)
    assert feasible_lengths((0, 0, 0), (4.0, 0, 0)).region == "O3"


def test_no_gap_when_l1_is_not_below_l2():
    # In part of nabla-O the computed l1 is not below l2: exactly the LSL/RSR shortest paths
    # whose arcs add up to pi or more (anti-parallel tangents: the paper's Lemma 1 gives
    # every length >= lm). The set is [lm, inf); lengths spread over (lm, l2), the would-be
    # gap, must each be built and verified; one that cannot be flown fails.
    rng = random.Random(5)
    seen = 0
    for _ in range(20000):
        goal = (rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(0, TWO_PI))
        fs = feasible_lengths((0, 0, 0), goal)
        if fs.region != "nablaO":
            continue
        path = shortest_path((0, 0, 0), goal)
        arcs = sum(seg.length for seg in path.segments if seg.kind != "S")
        turning_through_pi = path.word in ("LSL", "RSR") and arcs >= math.pi
        assert (fs.l1 >= fs.l2) == turning_through_pi == (not fs.has_gap), (goal, fs)
        if turning_through_pi:
            seen += 1
            if seen <= 40:
                for k in range(1, 6):
                    s = fs.lm + (fs.l2 - fs.lm) * k / 6
                    verify_path(elongate((0, 0, 0), goal, s), (0, 0, 0), goal, 1.0, length=s)
    assert seen > 50


@pytest.mark.parametrize(
    "start, goal, r",
    [
        ((0.0, 0.0, 0.0), (-0.8864371559926327, 1.4628489696575198, 4.231182513216914), 1.0),
        ((0.0, 0.0, 0.0), (-0.5621811792075614, -1.8270141003125546, -3.7386135112076473), 1.0),
        ((0.0, 0.0, 0.0), (-0.9782676278789948, 0.7926537940717296, 4.921250408105001), 1.0),
        ((0.0, 0.0, 0.0), (-0.8717339053137494, -1.4899795900976986, 2.082862666418003), 1.0),
        ((3.0, -5.0, 1.0), (-0.4197780050258908, -4.911060950361282, 5.231182513216914), 2.0),
        (
            (-14.479941719985208, 18.33177884490504, 6.283185306179586),
            (-15.177778825486492, 20.048035344205335, 10.197151279779277),
            1.0,
        ),
    ],
)
def test_arcs_adding_up_to_pi_leave_no_gap_next_to_a_coincidence(start, goal, r):
    # the goal's same-side circle 1e-10 .. 3e-9 radii from the start's: the shortest path
    # is one arc of more than pi split by a hair of straight, and its CCC words look like
    # loops of it; a gap {lm} U [l2, inf) was claimed that every length in could be flown
    # (and a pair 20 radii out and its mirror image had different sets)
    fs = feasible_lengths(start, goal, r)
    assert fs.intervals == ((fs.lm, math.inf),)
    mirror = feasible_lengths((start[0], -start[1], -start[2]), (goal[0], -goal[1], -goal[2]), r)
    assert mirror.intervals[0][0] == pytest.approx(fs.lm, rel=1e-12) and not mirror.has_gap
    for s in np.linspace(fs.lm, fs.lm + 7.0 * r, 6):
        verify_path(elongate(start, goal, float(s), r), start, goal, r, length=float(s))


@pytest.mark.parametrize("th", [0.0, 1e-12, -1e-12, 2 * math.pi - 1e-13])
def test_semicircles_rounded_a_hair_short_still_stretch(th):
    # goal 2r straight behind: L_pi S_2 L_pi (or its mirror); rounding may leave each arc
    # 1e-12 short of pi, which must not invent a gap
    fs = feasible_lengths((0.0, 0.0, th), (-2.0, 0.0, 0.0))
    assert fs.region in ("O1", "O2") and fs.intervals == ((fs.lm, math.inf),)
    for s in (fs.lm, 9.0, 1e4):
        verify_path(elongate((0.0, 0.0, th), (-2.0, 0.0, 0.0), s), (0.0, 0.0, th), (-2.0, 0.0, 0.0), 1.0, length=s)


def test_near_tangent_pairs_have_the_set_of_exact_tangency():
    # (2e, 0, e) radii: the start's right circle and the goal's left circle touch to within
    # e**2 / 4; the words snap them to touching, so the shortest path is R-L, the short CCC
    # words are that same path and [lm, l1] is a sliver; nothing lies between it and lm + 2 pi.
    for e in (1e-7, 1e-6, 1e-5):
        fs = feasible_lengths((0, 0, 0), (2 * e, 0, e))
        assert fs.l1 - fs.lm <= 1e-9 and fs.l2 == pytest.approx(fs.lm + 2 * math.pi, abs=1e-12)
        assert fs.intervals == ((fs.lm, fs.l1), (fs.l2, math.inf))
        assert fs.lm + 0.1 not in fs
        for s in (fs.lm, 0.5 * (fs.lm + fs.l1), fs.l1, fs.l2):
            path = elongate((0, 0, 0), (2 * e, 0, e), s)
            verify_path(path, (0, 0, 0), (2 * e, 0, e), 1.0, length=s)
            # a sliver [lm, l1] narrower than SNAP * r is built to SNAP * r (see elongate)
            sliver = fs.lm < s < fs.l1 and fs.l1 - fs.lm <= 1e-10
            assert path.length == pytest.approx(s, rel=1e-12, abs=1e-10 if sliver else 1e-12)


@pytest.mark.parametrize("goal", [(3e-10, 0, 3e-10), (3e-10, 0, -3e-10)])
def test_near_coincident_poses_where_l1_equals_l2_have_an_isolated_lm(goal):
    # a goal a hair away: both short CCC words are the shortest path plus a loop, which
    # sets no l1 (l1 == lm), and no length lies between lm and l2
    fs = feasible_lengths((0, 0, 0), goal)
    assert fs.l1 == fs.lm and fs.l2 == pytest.approx(fs.lm + 2 * math.pi, abs=1e-12)
    assert fs.intervals == ((fs.lm, fs.lm), (fs.l2, math.inf))
    assert fs.lm + 0.1 not in fs and 2 * math.pi + 1e-9 in fs


@given(pose_pairs())
def test_regions_and_intervals_are_consistent(pair):
    fs = feasible_lengths(*pair)
    assert fs.lm == pytest.approx(shortest_length(*pair), rel=1e-12, abs=1e-12)
    assert fs.intervals[0][0] == fs.lm and fs.intervals[-1][1] == math.inf
    for (lo, hi), nxt in zip(fs.intervals, fs.intervals[1:]):
        assert lo <= hi < nxt[0]
    if fs.region != "nablaO":
        assert fs.l1 == fs.l2 == math.inf and not fs.has_gap


@given(pose_pairs())
def test_mirror_gives_the_same_set(pair):
    mirror = [(p[0], -p[1], -p[2]) for p in pair]
    a, b = feasible_lengths(*pair), feasible_lengths(*mirror)
    assert len(a.intervals) == len(b.intervals)
    for (lo, hi), (lo2, hi2) in zip(a.intervals, b.intervals):
        assert lo2 == pytest.approx(lo, rel=1e-9, abs=1e-9) and hi2 == pytest.approx(hi, rel=1e-9, abs=1e-9)


@given(pose_pairs(), st.floats(0.1, 10.0))
def test_scaling_scales_every_length(pair, k):
    scaled = [(k * p[0], k * p[1], p[2]) for p in pair]
    a, b = feasible_lengths(*pair), feasible_lengths(*scaled, radius=k)
    assert a.region == b.region or a.has_gap == b.has_gap
    assert len(a.intervals) == len(b.intervals)
    for (lo, hi), (lo2, hi2) in zip(a.intervals, b.intervals):
        assert lo2 == pytest.approx(k * lo, rel=1e-9, abs=1e-9)
        assert hi2 == pytest.approx(k * hi, rel=1e-9, abs=1e-9)
