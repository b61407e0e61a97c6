"""planners.deconflict: which options keep a fleet apart (sampled proofs, exact decisions)
and the search that picks one option per vehicle."""

import math

import numpy as np
import pytest

from planners import Path, Segment
from planners.deconflict import BAND, Compatibility, choose, widest
from planners.elongation import elongations
from planners.separation import flights, pair_minima

INF = math.inf


def straight(start, length):
    return Path(start, 1.0, (Segment("S", length, INF),))


def random_options(seed, n=4):
    rng = np.random.default_rng(seed)
    options = []
    for _ in range(n):
        start = (*rng.uniform(-2.5, 2.5, 2), rng.uniform(0, 2 * math.pi))
        goal = (*rng.uniform(-2.5, 2.5, 2), rng.uniform(0, 2 * math.pi))
        options.append(elongations(start, goal, 14.0))
    return options


@pytest.mark.parametrize("seed", range(4))
def test_apart_agrees_with_the_exact_closest_approach_of_every_option_pair(seed):
    # vehicles crowded in a 5 x 5 box on 14-unit paths: many option pairs are near the
    # separation, so the sampled proofs and the exact band are both exercised
    options, separation = random_options(seed), 0.7
    fit = Compatibility(options, [1.0] * 4, 14.0, separation, np.zeros((4, 4)))
    flat = [m for o in options for m in flights(o, [1.0] * len(o))]
    first = np.cumsum([0] + [len(o) for o in options])
    near = 0
    for i in range(4):
        for j in range(i + 1, 4):
            pairs = [(first[i] + a, first[j] + b) for a in range(len(options[i])) for b in range(len(options[j]))]
            exact, _ = pair_minima(flat, pairs, 14.0)
            exact = exact.reshape(len(options[i]), len(options[j]))
            assert np.array_equal(fit.apart[i, j], exact >= separation)
            assert np.array_equal(fit.apart[j, i], fit.apart[i, j].T)
            got = fit.distance[i, j]
            band = (exact >= separation) & (exact < separation * (1 + BAND))
            assert np.allclose(got[band], exact[band], rtol=0, atol=1e-9)  # exact where it decides
            # elsewhere a sampled distance they do reach (or inf: never that close at the same
            # time), below the separation at most BAND * separation above the exact one
            assert np.all(got >= exact - 1e-9)
            low = got < separation
            assert np.all(got[low] <= exact[low] + BAND * separation + 1e-9)
            near += int(np.count_nonzero(np.abs(exact - separation) < BAND * separation))
    assert near > 0


class Table:
    """A made-up compatibility: option pairs marked apart or not."""

    def __init__(self, sizes, conflicts):
        self.sizes = sizes
        self.distance = {}
        for i in range(len(sizes)):
            for j in range(len(sizes)):
                if i != j:
                    self.distance[i, j] = np.full((sizes[i], sizes[j]), 10.0)
        for (i, a, j, b), d in conflicts.items():
            self.distance[i, j][a, b] = self.distance[j, i][b, a] = d
        self.apart = {key: d >= 1.0 for key, d in self.distance.items()}


def test_the_search_keeps_first_options_when_they_are_apart():
    assert choose(Table([3, 3, 3], {})) == [0, 0, 0]


def test_the_search_backtracks_to_a_choice_that_keeps_every_pair_apart():
    # 0's first option clashes with 1's first two; 1's last clashes with 2's first: the
    # only choices apart keep 0 on option 0 only if 1 takes 2 and 2 takes 1
    conflicts = {(0, 0, 1, 0): 0.0, (0, 0, 1, 1): 0.0, (1, 2, 2, 0): 0.0}
    got = choose(Table([2, 3, 2], conflicts))
    assert got == [0, 2, 1]
    table = Table([2, 3, 2], conflicts)
    for i in range(3):
        for j in range(3):
            if i != j:
                assert table.apart[i, j][got[i], got[j]]


def test_the_search_says_none_when_no_choice_exists_and_widest_keeps_the_most_distance():
    # two vehicles with one option each, 0.4 apart: nothing keeps 1.0
    table = Table([1, 1], {(0, 0, 1, 0): 0.4})
    assert choose(table) is None
    # with two options each, the best choice keeps 0.8 (of 0.3, 0.5, 0.8, 0.2)
    table = Table([2, 2], {(0, 0, 1, 0): 0.3, (0, 0, 1, 1): 0.5, (0, 1, 1, 0): 0.8, (0, 1, 1, 1): 0.2})
    assert choose(table) is None
    assert widest(table, 1.0) == [1, 0]


def test_vehicles_whose_reach_is_far_apart_are_never_compared_in_detail():
    a, b = straight((0.0, 0.0, 0.0), 5.0), straight((0.0, 10.0, 0.0), 5.0)
    fit = Compatibility([[a], [b]], [1.0, 1.0], 5.0, 1.0, np.zeros((2, 2)))
    assert fit.distance[0, 1][0, 0] == INF and fit.apart[0, 1][0, 0]
