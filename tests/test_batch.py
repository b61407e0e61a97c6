"""planners.batch agrees with the scalar API to 1e-12, on random and degenerate inputs."""

import math

import numpy as np
import pytest

from planners import batch, batch_elongation, blocks, feasible_lengths, shortest_length
from planners.dubins import best, candidates
from planners.feasible import REGIONS
from planners.words import relative

from .helpers import left_arc_goal, right_arc_goal


def _close(a, b):
    return a == b or abs(a - b) <= 1e-12 * max(1.0, abs(a))


def _check(starts, goals, radii):
    lengths, words = batch.shortest_lengths(starts, goals, radii, words=True)
    fb = batch.feasible_lengths(starts, goals, radii)
    for i in range(len(starts)):
        fs = feasible_lengths(starts[i], goals[i], radii[i])
        assert _close(lengths[i], shortest_length(starts[i], goals[i], radii[i])), i
        assert _close(fb.lm[i], fs.lm) and _close(fb.l1[i], fs.l1) and _close(fb.l2[i], fs.l2), (i, fs)
        assert REGIONS[fb.region[i]] == fs.region, (i, fs)
        hi = fs.intervals[0][1]
        lo2 = fs.intervals[1][0] if len(fs.intervals) > 1 else math.inf
        assert _close(fb.first_hi[i], hi) and _close(fb.second_lo[i], lo2), (i, fs)
        label, _ = best(candidates(*relative(starts[i], goals[i], radii[i])))
        assert words[i] == label, (i, words[i], label)


@pytest.mark.parametrize("seed", range(3))
def test_random_queries_match_the_scalar_api(seed):
    rng = np.random.default_rng(seed)
    m = 3000
    starts = np.column_stack([rng.uniform(-5, 5, m), rng.uniform(-5, 5, m), rng.uniform(-7, 7, m)])
    goals = np.column_stack([rng.uniform(-5, 5, m), rng.uniform(-5, 5, m), rng.uniform(-7, 7, m)])
    near = rng.random(m) < 0.5
    goals[near, :2] = starts[near, :2] + rng.uniform(-1.5, 1.5, (near.sum(), 2))
    _check(starts, goals, rng.choice([0.5, 1.0, 2.0], m))


def test_degenerate_queries_match_the_scalar_api():
    starts, goals = [], []
    for th in (0.0, 1e-12, -1e-12, 2.0, 2 * math.pi - 1e-13):
        s = (1.0, -2.0, th)
        for a in (1e-6, 1.0, math.pi, 4.0):
            starts += [s, s]
            goals += [left_arc_goal(s, a), right_arc_goal(s, a)]
        for d in (1e-9, 0.5, 2.0, 4.0, 40.0):  # straight ahead
            starts.append(s)
            goals.append((s[0] + d * math.cos(th), s[1] + d * math.sin(th), th))
        starts += [s, s, s, s]
        goals += [
            s,
            (s[0], s[1], th + 2 * math.pi),
            (s[0] - 2 * math.sin(th) * 0, s[1], th + math.pi),
            (s[0] + 1e-7, s[1], th + 1e-7),
        ]
    starts += [(0, 0, 0), (0, 0, 0), (0, 0, 1e-12), (5.1367, 0, 0), (1e6, 1e6, 0.3)]
    goals += [(0, 2, math.pi), (4, 0, 0), (-2, 0, 0), (7.1367, 2, 0), (1e6 + 2, 1e6 + 1, 1.0)]
    starts, goals = np.array(starts, dtype=float), np.array(goals, dtype=float)
    _check(starts, goals, np.ones(len(starts)))


def test_contains_and_chunked_large_batches():
    rng = np.random.default_rng(7)
    m = 70000  # more than two blocks: runs on the thread pool
    starts = np.column_stack([rng.uniform(-3, 3, m), rng.uniform(-3, 3, m), rng.uniform(0, 6.3, m)])
    goals = starts + np.column_stack([rng.uniform(-1, 1, m), rng.uniform(-1, 1, m), rng.uniform(-1, 1, m)])
    fb = batch.feasible_lengths(starts, goals)
    probe = fb.lm + rng.uniform(0, 8, m)
    inside = fb.contains(probe)
    for i in rng.choice(m, 300, replace=False):
        assert inside[i] == (probe[i] in feasible_lengths(starts[i], goals[i]))
    assert np.array_equal(batch.shortest_lengths(starts, goals), fb.lm)


