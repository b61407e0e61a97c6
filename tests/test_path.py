"""Path: exact evaluation, sampling, serialisation and validation."""

import json
import math

import numpy as np
import pytest

from planners import Path, Pose, Segment, elongate, shortest_path, verify_path


def test_pose_at_matches_the_analytic_circle():
    r = 2.0
    path = Path((1.0, 1.0, 0.0), r, [Segment("L", math.pi * r, r), Segment("S", 3.0, math.inf)])
    s = np.linspace(0, math.pi * r, 50)
    poses = path.pose_at(s)
    phi = s / r
    assert np.allclose(poses[:, 0], 1.0 + r * np.sin(phi), atol=1e-12)
    assert np.allclose(poses[:, 1], 1.0 + r - r * np.cos(phi), atol=1e-12)
    x, y, th = path.pose_at(math.pi * r + 3.0)
    assert (x, y) == pytest.approx((-2.0, 1.0 + 2 * r), abs=1e-12)
    assert abs(math.remainder(th - math.pi, 2 * math.pi)) < 1e-12
    assert isinstance(path.pose_at(0.5), Pose)
    assert tuple(path.end) == tuple(path.pose_at(path.length))


def test_derived_attributes():
    path = shortest_path((0, 0, 0), (4, 3, 1.0), 1.0)
    assert path.length == pytest.approx(sum(s.length for s in path.segments))
    assert path.word == "".join(s.kind for s in path.segments)
    verify_path(path, (0, 0, 0), (4, 3, 1.0), 1.0)


def test_sample_includes_both_ends_and_respects_the_step():
    path = elongate((0, 0, 0), (3, 1, 2.0), 9.0)
    pts = path.sample(0.1)
    assert np.allclose(pts[0], path.start) and np.allclose(pts[-1][:2], path.end[:2])
    gaps = np.hypot(*np.diff(pts[:, :2], axis=0).T)
    assert gaps.max() <= 0.1 + 1e-12
    assert len(pts) == math.ceil(9.0 / 0.1) + 1
    assert Path((0, 0, 0), 1.0, ()).sample(0.5).shape == (2, 3)


def test_sample_peaks_near_its_result_and_equals_pose_at_of_linspace_to_the_bit():
    # 4e7 poses peaked at 3.6x their 960 MB (pose_at's temporaries over every pose at once)
    import tracemalloc

    path = elongate((0, 0, 0), (3, 1, 2.0), 30.0)
    step = path.length / 1_000_000.5
    tracemalloc.start()
    try:
        poses = path.sample(step)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(poses) == 1_000_002 and peak <= 1.5 * poses.nbytes
    assert np.array_equal(poses, path.pose_at(np.linspace(0.0, path.length, len(poses))))
    for p in (Path((1.0, 2.0, 3.0), 1.0, ()), Path((0.0, 0.0, 0.0), 1.0, [("S", 5e-324, math.inf)])):
        assert np.array_equal(p.sample(1.0), p.pose_at(np.linspace(0.0, p.length, 2)))


def test_dict_round_trip_is_exact_and_json_ready():
    path = elongate((0, 0, 0), (3, 1, 2.0), 9.0)
    text = json.dumps(path.to_dict(), allow_nan=False)
    back = Path.from_dict(json.loads(text))
    assert back == path and back.end == path.end


def test_path_is_immutable():
    path = shortest_path((0, 0, 0), (4, 3, 1.0))
    with pytest.raises(AttributeError):
        path.radius = 2.0  # type: ignore[misc]
    assert isinstance(path.segments, tuple)


@pytest.mark.parametrize(
    "segments, match",
    [
        ([("X", 1.0, 1.0)], "kind"),
        ([("L", -1.0, 1.0)], "length"),
        ([("L", math.nan, 1.0)], "length"),
        ([("L", 1.0, 0.5)], "radius"),
        ([("S", 1.0, 1.0)], "straight"),
        ([("L", 1.0)], r"\(kind, length, radius\)"),
    ],
)
def test_bad_segments_are_rejected(segments, match):
    with pytest.raises(ValueError, match=match):
        Path((0, 0, 0), 1.0, segments)


NOT_NUMBERS = [
    (("S", "1.5", math.inf), "length"),
    (("L", True, 1.0), "length"),
    (("S", 10**400, math.inf), "length"),
    (("L", 1.0, "1.0"), "radius"),
    (("S", 1.0, "inf"), "radius"),
    (("L", 1.0, True), "radius"),
    (("R", 1.0, 10**400), "radius"),
    (("L", 1.0, None), "radius"),
]


