"""planners.min_separation: closest approach per pair of pieces, against closed forms and
dense sampling."""

import math
import warnings

import numpy as np
import pytest

from planners import Path, Segment, Separation, elongate, min_separation, shortest_path

INF = math.inf


def straight(start, length):
    return Path(start, 1.0, (Segment("S", length, INF),))


def test_crossing_straights_meet_or_pass_at_the_closed_form_distance():
    a = straight((0.0, 0.0, 0.0), 4.0)
    assert min_separation([a, straight((2.0, -2.0, math.pi / 2), 4.0)]) == Separation(0.0, 2.0, (0, 1))
    # half a unit later on the crossing line: relative motion (1, -1) t from (-2.5, 2)
    got = min_separation([a, straight((2.5, -2.0, math.pi / 2), 4.0)])
    assert got.distance == pytest.approx(0.5 / math.sqrt(2.0), rel=1e-14)
    assert got.time == pytest.approx(2.25, rel=1e-12)


def test_vehicles_on_one_circle():
    loop = (Segment("L", 2 * math.pi, 1.0),)
    a = Path((0.0, 0.0, 0.0), 1.0, loop)
    opposite = Path((0.0, 2.0, math.pi), 1.0, loop)  # the antipode, same direction: always 2 apart
    got = min_separation([a, opposite])
    assert got.distance == pytest.approx(2.0, rel=1e-12)
    facing = Path((0.0, 2.0, 0.0), 1.0, (Segment("R", 2 * math.pi, 1.0),))  # towards each other: they meet
    got = min_separation([a, facing])
    assert got.distance == pytest.approx(0.0, abs=1e-12) and got.time == pytest.approx(math.pi / 2, rel=1e-9)


def test_waiting_before_the_start_time_and_parked_after_the_end():
    a = straight((0.0, 0.0, 0.0), 2.0)  # ends at (2, 0) at t = 2 and stays
    b = straight((5.0, 0.0, math.pi), 2.0)  # starts at t = 1 from (5, 0), ends at (3, 0) at t = 3
    got = min_separation([a, b], start_times=[0.0, 1.0])
    assert got.distance == pytest.approx(1.0, rel=1e-14) and got.time == pytest.approx(3.0)
    assert min_separation([a, b], start_times=[0.0, 1.0], horizon=1.0).distance == pytest.approx(4.0)
    assert min_separation([a, b], speeds=[1.0, 2.0]).distance == pytest.approx(1.0)  # b done at t = 1


def _dense(paths, speeds, starts, horizon, samples=100001):
    ts = np.linspace(0.0, horizon, samples)
    pos = [p.pose_at(np.clip((ts - t0) * v, 0.0, p.length))[:, :2] for p, v, t0 in zip(paths, speeds, starts)]
    return min(float(np.hypot(*(pos[i] - pos[j]).T).min()) for i in range(len(pos)) for j in range(i + 1, len(pos)))


@pytest.mark.parametrize("seed", range(12))
def test_random_fleets_against_dense_sampling(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    starts = np.column_stack([rng.uniform(-4, 4, n), rng.uniform(-4, 4, n), rng.uniform(0, 2 * math.pi, n)])
    goals = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(-3, 3, n), rng.uniform(0, 2 * math.pi, n)])
    radii = rng.uniform(0.5, 2.0, n)
    # some vehicles fly elongated paths (loops, detours) of a common length
    paths = [
        shortest_path(s, g, r) if k % 2 else elongate(s, g, shortest_path(s, g, r).length + 7.0, r)
        for k, (s, g, r) in enumerate(zip(starts, goals, radii))
    ]
    speeds, t0 = rng.uniform(0.5, 2.0, n), rng.uniform(0.0, 2.0, n) * (seed % 2)
    got = min_separation(paths, speeds, t0)
    horizon = max(t + p.length / v for p, v, t in zip(paths, speeds, t0))
    dense = _dense(paths, speeds, t0, horizon)
    # the sampled minimum is above the true one by at most (relative speed) x (half a sample)
    slack = 2.0 * speeds.max() * horizon / 100000
    assert dense - slack <= got.distance <= dense + 1e-12
    i, j = got.pair
    at = [
        p.pose_at(min(max((got.time - t) * v, 0.0), p.length))
        for p, v, t in ((paths[i], speeds[i], t0[i]), (paths[j], speeds[j], t0[j]))
    ]
    assert math.hypot(at[0].x - at[1].x, at[0].y - at[1].y) == pytest.approx(got.distance, abs=1e-9)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"paths": []}, "two or more"),
        ({"speeds": [1.0]}, "speeds"),
        ({"speeds": 0.0}, "speeds"),
        ({"start_times": -1.0}, "start_times"),
        ({"start_times": [0.0, math.nan]}, "start_times"),
        ({"horizon": math.inf}, "horizon"),
        ({"horizon": "soon"}, "horizon"),
    ],
)
def test_bad_input_is_refused(kw, match):
    args = {"paths": [straight((0, 0, 0), 1.0), straight((0, 3, 0), 1.0)], **kw}
    with pytest.raises(ValueError, match=match):
        min_separation(**args)


