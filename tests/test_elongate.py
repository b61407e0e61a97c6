"""elongate: a path of exactly every feasible length, and a clear error for the others."""

import math
import random

import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners import (
    InfeasibleLengthError,
    elongate,
    feasible_lengths,
    shortest_path,
    verify_path,
)

from .helpers import left_arc_goal, pose_pairs

try:  # the bound of item 7; before it there was none (the tests below then fail)
    from planners.constants import MAX_LENGTH_RATIO
except ImportError:
    MAX_LENGTH_RATIO = 1e5

TWO_PI = 2 * math.pi


def _lengths_to_try(fs, u):
    out = [fs.lm]
    for lo, hi in fs.intervals:
        if hi < math.inf:
            out += [lo, hi, lo + u * (hi - lo), hi - 1e-9 * (hi - lo)]
        else:
            out += [lo, lo + 1e-9, lo + u * 3.0, lo + 7.0 * u + 2.0, lo + 1e3 * u]
    return [s for s in out if s in fs]


@given(pose_pairs(), st.floats(0.0, 1.0), st.sampled_from([0.5, 1.0, 2.5]))
def test_every_feasible_length_is_built_exactly(pair, u, r):
    start, goal = pair
    fs = feasible_lengths(start, goal, r)
    for s in _lengths_to_try(fs, u):
        path = elongate(start, goal, s, r)
        verify_path(path, start, goal, r, length=s)
        assert path.length == pytest.approx(s, rel=1e-12, abs=1e-12 * r)
        assert path.radius == r


@pytest.mark.parametrize("seed", range(6))
def test_many_random_pairs_and_lengths(seed):
    rng = random.Random(seed)
    for _ in range(300):
        start = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-7, 7))
        goal = (start[0] + rng.uniform(-2, 2), start[1] + rng.uniform(-2, 2), rng.uniform(-7, 7))
        fs = feasible_lengths(start, goal)
        for s in _lengths_to_try(fs, rng.random()):
            verify_path(elongate(start, goal, s), start, goal, 1.0, length=s)


def test_paper_case_b_uav2_at_the_common_length():
    start, goal = (-2.3376, 0.27, 0.2919), (0.0, 1.0, 0.0)
    path = elongate(start, goal, 8.727894437377259)
    verify_path(path, start, goal, 1.0, length=8.727894437377259)


def test_lengths_in_the_gap_or_below_lm_raise():
    start, goal = (-2.3376, 0.27, 0.2919), (0.0, 1.0, 0.0)
    fs = feasible_lengths(start, goal)
    mid = 0.5 * (fs.l1 + fs.l2)
    with pytest.raises(InfeasibleLengthError) as info:
        elongate(start, goal, mid)
    err = info.value
    assert isinstance(err, ValueError)
    assert err.below == fs.l1 and err.above == fs.l2 and err.length == mid
    assert err.quantity == "length" and err.value == mid and err.time is None
    assert f"{fs.l1:.12g}" in str(err) and f"{fs.l2:.12g}" in str(err)
    with pytest.raises(InfeasibleLengthError) as info:
        elongate(start, goal, fs.lm * 0.5)
    assert info.value.below is None and info.value.above == fs.lm
    with pytest.raises(InfeasibleLengthError):
        elongate(start, goal, fs.l1 + 1e-6)
    with pytest.raises(InfeasibleLengthError):
        elongate(start, goal, fs.l2 - 1e-6)


def test_coincident_poses():
    pose = (1.0, -2.0, 0.3)
    assert elongate(pose, pose, 0.0).length == 0.0
    for s in (TWO_PI, TWO_PI + 1e-9, 10.0, 1e4):
        verify_path(elongate(pose, pose, s), pose, pose, 1.0, length=s)
    with pytest.raises(InfeasibleLengthError):
        elongate(pose, pose, 1.0)


def test_isolated_arc_and_its_loops():
    start = (0.0, 0.0, 0.0)
    goal = left_arc_goal(start, 1.0)
    assert elongate(start, goal, 1.0).word == "L"
    for s in (1.0 + TWO_PI, 9.0, 50.0):
        verify_path(elongate(start, goal, s), start, goal, 1.0, length=s)
    with pytest.raises(InfeasibleLengthError):
        elongate(start, goal, 2.0)


def test_closed_forms_are_used_where_they_apply():
    # O3 (a straight of >= 4r): the bump keeps the path's ends, L R L appears in the middle
    p = elongate((0, 0, 0), (10, 0, 0), 10.5)
    assert p.word == "SLRLS"
    # beyond 2*pi - 4 extra the bump's semicircle is stretched
    p = elongate((0, 0, 0), (10, 0, 0), 20.0)
    assert p.word.count("S") == 4
    # O1/O2 and CCC: a major arc is stretched by two straights
    start, goal = (0, 0, 0), (0.5, 0.2, 3.0)
    base = shortest_path(start, goal)
    longer = elongate(start, goal, base.length + 3.0)
    assert longer.word.count("S") >= 2
    verify_path(longer, start, goal, 1.0, length=base.length + 3.0)


def test_huge_lengths_and_coordinates():
    start, goal = (1e6, -1e6, 0.4), (1e6 + 3.0, -1e6 + 1.0, 2.0)
    for s in (feasible_lengths(start, goal).l2 if feasible_lengths(start, goal).has_gap else 20.0, 1e5):
        verify_path(elongate(start, goal, s), start, goal, 1.0, length=s)


