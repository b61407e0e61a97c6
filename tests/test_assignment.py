"""planners.assign_slots: the bottleneck assignment of vehicles to slots."""

import itertools
import warnings

import numpy as np
import pytest

from planners import assign_slots, feasible_lengths
from planners.assignment import assignment_time
from planners.paper import CASES, MIN_COMMON, goals


@pytest.mark.parametrize("seed", range(25))
def test_assignment_is_optimal_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 6))
    starts = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(-3, 3, n), rng.uniform(0, 6.28, n)])
    slots = np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), np.zeros(n)])
    v = rng.uniform(0.5, 2.0, n)
    a = assign_slots(starts, slots, speeds=v)
    best = min(assignment_time(starts, slots, p, speeds=v) for p in itertools.permutations(range(n)))
    assert a.arrival_time == pytest.approx(best, abs=1e-9)
    assert sorted(a.slot_of) == list(range(n))
    assert assignment_time(starts, slots, a.slot_of, speeds=v) == pytest.approx(a.arrival_time, abs=1e-9)


def test_assignment_beats_the_paper_fixed_assignment():
    for case in "ABC":
        a = assign_slots(CASES[case], goals())
        assert a.arrival_time <= MIN_COMMON[case] + 1e-4
    assert assign_slots(CASES["A"], goals()).arrival_time < 8.0  # 9.7219 with the paper's assignment


def test_the_assignment_hands_on_the_chosen_pairs_feasible_sets():
    rng = np.random.default_rng(4)
    starts = np.column_stack([rng.uniform(-3, 3, 5), rng.uniform(-3, 3, 5), rng.uniform(0, 6.28, 5)])
    slots = np.column_stack([rng.uniform(-2, 2, 5), rng.uniform(-2, 2, 5), np.zeros(5)])
    a = assign_slots(starts, slots, radii=[1.0, 0.5, 2.0, 1.0, 1.5])
    assert len(a.feasible.lm) == 5 and list(a.slot_of) != list(range(5))  # not the identity
    for i, (j, fs) in enumerate(zip(a.slot_of, a.feasible.sets())):
        exact = feasible_lengths(starts[i], slots[j], [1.0, 0.5, 2.0, 1.0, 1.5][i])
        assert len(fs.intervals) == len(exact.intervals)
        for got, want in zip(fs.intervals, exact.intervals):
            assert got == pytest.approx(want, rel=1e-12)


def test_a_separated_assignment_that_cannot_keep_apart_returns_its_best_attempt(monkeypatch):
    import planners.schedule

    monkeypatch.setattr(planners.schedule, "SEPARATION_HORIZON", 1.03)  # keeps the test short
    starts, slots = [(0.0, 0.0, 0.0), (0.0, 5.0, 0.0)], [(6.0, 0.0, 0.0), (6.0, 1.0, 0.0)]
    got = assign_slots(starts, slots, separation=1.5)  # slots 1 apart are never 1.5 apart
    assert got.arrival_time >= assign_slots(starts, slots).arrival_time
    late = assign_slots(starts, slots, lower=8.0, separation=0.5)  # from a window's start on
    assert late.arrival_time >= 8.0


def test_slots_closer_than_the_separation_are_said_at_once():
    import time

    starts = [(0.0, 0.0, 0.0), (0.0, 5.0, 0.0), (3.0, 8.0, 1.0), (-4.0, 2.0, 2.0)]
    slots = [(6.0, 0.0, 0.0), (6.0, 1.0, 0.0), (8.0, 0.0, 0.0), (8.0, 1.0, 0.0)]
    began = time.perf_counter()
    got = assign_slots(starts, slots, separation=1.5)  # no assignment keeps slots 1 apart 1.5 apart
    assert time.perf_counter() - began < 5.0  # no search over swaps (it took 12 s)
    assert got.min_separation < 1.5 and got.slot_of == assign_slots(starts, slots).slot_of
    assert assign_slots(starts, slots).min_separation is None


@pytest.mark.parametrize(
    "kw", [dict(separation=5e-324), dict(separation=1e-310), dict(speeds=5e-324), dict(speeds=1e308)]
)
def test_tiny_separations_and_speeds_are_refused_without_a_warning(kw):
    # separation=5e-324 warned (a division by its underflowed sampling step), speeds=5e-324
    # overflowed the times and ended in an AssertionError
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="separation|speeds"):
            assign_slots(CASES["A"], goals(), **kw)