def test_a_pair_that_starts_in_contact_counts_only_once_it_has_parted():
    from planners.separation import flights, pair_minima

    # side by side 0.2 apart, both straight on: they never part, so the whole flight counts
    a, b = straight((0.0, 0.0, 0.0), 5.0), straight((0.0, 0.2, 0.0), 5.0)
    distance, _ = pair_minima(flights([a, b], [1.0, 1.0]), [(0, 1)], 5.0, [0.5])
    assert distance[0] == pytest.approx(0.2, abs=1e-15)
    # b veers away on a left arc and comes back across a's line: it parts at 0.5, and its
    # closest approach after that is what counts (0 where it crosses a's path, if a is there)
    c = Path((0.0, 0.2, 0.0), 1.0, (Segment("L", math.pi, 1.0), Segment("S", 3.0, INF)))
    moves = flights([a, c], [1.0, 1.0])
    parted, when = pair_minima(moves, [(0, 1)], 5.0, [0.5])
    plain, _ = pair_minima(moves, [(0, 1)], 5.0)
    assert plain[0] == pytest.approx(0.2) and parted[0] >= 0.5 - 1e-12
    ts = np.linspace(0.0, 5.0, 200001)
    d = np.hypot(*(a.pose_at(np.clip(ts, 0, a.length))[:, :2] - c.pose_at(np.clip(ts, 0, c.length))[:, :2]).T)
    after = d[np.flatnonzero(d >= 0.5)[0] :]
    assert parted[0] == pytest.approx(after.min(), abs=1e-4)  # a sample step of 2.5e-5 at relative speed <= 2


def test_a_late_clock_does_not_cost_precision_and_bad_paths_are_refused():
    a, b = straight((0.0, 0.0, 0.0), 4.0), straight((2.5, -2.0, math.pi / 2), 4.0)
    now = min_separation([a, b])
    late = min_separation([a, b], start_times=1e9)
    assert late.distance == pytest.approx(now.distance, abs=1e-12) and late.time == pytest.approx(now.time + 1e9)
    for bad in (None, 3, [a]):
        with pytest.raises(ValueError, match="paths"):
            min_separation(bad)