@pytest.mark.parametrize("m", [32769, 70001, 100003])
def test_blocks_on_the_thread_pool_answer_every_query_as_one_call_would(m):
    # the calling thread and the pool take blocks from a shared queue: every block is
    # answered once, in its place (the outputs start as np.empty, so a block left out
    # would show as garbage). Slices of 20,000 queries are one call each (below SPLIT),
    # cut elsewhere than the blocks are
    assert m > blocks.SPLIT
    rng = np.random.default_rng(m)
    starts = np.column_stack([rng.uniform(-4, 4, (m, 2)), rng.uniform(-7, 7, m)])
    goals = np.column_stack([rng.uniform(-4, 4, (m, 2)), rng.uniform(-7, 7, m)])

    def sliced(func):
        parts = [func(starts[k : k + 20000], goals[k : k + 20000]) for k in range(0, m, 20000)]
        return [np.concatenate(field) for field in zip(*parts)]

    assert np.array_equal(batch.shortest_lengths(starts, goals), sliced(lambda s, g: [batch.shortest_lengths(s, g)])[0])
    lengths, labels = batch.shortest_lengths(starts, goals, words=True)
    want_lengths, want_labels = sliced(lambda s, g: batch.shortest_lengths(s, g, words=True))
    assert np.array_equal(lengths, want_lengths) and np.array_equal(labels, want_labels)
    fb = batch.feasible_lengths(starts, goals)
    assert all(np.array_equal(a, b, equal_nan=True) for a, b in zip(fb, sliced(batch.feasible_lengths)))


