"""sim.neighbours: nearest neighbours, by blocks of every pair and on a grid for large fleets."""

import numpy as np
import pytest


def test_nearest_neighbours_in_blocks_are_those_of_one_pass():
    # memory stays linear in N because rows are taken a block at a time; the answer,
    # ties included, must not depend on the block
    from dubins_env.sim.neighbours import nearest

    rng = np.random.default_rng(4)
    z = rng.normal(size=(3, 400)) + 1j * rng.normal(size=(3, 400))
    z[0, 5] = z[0, 6] = z[0, 7]  # exact ties
    one_pass = nearest(z, 6, block=3 * 400 * 400)
    for block in (1, 999, 3 * 400 * 17):
        assert np.array_equal(nearest(z, 6, block=block), one_pass)
    d = np.abs(z[:, :, None] - z[:, None, :])
    d[:, np.arange(400), np.arange(400)] = np.inf
    assert np.allclose(np.take_along_axis(d, one_pass, axis=2), np.sort(d, axis=2)[:, :, :6])


def _nearest_by_sorting(z, k):
    """The reference: every pair, sorted by (np.abs distance, index)."""
    e, n = z.shape
    d = np.abs(z[:, None, :] - z[:, :, None])
    d[:, np.arange(n), np.arange(n)] = np.inf
    return np.argsort(d, axis=2, kind="stable")[:, :, :k]


@pytest.mark.parametrize("layout", ["uniform", "lattice", "line", "crowd", "far", "coincident", "offset"])
def test_the_neighbour_grid_of_large_fleets_is_exact_ties_included(layout):
    # fleets from GRID_FROM vehicles look for neighbours on a grid (about N log N); the answer
    # is the one of every pair, nearest first and ties by index, whatever the layout
    from dubins_env.sim.neighbours import GRID_FROM, nearest

    rng = np.random.default_rng(7)
    n = 3 * GRID_FROM
    if layout == "uniform":
        z = rng.uniform(-20, 20, n) + 1j * rng.uniform(-20, 20, n)
    elif layout == "lattice":  # exact ties everywhere
        z = 2.0 * (np.arange(n) % 25 + 1j * (np.arange(n) // 25))
    elif layout == "line":  # a formation line: one cell high
        z = 2.0 * np.arange(n) + 1j * rng.normal(0, 1e-3, n)
    elif layout == "crowd":  # half the fleet within 0.01: the crowded cells are answered from every pair
        z = np.where(np.arange(n) < n // 2, rng.normal(0, 0.01, n), rng.uniform(-50, 50, n)) + 1j * rng.uniform(
            -1, 1, n
        )
    elif layout == "far":  # a few vehicles far from the rest: their k-th nearest is beyond the grid's reach
        z = rng.uniform(-10, 10, n) + 1j * rng.uniform(-10, 10, n)
        z[:3] = [30.0, 37.0, 44.0]
    elif layout == "offset":  # far from the origin: binning must not round a vehicle into the wrong cell
        z = 1e7 * (1 + 1j) + rng.uniform(-20, 20, n) + 1j * rng.uniform(-20, 20, n)
    else:
        z = np.zeros(n, complex)
        z[::2] = 1 + 1j
    for k in (1, 3, 5):
        assert np.array_equal(nearest(z[None], k), _nearest_by_sorting(z[None], k)), k


def test_the_neighbour_grid_is_exact_on_clustered_fleets_with_strays():
    # clusters leave strays whose k-th nearest is beyond the 3 x 3 cells: the 5 x 5 cells
    # vouch for those within two cells (a nearer vehicle could lie just outside them at any
    # further distance), the rest are answered from every pair
    from dubins_env.sim.neighbours import nearest

    rng = np.random.default_rng(3)
    for trial in range(60):
        n, m = int(rng.integers(200, 400)), int(rng.integers(1, 20))
        centres = rng.uniform(-50, 50, m) + 1j * rng.uniform(-50, 50, m)
        z = (
            centres[rng.integers(0, m, n)]
            + rng.normal(0, rng.uniform(0.2, 3), n)
            + 1j * rng.normal(0, rng.uniform(0.2, 3), n)
        )
        stray = rng.random(n) < 0.05
        z[stray] = rng.uniform(-60, 60, stray.sum()) + 1j * rng.uniform(-60, 60, stray.sum())
        every = _nearest_by_sorting(z[None], 4)  # sorted once: its first k columns are the k nearest
        for k in (1, 2, 3, 4):
            assert np.array_equal(nearest(z[None], k), every[:, :, :k]), (trial, k)
