"""planners.words: one word computed alone is the same, to the bit, as in the table of all eight."""

import math

import numpy as np
import pytest

from planners.words import LABELS, SNAP, word_param, word_params


def goals():
    rng = np.random.default_rng(11)
    yield from ((float(x), float(y), float(b)) for x, y, b in rng.uniform([-6, -6, 0], [6, 6, 2 * math.pi], (400, 3)))
    # the degenerate ones: on the start circle, tangent circles, straight ahead, coincident, at 0 and 2 pi
    yield from [(0.0, 0.0, 0.0), (0.0, 0.0, math.pi), (0.0, 2.0, math.pi), (4.0, 0.0, 0.0), (1.0, 1.0, math.pi / 2)]
    yield from [(3.0, 1e-13, 2 * math.pi - 1e-12), (2.0, 0.0, 0.0), (0.0, 4.0, 0.0), (1e-12, 0.0, 2 * math.pi)]


@pytest.mark.parametrize("snap", [SNAP, 0.0])
def test_one_word_is_its_entry_of_the_table(snap):
    found = set()
    for goal in goals():
        table = word_params(*goal, snap=snap)
        for label in LABELS:
            assert word_param(label, *goal, snap=snap) == table[label], (label, goal)
            found.add(table[label] is None)
    assert found == {True, False}  # both words that exist and words that do not were compared


def test_an_unknown_word_is_refused():
    with pytest.raises(ValueError, match="label must be one of"):
        word_param("LSX", 1.0, 2.0, 0.5)