@pytest.mark.parametrize("speeds", [5e-324, 1e-310, 1e-101, 1e101, 1e308, [1.0, 1e308]])
def test_speeds_whose_flights_leave_the_float_range_are_refused_without_a_warning(speeds):
    a, b = shortest_path((0, 0, 0), (3, 1, 1)), shortest_path((0, 2, 0), (3, 4, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="speeds"):
            min_separation([a, b], speeds=speeds)


def _peak(call):
    """``call()`` and its peak of traced memory (bytes)."""
    import tracemalloc

    tracemalloc.start()
    try:
        out = call()
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_long_arcs_at_one_rate_cost_one_period():
    # two vehicles on circles at the same rate for 1e6 (159,000 turns): their squared
    # distance repeats every 2 pi, and the first period holds its minimum. It cost 32 s and
    # 3.25 GB (cuts of 0.1 rad over the whole flight); now one period's cuts
    a = Path((0.0, 0.0, 0.0), 1.0, (Segment("L", 1e6, 1.0),))  # centre (0, 1)
    b = Path((4.0, 1.0, math.pi), 1.0, (Segment("L", 1e6, 1.0),))  # centre (4, 0)
    got, peak = _peak(lambda: min_separation([a, b]))
    assert got.distance == pytest.approx(math.sqrt(17.0) - 2.0, abs=1e-9) and got.time < 2 * math.pi
    assert peak < 20e6
    # the other way round, at another speed and radius with the same rate, and against a
    # vehicle that has parked: the same first-period minimum as dense sampling finds
    c = Path((4.0, 1.0, math.pi), 2.0, (Segment("R", 2e6, 2.0),))
    parked = Path((5.0, 1.0, 0.0), 1.0, (Segment("S", 1.0, math.inf),))
    for paths, speeds in (([a, c], [1.0, 2.0]), ([a, parked], [1.0, 1.0])):
        got, peak = _peak(lambda paths=paths, speeds=speeds: min_separation(paths, speeds))
        t = np.linspace(0.0, 3 * 2 * math.pi, 400_001)
        xy = [p.pose_at(np.minimum(v * t, p.length))[:, :2] for p, v in zip(paths, speeds)]
        sampled = np.hypot(*(xy[0] - xy[1]).T).min()
        assert sampled - 1e-6 <= got.distance <= sampled + 1e-12 and peak < 20e6


def test_turning_at_different_rates_is_capped_and_within_the_cap_bounded_in_memory():
    from planners.separation import MAX_CUTS, MAX_TURN

    a = Path((0.0, 0.0, 0.0), 1.0, (Segment("L", 1e6, 1.0),))
    b = Path((4.0, 1.0, math.pi), 1.3, (Segment("L", 1e6, 1.3),))  # rates 1 and 1/1.3: no period
    with pytest.raises(ValueError, match="MAX_CUTS"):
        min_separation([a, b])
    # 0.9 MAX_CUTS cuts: evaluated a group of cuts at a time (it held ~330 bytes a cut at once)
    horizon = 0.9 * MAX_CUTS * MAX_TURN
    got, peak = _peak(lambda: min_separation([a, b], horizon=horizon))
    assert peak < 120 * 0.9 * MAX_CUTS
    assert got.distance >= math.hypot(4.0, 1.3) - 2.3 - 1e-12  # the circles' own distance


@pytest.mark.parametrize("seed", range(3))
def test_pair_minima_in_groups_and_chunks_is_every_pair_on_its_own_to_the_bit(seed, monkeypatch):
    # pairs are evaluated in groups of cuts and their motions gathered in chunks: neither
    # may change a pair's answer (small groups and chunks force many of both)
    from planners import separation
    from planners.separation import flights, pair_minima

    rng = np.random.default_rng(seed)
    paths = [
        elongate((*rng.uniform(-3, 3, 2), rng.uniform(-3, 3)), (*rng.uniform(-3, 3, 2), rng.uniform(-3, 3)), 40.0)
        for _ in range(6)
    ]
    moves = flights(paths, rng.uniform(0.5, 2.0, 6))
    pairs = [(i, j) for i in range(6) for j in range(6) if i != j]
    leave = rng.choice([0.0, 0.5, 2.0], len(pairs))
    alone = [
        [pair_minima(moves, [p], 30.0, None if lv is None else [lv]) for p, lv in zip(pairs, ls)]
        for ls in ([None] * len(pairs), leave)
    ]
    for group, rows, batch in ((1 << 18, 1 << 16, 4096), (300, 128, 5)):
        monkeypatch.setattr(separation, "_GROUP", group)
        monkeypatch.setattr(separation, "_ROWS", rows)
        monkeypatch.setattr(separation, "_PAIRS", batch)
        for each, lv in zip(alone, (None, leave)):
            d, w = pair_minima(moves, pairs, 30.0, lv)
            assert np.array_equal(d, [a[0][0] for a in each]) and np.array_equal(w, [a[1][0] for a in each])