@pytest.mark.parametrize(
    "pair, r, want",
    [
        # 2.5e-12 below an isolated lm, and 2.1e-12 above an l1: in the set by its membership
        # tolerance, and both raised RuntimeError before they were built at the interval's end
        (
            (
                (-0.6609239457684675, -2.0385029005952813, 1.7352450507445782),
                (0.5602649853544008, 8.58102784899728e-05, 1.5977508238651081),
            ),
            1.0,
            2.5480417881830713,
        ),
        (
            (
                (0.24847483676097948, 2.634894976671063, -0.7127745738707256),
                (1.6555967876432778, 3.3124527810106086, 0.1657764861743889),
            ),
            0.5,
            2.0728210147392296,
        ),
    ],
)
def test_lengths_accepted_at_the_edge_of_the_membership_tolerance_are_built(pair, r, want):
    assert want in feasible_lengths(*pair, r)
    path = elongate(*pair, want, r)
    verify_path(path, *pair, r, length=want)
    assert abs(path.length - want) <= 1e-12 * max(want, r) + 4 * math.ulp(want)  # the tolerance, to rounding


@pytest.mark.parametrize(
    "start, goal, r, s",
    [
        (
            (11265.728212731474, -16273.930239787045, 0.23866219024953977),
            (6975.642923691104, -13135.18566677804, 3.380354843839333),
            1000.0,
            7141.692653486934,
        ),
        (
            (-8599.824907296035, -17673.465133498335, 3.141592653589793),
            (-10478.81743303324, -16142.263206986121, 6.283185297179586),
            1000.0,
            5084.282795586175,
        ),
    ],
)
def test_a_length_at_the_edge_of_the_tolerance_is_measured_on_the_path_returned(start, goal, r, s):
    # the shortest path was returned for lm + 1e-12 relative because r * lm was within the
    # tolerance, but its segments sum to an ulp less: off by 1.00007 times the tolerance
    path = elongate(start, goal, s, r)
    assert abs(path.length - s) <= 1e-12 * max(s, r)
    verify_path(path, start, goal, r, length=s)


@pytest.mark.parametrize(
    "goal, s",
    [
        ((3.0, 1.0, 0.2), 9.0),
        ((3.0, 1.0, 0.2), 3.5),
        ((0.5, 0.2, 3.0), 12.0),
        ((6.0, 0.0, 0.0), 7.0),
        ((6.0, 0.0, 0.0), 20.0),
        ((1.0, 0.5, 3.0), 7.0),
    ],
)
def test_elongations_are_distinct_exact_paths_elongates_first(goal, s):
    from planners.elongation import elongations

    paths = elongations((0, 0, 0), goal, s)
    assert paths[0] == elongate((0, 0, 0), goal, s) and len(paths) >= 5
    shapes = {tuple((seg.kind, round(seg.length, 6)) for seg in p.simplified().segments) for p in paths}
    assert len(shapes) == len(paths)
    for path in paths:
        verify_path(path, (0, 0, 0), goal, 1.0, length=s)
        assert abs(path.length - s) <= 1e-12 * max(s, 1.0)


@pytest.mark.parametrize(
    "start, goal, radius",
    [
        ((0.0, 0.0, 0.0), (3.0, 1.0, 2.0), 1.0),
        ((1e6, -1e6, 0.4), (1e6 + 3.0, -1e6 + 1.0, 2.0), 1.0),
        ((0.0, 0.0, 0.0), (0.2, 0.1, 1.0), 1e-3),
        ((0.0, 0.0, 1e-12), (-2.0, 0.0, 0.0), 1.0),  # semicircles 1e-12 short of pi: stretched, they moved the end
    ],
)
def test_lengths_beyond_the_accuracy_bound_are_refused_and_those_within_end_on_the_goal(start, goal, radius):
    # elongate's end missed the goal by 1e-4 at a length of 1e12 (1e34 at 1e50) and
    # verify_path passed it, its tolerance growing with the length: now lengths up to
    # MAX_LENGTH_RATIO times the problem's scale end within 1e-9 of it, longer ones are refused
    from planners import batch_elongation
    from planners.pose import problem_scale

    scale = problem_scale(start, goal, radius)
    bound = MAX_LENGTH_RATIO * scale
    for length in (math.nextafter(bound, math.inf), 1e12 * scale, 1e20, 1e50):
        with pytest.raises(ValueError, match="at most 1e\\+05 times the problem's scale") as info:
            elongate(start, goal, length, radius)
        assert not isinstance(info.value, InfeasibleLengthError)  # a limit of the arithmetic, not of the geometry
        with pytest.raises(ValueError, match="query 0: .*at most 1e\\+05 times"):
            batch_elongation.elongate([start], [goal], [length], radius)
    for length in (bound, 0.5 * bound):
        for path in (
            elongate(start, goal, length, radius),
            batch_elongation.elongate([start], [goal], [length], radius)[0],
        ):
            end = verify_path(path, start, goal, radius, length=length)
            assert math.hypot(end.x - goal[0], end.y - goal[1]) <= 1e-9 * scale
            assert math.hypot(path.end.x - goal[0], path.end.y - goal[1]) <= 1e-9 * scale