@pytest.mark.parametrize("segment, field", NOT_NUMBERS)
def test_segments_paths_and_dicts_refuse_what_is_not_a_number_naming_the_field(segment, field):
    # strings, bools and ints beyond the float range were cast by float() (or raised
    # OverflowError); an arc without a radius was reported as "got inf"
    with pytest.raises(ValueError, match=f"segment {field}"):
        Segment(*segment)
    with pytest.raises(ValueError, match=f"segment 0 {field}"):
        Path((0, 0, 0), 1.0, [segment])
    kind, length, radius = segment
    data = {"start": [0, 0, 0], "radius": 1.0, "segments": [{"kind": kind, "length": length, "radius": radius}]}
    with pytest.raises(ValueError, match=f"segment 0 {field}") as info:
        Path.from_dict(data)
    assert "got inf" not in str(info.value)


def test_an_arc_without_its_radius_and_an_overflowing_total_are_refused():
    with pytest.raises(ValueError, match="segment 0 radius is missing") as info:
        Path.from_dict({"start": [0, 0, 0], "radius": 1.0, "segments": [{"kind": "L", "length": 1.0}]})
    assert "inf" not in str(info.value)
    # a straight's radius may be left out (to_dict writes None)
    assert Path.from_dict({"start": [0, 0, 0], "radius": 1.0, "segments": [{"kind": "S", "length": 1.0}]}).length == 1.0
    huge = [("S", 1e308, math.inf), ("S", 1e308, math.inf)]
    with pytest.raises(ValueError, match="total length"):
        Path((0, 0, 0), 1.0, huge)
    with pytest.raises(ValueError, match="total length"):
        Path.from_dict(Path((0, 0, 0), 1.0, huge[:1]).to_dict() | {"segments": [{"kind": "S", "length": 1e308}] * 2})
    for bad in ([["S", 1.0, None]], ["S"], [{"kind": "S"}]):
        with pytest.raises(ValueError, match="segment"):
            Path.from_dict({"start": [0, 0, 0], "radius": 1.0, "segments": bad})
    assert Segment("L", 2, 1) == ("L", 2.0, 1.0) and type(Segment("L", 2, 1).length) is float


def test_pose_at_outside_the_path_is_an_error():
    path = shortest_path((0, 0, 0), (4, 3, 1.0))
    with pytest.raises(ValueError, match="must lie in"):
        path.pose_at(path.length + 1.0)
    with pytest.raises(ValueError, match="must lie in"):
        path.pose_at([-1.0])
    with pytest.raises(ValueError, match="step"):
        path.sample(0.0)


def test_verify_path_names_what_is_wrong():
    path = shortest_path((0, 0, 0), (4, 3, 1.0))
    with pytest.raises(ValueError, match="from goal"):
        verify_path(path, (0, 0, 0), (4, 3.1, 1.0), 1.0)
    with pytest.raises(ValueError, match="heading"):
        verify_path(path, (0, 0, 0), (path.end.x, path.end.y, 2.0), 1.0)
    with pytest.raises(ValueError, match="length"):
        verify_path(path, (0, 0, 0), (4, 3, 1.0), 1.0, length=path.length + 0.01)
    with pytest.raises(ValueError, match="radius"):
        verify_path(path, (0, 0, 0), (4, 3, 1.0), 1.5)
    with pytest.raises(ValueError, match="starts at"):
        verify_path(path, (0, 0.1, 0), (4, 3, 1.0), 1.0)


def test_verify_path_measures_the_end_against_the_problem_not_the_path_length():
    # two anti-parallel straights of 5e11 around a semicircle: the end is 2 above the start
    # only to ~1e-4 (float64 holds 5e11 to 6e-5); the tolerance was 1e-9 of the path length
    path = Path((0.0, 0.0, 0.0), 1.0, [("S", 5e11, math.inf), ("L", math.pi, 1.0), ("S", 5e11, math.inf)])
    goal = (0.0, 2.0, math.pi)
    with pytest.raises(ValueError, match="from goal"):
        verify_path(path, (0.0, 0.0, 0.0), goal, 1.0)
    short = Path((0.0, 0.0, 0.0), 1.0, [("S", 5.0, math.inf), ("L", math.pi, 1.0), ("S", 5.0, math.inf)])
    verify_path(short, (0.0, 0.0, 0.0), goal, 1.0, length=10.0 + math.pi)


def test_tail_is_the_rest_of_the_path():
    path = shortest_path((0.0, 0.0, 0.3), (2.0, -3.0, 2.0), 0.7)
    for s in (0.0, 0.4, path.segments[0].length, 0.5 * path.length, path.length):
        rest = path.tail(s)
        assert rest.length == pytest.approx(path.length - s, abs=1e-12)
        assert tuple(rest.start) == pytest.approx(tuple(path.pose_at(s)), abs=1e-12)
        assert tuple(rest.end) == pytest.approx(tuple(path.end), abs=1e-9)
        if 0.0 < s < path.length:
            assert rest.pose_at(0.1 * rest.length) == pytest.approx(path.pose_at(s + 0.1 * rest.length), abs=1e-12)
    for bad in (-0.5, path.length + 1.0, float("nan"), "1", True):
        with pytest.raises(ValueError):
            path.tail(bad)
