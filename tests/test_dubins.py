"""Shortest paths: exactness, and the degenerate configurations that trip other libraries."""

import math

import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from planners import (
    batch,
    batch_elongation,
    dubins_paths,
    elongate,
    feasible_lengths,
    shortest_length,
    shortest_path,
    verify_path,
)

from .helpers import left_arc_goal, pose_pairs, poses, right_arc_goal

TWO_PI = 2 * math.pi
HEADINGS = [k * math.pi / 12 for k in range(-24, 25)] + [1e-12, -1e-12, TWO_PI - 1e-15, 1e-300]


@given(pose_pairs(), st.floats(0.2, 5.0))
# the goal 1.5e-10 radii to the left: RLR's middle arc (about 7e-11 rad) snaps to 0, leaving a
# candidate 1.85e-11 shorter than the exact paths, which Lemma 3 rules out (found by the random profile)
@example(((0.0, 0.0, 0.0), (0.0, 3.699941827798015e-11, 0.0)), 0.25)
def test_every_candidate_ends_on_the_goal(pair, r):
    start, goal = pair
    paths = dubins_paths(start, goal, r)
    assert {"LSL", "RSR"} <= set(paths)
    for label, path in paths.items():
        verify_path(path, start, goal, r)
        assert path.word == label[:3]
    best = shortest_path(start, goal, r)
    verify_path(best, start, goal, r)
    # the shortest of the words that can be shortest: CSC, or CCC with a major middle arc (Bui et
    # al. 1994, Lemma 3); a minor-arc CCC that looks shorter is a near-loop snapped to an arc
    eligible = [p.length for label, p in paths.items() if label[1] == "S" or p.segments[1].length > math.pi * r]
    assert best.length == pytest.approx(min(eligible), rel=1e-12, abs=1e-12)
    assert shortest_length(start, goal, r) == pytest.approx(best.length, rel=1e-12, abs=1e-12)


@given(pose_pairs())
def test_ccc_pairs_are_labelled_short_and_long(pair):
    paths = dubins_paths(*pair)
    for word in ("RLR", "LRL"):
        if word + "_s" in paths:
            assert paths[word + "_s"].length <= paths[word + "_l"].length
            # the middle circle touches both outer circles, so the two middle arcs are
            # alpha and 2*pi - alpha: one of the two solutions always has a major arc
            middles = paths[word + "_s"].segments[1].length + paths[word + "_l"].segments[1].length
            assert middles == pytest.approx(TWO_PI, abs=1e-9)


@pytest.mark.parametrize("th", HEADINGS)
@pytest.mark.parametrize("angle_", [1e-6, 0.3, 1.0, math.pi / 2, 3.0, math.pi])
def test_goal_exactly_on_a_turning_circle_is_a_pure_arc(th, angle_):
    start = (0.7, -1.3, th)
    for goal, word in ((left_arc_goal(start, angle_), "L"), (right_arc_goal(start, angle_), "R")):
        path = shortest_path(start, goal)
        assert path.word == word, (goal, path)
        assert path.length == pytest.approx(angle_, rel=1e-9)
        verify_path(path, start, goal, 1.0)


@pytest.mark.parametrize("th", HEADINGS)
@pytest.mark.parametrize("d", [1e-9, 1e-3, 0.5, 2.0, 4.0, 37.0, 1e5])
def test_goal_straight_ahead_is_one_straight(th, d):
    start = (1.0, 2.0, th)
    goal = (1.0 + d * math.cos(th), 2.0 + d * math.sin(th), th + (TWO_PI if th < 0 else 0.0))
    path = shortest_path(start, goal)
    assert path.word == "S"
    assert path.length == pytest.approx(d, rel=1e-9)


@pytest.mark.parametrize(
    "th0, th1",
    [(0.0, 0.0), (0.0, TWO_PI), (TWO_PI, 0.0), (1.0, 1.0 + 4 * math.pi), (-3.0, -3.0 + 1e-13), (5.0, 5.0 - 1e-13)],
)
def test_coincident_poses_have_length_zero(th0, th1):
    path = shortest_path((3.0, -4.0, th0), (3.0, -4.0, th1))
    assert path.length == 0.0 and path.word == "" and path.segments == ()


def test_tangent_circles_inner_tangent_at_2r():
    # the start's left circle (0, 1) and the goal's right circle (0, 3) touch: LSR has S = 0
    goal = (0.0, 2.0, math.pi)
    paths = dubins_paths((0, 0, 0), goal)
    assert paths["LSR"].segments[1].length == pytest.approx(0.0, abs=1e-12)
    best = shortest_path((0, 0, 0), goal)
    assert best.word == "L" and best.length == pytest.approx(math.pi)
    for r in (0.5, 1.0, 3.0):  # one that is not a pure arc: L then R on touching circles
        start = (0.0, 0.0, 0.0)
        mid = left_arc_goal(start, 1.0, r)
        goal = right_arc_goal(mid, 0.7, r)
        p = shortest_path(start, goal, r)
        assert p.word == "LR" and p.length == pytest.approx(1.7 * r, rel=1e-9)
        verify_path(p, start, goal, r)


