"""The ``k`` nearest vehicles of every vehicle, in E fleets at once.

Small fleets compare every pair (in blocks, so memory stays linear in N); fleets from
``GRID_FROM`` vehicles bin them on a grid (:func:`dubins_env.sim.grid.bin_cells`) and
compare each with the cells around its own, falling back to every pair only for the
vehicles the grid cannot vouch for. Every route gives the same neighbours: nearest first,
ties by vehicle index.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .grid import bin_cells

FEW_ROUNDS = 4  # neighbours up to which rounds of vector passes pick them (beyond: a partial selection)
FEW_PAIRS = 2048  # distances up to which a stable sort picks the nearest
NO_VEHICLE = np.iinfo(np.intp).max  # index sentinel: no vehicle (fewer candidates than neighbours asked for)
GRID_CHUNK = 2048  # vehicles whose candidates are gathered at once
GRID_GROUP = 128  # vehicles in a group of the grid's below which it joins the next
CROWDED_RUN = 64  # vehicles in three grid cells beyond which the grid gives way to every pair
GRID_FROM = 200  # fleets from this size find their neighbours on a grid
PAIR_BLOCK = 1 << 21  # distances held at once by nearest(): 32 MiB, so memory stays linear in N


def _smallest(d: np.ndarray, k: int) -> np.ndarray:
    """Rows (k, m) of the ``k`` smallest entries of each column of ``d`` (n, m), smallest
    first, ties by row (as a stable sort would give them); ``d`` is spoiled.

    Each round is a few passes along contiguous rows (min, compare, max), which numpy runs
    as vector code; sorting each column instead costs a call per column."""
    n, m = d.shape
    out = np.empty((k, m), dtype=np.intp)
    rank = np.arange(n, 0, -1, dtype=np.uint16 if n < 1 << 16 else np.int64)[:, None]  # n - row
    flat = d.reshape(-1)
    cols = np.arange(m)
    ranked = np.empty(d.shape, dtype=rank.dtype)
    for s in range(k):
        np.multiply(d == np.minimum.reduce(d, axis=0), rank, out=ranked)
        out[s] = n - np.maximum.reduce(ranked, axis=0)  # the first row holding the minimum
        if s + 1 < k:
            flat[out[s] * m + cols] = np.inf
    return out


def _select_rows(dist: np.ndarray, k: int) -> np.ndarray:
    """Columns (r, k) of the ``k`` smallest entries of each row of ``dist`` (r, n), smallest
    first, ties by column: a partial selection, then a stable sort of the chosen (in column
    order); rows where the k-th value is tied beyond the chosen are sorted whole."""
    part = np.sort(np.argpartition(dist, k - 1, axis=1)[:, :k], axis=1)
    chosen = np.take_along_axis(dist, part, axis=1)
    order = np.take_along_axis(part, chosen.argsort(axis=1, kind="stable"), axis=1)
    tied = np.count_nonzero(dist <= chosen.max(axis=1, keepdims=True), axis=1) > k
    if np.count_nonzero(tied):
        order[tied] = dist[tied].argsort(axis=1, kind="stable")[:, :k]
    return order


def _nearest_dense(z: np.ndarray, k: int, block: int) -> np.ndarray:
    """:func:`nearest` by every pair, as (k, E, N)."""
    e, n = z.shape
    if e * n * n <= FEW_PAIRS:  # one sort call beats rounds of passes on a few pairs
        dist = np.abs(z[:, None, :] - z[:, :, None])  # [e, i, j]: |z_j - z_i|
        dist.reshape(e, n * n)[:, :: n + 1] = np.inf  # not oneself
        return dist.argsort(axis=2, kind="stable")[:, :, :k].transpose(2, 0, 1)
    if k > FEW_ROUNDS or e * n * n > block:
        return _nearest_of_rows(z, np.arange(n), k, block)
    # every distance at once: each pair's once (|z_i - z_j| is |z_j - z_i| to the bit, the
    # difference only changes sign), laid out [j, i, env] so that each pair fills two rows
    i, j = _pairs(n)
    zt = np.ascontiguousarray(z.T)
    apart = np.abs(zt[j] - zt[i])
    dist = np.empty((n, n, e))
    dist[j, i] = apart
    dist[i, j] = apart
    own = np.arange(n)
    dist[own, own] = np.inf  # not oneself
    # contiguous again (k, E, N): the gathers by these indices are then twice as fast
    return np.ascontiguousarray(_smallest(dist.reshape(n, -1), k).reshape(k, n, e).transpose(0, 2, 1))


@functools.lru_cache(maxsize=64)
def _pairs(n: int) -> tuple:
    """The pairs ``i < j`` of ``n`` vehicles, as two index arrays."""
    return np.triu_indices(n, 1)


def _nearest_of_rows(z: np.ndarray, rows: np.ndarray, k: int, block: int) -> np.ndarray:
    """The ``k`` nearest (k, E, len(rows)) to the vehicles ``rows`` of every env (``z`` (E, N)),
    from every pair; ``block // (E N)`` rows of distances at a time, so memory stays linear in N."""
    e, n = z.shape
    out = np.empty((k, e, len(rows)), dtype=np.intp)
    step = max(1, block // max(e * n, 1))
    for a in range(0, len(rows), step):
        r = rows[a : a + step]
        own = np.arange(len(r))
        dist = np.abs(z[:, None, :] - z[:, r, None])  # [e, i, j]: |z_j - z_i|
        dist[:, own, r] = np.inf  # not oneself
        if k > FEW_ROUNDS:  # many neighbours: a partial selection per row
            out[:, :, a : a + step] = _select_rows(dist.reshape(-1, n), k).reshape(e, len(r), k).transpose(2, 0, 1)
        else:  # rounds of argmin along each row: the first least entry, ties by index
            envs, mine = np.arange(e)[:, None], own[None, :]
            for s in range(k):
                out[s, :, a : a + step] = nearest = dist.argmin(axis=2)
                if s + 1 < k:
                    dist[envs, mine, nearest] = np.inf
    return out


def _smallest_by_index(dist: np.ndarray, cand: np.ndarray, k: int) -> np.ndarray:
    """For each column of ``dist`` (c, m), the ``cand`` entries (vehicle indices, distinct
    in a column) of its ``k`` smallest distances, ties by vehicle index; ``NO_VEHICLE`` where a
    column has fewer than ``k`` finite distances. ``dist`` and ``cand`` are spoiled."""
    out = np.empty((k, dist.shape[1]), dtype=np.intp)
    for s in range(k):
        least = dist.min(axis=0)
        out[s] = np.where(dist == least, cand, NO_VEHICLE).min(axis=0)
        out[s][np.isinf(least)] = NO_VEHICLE
        if s + 1 < k:
            taken = cand == out[s]
            dist[taken] = np.inf
            cand[taken] = NO_VEHICLE
    return out


def _from_runs(
    z: np.ndarray, order: np.ndarray, mine: np.ndarray, lo: np.ndarray, hi: np.ndarray, k: int
) -> np.ndarray:
    """The ``k`` nearest (k, m) to the vehicles ``mine`` (m,) among the candidates
    ``order[lo[r]:hi[r]]`` of each of their runs ``r`` (``lo``, ``hi``: (R, m)), ties by
    index, ``NO_VEHICLE`` where fewer than ``k`` were found."""
    m, n = len(mine), len(z)
    most = int((hi - lo).max())
    slot = lo[:, None, :] + np.arange(most)[None, :, None]  # (R, most, m)
    inside = (slot < hi[:, None, :]).reshape(-1, m)
    cand = order[np.minimum(slot, n - 1)].reshape(-1, m)
    dist = np.abs(z[cand] - z[mine])  # [c, i]: |z_j - z_i|, j = cand[c, i]
    dist[~inside | (cand == mine)] = np.inf
    return _smallest_by_index(dist, np.where(inside, cand, NO_VEHICLE), k)


def _nearest_grid(z: np.ndarray, k: int, block: int) -> np.ndarray:
    """:func:`nearest` of one env's positions ``z`` (N,) as (k, N), in about N log N.

    Vehicles are binned in square cells of side ``s``, about ``2 k / pi`` vehicles a cell,
    and each looks at the 3 x 3 cells around its own (three runs of three consecutive
    cells in the sorted order): every vehicle outside them is at least ``s`` away, so when
    the k-th nearest found is closer than ``s`` (less a margin for the rounding of the
    binning) the answer is exact. The few vehicles for which it is not look at the 5 x 5
    cells around theirs (exact within ``2 s``), and those still unsure are answered from
    every pair (:func:`_nearest_of_rows`)."""
    n = len(z)
    x, y = z.real, z.imag
    x0, y0 = x.min(), y.min()
    w, h = x.max() - x0, y.max() - y0
    # 2 k vehicles expected within s: the k-th is farther for about 1 in 16 (k = 3; 1 in 7 for
    # k = 1), and those look at the 5 x 5 cells; fewer candidates than 4 k / pi with the 3 x 3
    # cells alone, whose misses were answered from every pair
    per_cell = 2.0 * k / math.pi
    side = max(math.sqrt(w * h * per_cell / n), max(w, h) * per_cell / n)
    if not side > 0.0:  # every vehicle on one point
        return _nearest_dense(z[None], k, block)[:, 0]
    # at most about 7 N / per_cell cells (side is chosen so), in a ring of two empty cells
    key, order, starts, rows_per_env = bin_cells(x[None], y[None], x0, y0, side, 2)
    rows = int(rows_per_env[0])
    # the cells (cx + dx, cy - 1 .. cy + 1) are consecutive keys: one run of order each
    first = key[None, :] + (np.arange(-1, 2) * rows - 1)[:, None]  # (3, N)
    found = np.empty((k, n), dtype=np.intp)
    runs_first = first[:, order]  # vehicles in cell order
    lo_all, hi_all = starts[runs_first], starts[runs_first + 3]
    runs = (hi_all - lo_all).max(axis=0)  # each vehicle's longest run
    crowded = runs > CROWDED_RUN  # a crowd on a few cells: it would be compared with itself anyway
    if np.count_nonzero(crowded):
        found[:, order[crowded]] = _nearest_of_rows(z[None], order[crowded], k, block)[:, 0]
    # vehicles grouped by the length of their longest run, so that each group's candidates are
    # padded to about their own count (fleets that cluster have a few long runs); a group of
    # fewer than GRID_GROUP joins the next, since each group costs a few dozen calls
    low = -1
    for high in (5, 8, 12, 20, CROWDED_RUN):
        group = np.flatnonzero((runs > low) & (runs <= high))
        if len(group) < GRID_GROUP and high < CROWDED_RUN:
            continue
        low = high
        for a in range(0, len(group), GRID_CHUNK):  # in cell order: their runs lie close together
            chunk = group[a : a + GRID_CHUNK]
            found[:, order[chunk]] = _from_runs(z, order, order[chunk], lo_all[:, chunk], hi_all[:, chunk], k)
    # binning rounds positions by a few ulps of the fleet's extent; distances by a few ulps
    margin = 1e-12 * (w + h + side)
    kth = np.abs(z[np.minimum(found[-1], n - 1)] - z)
    unsure = np.flatnonzero((found[-1] == NO_VEHICLE) | ~(kth * (1.0 + 1e-12) < side - margin))
    if len(unsure):  # the 5 x 5 cells around theirs: exact within 2 s
        first = key[unsure] + (np.arange(-2, 3) * rows - 2)[:, None]  # (5, m)
        lo, hi = starts[first], starts[first + 5]
        if int((hi - lo).max()) <= 2 * CROWDED_RUN:
            wider = _from_runs(z, order, unsure, lo, hi, k)
            kth = np.abs(z[np.minimum(wider[-1], n - 1)] - z[unsure])
            sure = (wider[-1] != NO_VEHICLE) & (kth * (1.0 + 1e-12) < 2.0 * side - margin)
            found[:, unsure[sure]] = wider[:, sure]
            unsure = unsure[~sure]
    if len(unsure):
        found[:, unsure] = _nearest_of_rows(z[None], unsure, k, block)[:, 0]
    return found


def nearest(z: np.ndarray, k: int, block: int = PAIR_BLOCK) -> np.ndarray:
    """Indices (E, N, k) of the ``k`` vehicles nearest to each of the positions ``z`` (E, N,
    complex), nearest first, ties by index, oneself left out; distances are ``np.abs`` of
    the complex differences.

    Fleets of fewer than ``GRID_FROM`` vehicles compare every pair, ``block // (E N)`` rows
    at a time, so memory stays linear in N; larger ones search a grid (about N log N, see
    :func:`_nearest_grid`), with every pair only for the vehicles the grid cannot vouch for.
    Each row is exact either way, so the answer depends neither on ``block`` nor on the path.
    """
    return np.moveaxis(nearest_by_rank(z, k, block), 0, -1)


def nearest_by_rank(z: np.ndarray, k: int, block: int = PAIR_BLOCK) -> np.ndarray:
    """:func:`nearest` as (k, E, N): every pair for small fleets, a grid for large ones."""
    e, n = z.shape
    if n < GRID_FROM or k == 0 or k > FEW_ROUNDS:  # the grid is for the few nearest of many
        return _nearest_dense(z, k, block)
    return np.stack([_nearest_grid(z[env], k, block) for env in range(e)], axis=1)