def test_a_failing_block_fails_the_call():
    seen = []

    def func(s, g, r, outs):
        seen.append(len(r))
        if s[0, 0] == 1.0:
            raise RuntimeError("this block")
        outs[0][:] = 0.0

    m = 100000
    s = np.zeros((m, 3))
    s[(m // 4) * 3 :, 0] = 1.0  # the last quarter's block raises, whichever thread takes it
    with pytest.raises(RuntimeError, match="this block"):
        blocks.map_blocks(func, s, s, np.ones(m), [np.empty(m)])
    assert len(seen) == -(-m // blocks.BLOCK) and sum(seen) == m  # the others still ran


def test_a_forked_child_plans_large_batches():
    # the pool's threads do not survive a fork: a child (multiprocessing's default start on
    # Linux before Python 3.14, gymnasium's AsyncVectorEnv, SubprocVecEnv) must not wait
    # for them
    import multiprocessing

    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("no fork on this platform")
    rng = np.random.default_rng(11)
    m = 3 * blocks.BLOCK + 5
    starts, goals = rng.uniform(-4, 4, (m, 3)), rng.uniform(-4, 4, (m, 3))
    want = batch.shortest_lengths(starts, goals)  # the parent's pool exists from here
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_plan_in_child, args=(queue, starts, goals))
    child.start()
    try:
        got = queue.get(timeout=60)  # before join: the child exits once its result is read
    except Exception:
        child.kill()
        pytest.fail("the forked child hung")
    child.join(30)
    assert child.exitcode == 0 and np.array_equal(got, want)


def test_callers_on_several_threads_share_the_pool():
    # each caller computes its own blocks and waits only for those a pool thread took: two
    # callers at once neither deadlock nor mix their outputs
    import threading

    rng = np.random.default_rng(12)
    m = 2 * blocks.BLOCK + 77
    problems = [(rng.uniform(-4, 4, (m, 3)), rng.uniform(-4, 4, (m, 3))) for _ in range(4)]
    want = [batch.shortest_lengths(s, g) for s, g in problems]
    got = [None] * 4

    def call(k):
        got[k] = batch.shortest_lengths(*problems[k])

    threads = [threading.Thread(target=call, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert not any(t.is_alive() for t in threads)
    assert all(np.array_equal(a, b) for a, b in zip(got, want))


def _plan_in_child(queue, starts, goals):
    queue.put(batch.shortest_lengths(starts, goals))


def test_bad_batches_raise():
    with pytest.raises(ValueError, match="shape"):
        batch.shortest_lengths(np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="finite"):
        batch.feasible_lengths(np.full((2, 3), np.nan), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="radius"):
        batch.shortest_lengths(np.zeros((2, 3)), np.ones((2, 3)), radius=[1.0, -1.0])


def test_batch_elongate_builds_exact_paths_and_names_an_infeasible_query():
    from planners import InfeasibleLengthError, verify_path

    rng = np.random.default_rng(11)
    m = 400
    starts = np.column_stack([rng.uniform(-4, 4, m), rng.uniform(-4, 4, m), rng.uniform(-3.2, 3.2, m)])
    goals = starts + np.column_stack([rng.uniform(-2, 2, m), rng.uniform(-2, 2, m), rng.uniform(-3, 3, m)])
    fb = batch.feasible_lengths(starts, goals)
    pick = rng.integers(0, 4, m)
    lengths = np.select(
        [pick == 0, pick == 1, pick == 2],
        [
            fb.lm,
            fb.lm + 2 * np.pi + rng.uniform(0, 5, m),
            np.where(np.isfinite(fb.second_lo), fb.second_lo, fb.lm + 1.0),
        ],
        fb.lm + 0.5 * (np.minimum(fb.first_hi, fb.lm + 3) - fb.lm),
    )
    paths = batch_elongation.elongate(starts, goals, lengths)
    for i in range(m):
        verify_path(paths[i], starts[i], goals[i], 1.0, length=lengths[i])
    gap = np.flatnonzero(np.isfinite(fb.second_lo) & (fb.second_lo > fb.first_hi + 1e-6))
    bad = lengths.copy()
    bad[gap[0]] = 0.5 * (fb.first_hi[gap[0]] + fb.second_lo[gap[0]])
    with pytest.raises(InfeasibleLengthError, match=f"query {gap[0]}"):
        batch_elongation.elongate(starts, goals, bad)


def test_batch_refuses_what_numpy_would_cast_or_broadcast():
    import pytest

    from planners import batch

    starts = np.zeros((4, 3))
    goals = np.ones((4, 3))
    fb = batch.feasible_lengths(starts, goals)
    with pytest.raises(ValueError, match="lengths"):
        fb.contains(np.full((4, 1), 3.0))  # would broadcast to (4, 4)
    assert fb.contains(3.0).shape == (4,) and fb.contains(np.full(4, 3.0)).shape == (4,)
    with pytest.raises(ValueError, match="real"):
        batch.shortest_lengths(starts.astype(complex), goals)
    with pytest.raises(ValueError, match="real"):
        batch.shortest_lengths(starts, goals, radius=True)
    with pytest.raises(ValueError, match="radius"):
        batch.shortest_lengths(starts, goals, radius=np.ones(3))
    with pytest.raises(ValueError, match="lengths"):
        batch_elongation.elongate(starts, goals, np.full((4, 1), 9.0))


def _crafted_queries():
    """Goals on and around every snapping threshold, pure arcs, coincident and CCC-shortest
    pairs, from starts anywhere, at several radii."""
    import random

    from .test_snapping import KINDS, OFFSETS, threshold_goal

    rng = random.Random(11)
    starts, goals, radii = [], [], []
    for kind in KINDS:
        for offset in OFFSETS:
            gx, gy, gth = threshold_goal(kind, rng, offset)
            for r in (1.0, 1e-3, 250.0):
                sx, sy, sth = rng.uniform(-3, 3) * r, rng.uniform(-3, 3) * r, rng.choice([0.0, math.pi, -math.pi, 2.5])
                c, s = math.cos(sth), math.sin(sth)
                starts.append((sx, sy, sth))
                goals.append((sx + r * (c * gx - s * gy), sy + r * (s * gx + c * gy), sth + gth))
                radii.append(r)
    for th in (0.0, math.pi, -math.pi, 2 * math.pi):
        s = (0.5, -1.0, th)
        for a in (0.0, 1e-11, 1.0, math.pi, 2 * math.pi - 1e-11, 2 * math.pi):
            starts += [s, s]
            goals += [left_arc_goal(s, a), right_arc_goal(s, a)]
            radii += [1.0, 1.0]
        for goal in ((0.5, -1.0, th), (0.5, -0.5, th + math.pi), (0.9, -1.2, th + 3.0), (0.5, -1.0 + 1e-11, th)):
            starts.append(s)
            goals.append(goal)
            radii.append(1.0)
    return np.array(starts), np.array(goals), np.array(radii)


def test_the_fast_paths_give_the_same_lengths_to_the_bit():
    # shortest_lengths skips the tie-break and the CCC words whose floor is above the
    # shortest CSC length; the words' own path (every CCC word, as planners.elongation uses
    # it) and feasible_lengths must give the very same doubles
    starts, goals, radii = _crafted_queries()
    rng = np.random.default_rng(5)
    m = 4000
    near = np.column_stack([rng.uniform(-3, 3, m), rng.uniform(-3, 3, m), rng.uniform(-7, 7, m)])
    starts = np.vstack([starts, near])
    goals = np.vstack([goals, near + np.column_stack([rng.uniform(-2.5, 2.5, (m, 2)), rng.uniform(-7, 7, m)])])
    radii = np.concatenate([radii, np.ones(m)])
    lengths = batch.shortest_lengths(starts, goals, radii)
    words_lengths, _ = batch.shortest_lengths(starts, goals, radii, words=True)
    assert np.array_equal(lengths, words_lengths)
    assert np.array_equal(lengths, batch.feasible_lengths(starts, goals, radii).lm)
    words = batch.words(*batch.relative(starts, goals, radii))
    candidates = [t + p + q if k < 4 else np.where(p > np.pi, t + p + q, np.nan) for k, (t, p, q) in enumerate(words)]
    assert np.array_equal(lengths, radii * np.nanmin(candidates, axis=0))


def _word_minima(starts, goals, radii):
    """The shortest CSC and the shortest CCC length (with a major middle arc, the only CCC
    that can be shortest) of each query, in radii, from every word: planners.batch.words
    computes each CCC word, no floor skips any."""
    words = batch.words(*batch.relative(starts, goals, radii))
    csc = np.nanmin([t + p + q for t, p, q in words[:4]], axis=0)  # LSL and RSR always exist
    with np.errstate(invalid="ignore"):
        majors = [np.where(p > np.pi, t + p + q, np.nan) for t, p, q in words[4:]]
    ccc = np.fmin.reduce(majors, axis=0)
    return csc, ccc


def _ccc_csc_borders(n=400, steps=60):
    """Queries a hair on the CCC side of where the shortest CCC word and the shortest CSC
    one are equally long (bisection between a goal where CCC is shorter and one where CSC
    is, from the same start), with the margin by which CCC is shorter there (radii)."""
    rng = np.random.default_rng(21)
    starts = np.column_stack([rng.uniform(-2, 2, (40 * n, 2)), rng.uniform(-4, 4, 40 * n)])
    goals = starts + np.column_stack([rng.uniform(-2.5, 2.5, (40 * n, 2)), rng.uniform(-4, 4, 40 * n)])
    radii = np.ones(len(starts))
    csc, ccc = _word_minima(starts, goals, radii)
    rows = np.flatnonzero(ccc < csc)[:n]
    s, lo = starts[rows], goals[rows]
    hi = lo + np.column_stack([rng.uniform(-2, 2, (len(rows), 2)), rng.uniform(-1, 1, len(rows))])
    csc, ccc = _word_minima(s, hi, radii[: len(rows)])
    keep = ~(ccc < csc)
    s, lo, hi, r = s[keep], lo[keep], hi[keep], radii[: keep.sum()]
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        csc, ccc = _word_minima(s, mid, r)
        shorter = (ccc < csc)[:, None]
        lo, hi = np.where(shorter, mid, lo), np.where(shorter, hi, mid)
    csc, ccc = _word_minima(s, lo, r)
    return s, lo, r, csc - ccc


def test_the_ccc_floor_never_skips_a_shortest_ccc_word():
    # shortest_lengths and feasible_lengths compute a CCC word only where a floor on its
    # length is below the shortest CSC one: the floor must be below every CCC word that can
    # be shortest, also where it is shorter than every CSC word by a hair (a floor too high
    # by 1e-15 radii would show there)
    starts, goals, radii, margin = _ccc_csc_borders()
    assert np.all(margin > 0.0) and np.sum(margin < 1e-13) >= 50  # where the lengths cross, not jump
    for s, g, r in ((starts, goals, radii), _crafted_queries()):
        csc, ccc = _word_minima(s, g, r)
        want = r * np.fmin(csc, ccc)
        assert np.array_equal(batch.shortest_lengths(s, g, r), want)
        assert np.array_equal(batch.shortest_lengths(s, g, r, words=True)[0], want)
        assert np.array_equal(batch.feasible_lengths(s, g, r).lm, want)


def test_the_mod_shortcuts_agree_to_the_bit_with_the_general_rule():
    # the snap to 0 near 0 and 2 pi is two comparisons with bounds found by bisection, and
    # an atan2 in [-pi, pi] is taken modulo 2 pi by adding 2 pi to the negative ones
    from planners.words import SNAP

    def general(a):
        a = a - 2 * np.pi * np.floor(a * (1.0 / (2 * np.pi)))
        a[np.abs(a - np.pi) > np.pi - SNAP] = 0.0
        return a

    edges = []
    for x in (batch.MOD_LO, batch.MOD_HI, SNAP, 2 * np.pi - SNAP, 0.0, 2 * np.pi, np.pi):
        edges += [x, -x]
        for direction in (-np.inf, np.inf):
            y = x
            for _ in range(40):
                y = np.nextafter(y, direction)
                edges += [y, -y]
    rng = np.random.default_rng(0)
    a = np.concatenate([edges, [5e-324, -5e-324, 1e-300, -1e-300], rng.uniform(-np.pi, np.pi, 10000)])
    a = np.clip(a, -np.pi, np.pi)
    wide = np.concatenate([a, rng.uniform(-7, 14, 10000), np.array(edges) + 2 * np.pi])
    snapped = batch.snap_2pi(wide - 2 * np.pi * np.floor(wide * (1.0 / (2 * np.pi))))
    assert np.array_equal(snapped, general(wide))
    assert np.array_equal(batch.mod_2pi(wide), general(wide))
    assert np.array_equal(batch.snap_2pi((a < 0) * (2 * np.pi) + a), general(a))
    assert np.array_equal(batch.snap_2pi((a > 0) * (2 * np.pi) - a), general(-a))


@pytest.mark.parametrize("radius", [-1.0, math.nan, 0.0, math.inf, 1e101, 1e-101, [1.0, -1.0]])
@pytest.mark.parametrize("m", [0, 1])
def test_a_bad_radius_is_refused_by_empty_batches_too(radius, m):
    # an empty batch returned before the radius was checked
    starts, goals = np.zeros((m, 3)), np.ones((m, 3))
    calls = (
        batch.shortest_lengths,
        batch.feasible_lengths,
        batch.shortest_words,
        lambda s, g, radius: batch_elongation.elongate(s, g, np.full(m, 10.0), radius),
    )
    for call in calls:
        with pytest.raises(ValueError, match="radius"):
            call(starts, goals, radius=radius)


def test_empty_batches_with_a_good_radius_answer_empty():
    empty = np.zeros((0, 3))
    assert batch.shortest_lengths(empty, empty, radius=2.0).shape == (0,)
    assert batch.feasible_lengths(empty, empty, radius=np.zeros(0)).lm.shape == (0,)
    assert batch_elongation.elongate(empty, empty, np.zeros(0), 1.0) == []