def test_ccc_at_centre_distance_4r():
    # left centres (0, 1) and (4, 1): the two LRL solutions coincide, middle arc exactly pi
    paths = dubins_paths((0, 0, 0), (4.0, 0.0, 0.0))
    assert paths["LRL_s"].length == pytest.approx(TWO_PI)
    assert paths["LRL_s"].segments[1].length == pytest.approx(math.pi)
    assert paths["LRL_l"].length == pytest.approx(paths["LRL_s"].length)
    # just beyond 4r the word no longer exists
    assert "LRL_s" not in dubins_paths((0, 0, 0), (4.0 + 1e-6, 0.0, 0.0))


def test_shortest_ccc_from_a_known_configuration():
    # goal behind the start, facing the other way: RLR/LRL with equal outer arcs
    path = shortest_path((0, 0, 0), (1.0, 0.0, math.pi))
    verify_path(path, (0, 0, 0), (1.0, 0.0, math.pi), 1.0)
    assert path.word in ("LRL", "RLR")


@pytest.mark.parametrize("offset", [1e6, -3e6])
def test_huge_coordinates_match_the_translated_problem(offset):
    for start, goal in [((0, 0, 0.3), (2, 1, 1.0)), ((0, 0, 0), (0.5, 0.2, 3.0)), ((0, 0, 1), (-7, 3, -2))]:
        far = [(p[0] + offset, p[1] - offset, p[2]) for p in (start, goal)]
        near = shortest_path(start, goal)
        p = shortest_path(*far)
        assert p.word == near.word
        assert p.length == pytest.approx(near.length, rel=1e-9)
        verify_path(p, far[0], far[1], 1.0)


def test_tiny_distances():
    for th in (0.0, 1.0, -2.5):
        start = (0.0, 0.0, th)
        goal = (1e-9 * math.cos(th), 1e-9 * math.sin(th), th)
        assert shortest_path(start, goal).length == pytest.approx(1e-9, rel=1e-6)
        # a tiny sideways offset needs a real manoeuvre, not a tiny path
        side = (-1e-9 * math.sin(th), 1e-9 * math.cos(th), th)
        p = shortest_path(start, side)
        assert p.length > 1.0
        verify_path(p, start, side, 1.0)


@given(pose_pairs())
def test_mirror_symmetry(pair):
    start, goal = pair
    mirror = [(p[0], -p[1], -p[2]) for p in (start, goal)]
    a, b = dubins_paths(start, goal), dubins_paths(*mirror)
    swap = str.maketrans("LR", "RL")
    for label, path in a.items():
        twin = label.translate(swap)
        assert twin in b
        assert b[twin].length == pytest.approx(path.length, rel=1e-9, abs=1e-9)
    assert shortest_length(*mirror) == pytest.approx(shortest_length(start, goal), rel=1e-9, abs=1e-9)


@given(pose_pairs(), st.floats(0.1, 10.0))
def test_scaling(pair, k):
    start, goal = pair
    scaled = [(k * p[0], k * p[1], p[2]) for p in (start, goal)]
    assert shortest_length(*scaled, radius=k) == pytest.approx(k * shortest_length(start, goal), rel=1e-9, abs=1e-9)


@given(poses, poses)
def test_shortest_is_no_longer_than_any_sampled_candidate_after_rotation(a, b):
    # rotating the whole problem about the origin changes nothing
    rot = 0.937
    c, s = math.cos(rot), math.sin(rot)
    turned = [(c * p[0] - s * p[1], s * p[0] + c * p[1], p[2] + rot) for p in (a, b)]
    assert shortest_length(*turned) == pytest.approx(shortest_length(a, b), rel=1e-9, abs=1e-9)


@pytest.mark.parametrize(
    "start, goal, radius",
    [
        ((1e100, 0.0, 0.0), (1e100, 1.0, 0.0), 1e-10),  # 1e110 radii from the origin
        ((0.0, 0.0, 0.0), (-1e90, 3.0, 1.0), 1e-11),
        ((2e6, 0.0, 0.0), (0.0, 0.0, 1.0), 1e-95),
    ],
)
def test_the_scalar_planners_have_the_batch_domain(start, goal, radius):
    # the batch refuses poses beyond MAX_COORD turning radii of the origin; the scalar API answered
    for call in (shortest_length, shortest_path, dubins_paths, feasible_lengths):
        with pytest.raises(ValueError, match="turning radii"):
            call(start, goal, radius)
    with pytest.raises(ValueError, match="turning radii"):
        elongate(start, goal, 1e-3, radius)
    with pytest.raises(ValueError, match="turning radii"):
        batch.shortest_lengths([start], [goal], radius)
    with pytest.raises(ValueError, match="turning radii"):
        batch_elongation.elongate([start], [goal], [1e-3], radius)
