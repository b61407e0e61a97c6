"""The batched simulation core: ``E`` environments x ``N`` vehicles as numpy arrays.

Kinematics are integrated exactly: over a step of length ``dt`` a vehicle with speed
``v``, turning radius ``r`` and command ``u`` in ``[-1, 1]`` flies an arc of curvature
``u / r`` (a straight for ``u = 0``), evaluated in closed form with the chord
``v dt sinc(phi / 2)`` along the mean heading, so positions match the analytic arc to
rounding whatever ``dt`` is. Headings are kept wrapped to ``[-pi, pi)``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from planners.constants import TWO_PI
from planners.kinematics import arc_step, last_duration, step_durations

NOT_YET = -1.0  # arrival times and spreads that are not defined (yet): a time no episode has
FEW_ROUNDS = 4  # neighbours up to which rounds of vector passes pick them (beyond: a partial selection)
FEW_PAIRS = 2048  # distances up to which a stable sort picks the nearest
NONE = np.iinfo(np.intp).max  # no vehicle
GRID_CHUNK = 2048  # vehicles whose candidates are gathered at once
GRID_GROUP = 128  # vehicles in a group of the grid's below which it joins the next
CROWDED_RUN = 64  # vehicles in three grid cells beyond which the grid gives way to every pair
GRID_FROM = 200  # fleets from this size find their neighbours on a grid
PAIR_BLOCK = 1 << 21  # distances held at once by nearest(): 32 MiB, so memory stays linear in N
SMALL = 256  # arrays up to which one costly call beats a few cheap passes that avoid it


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
        dist.reshape(e, n * n)[:, ::n + 1] = np.inf  # not oneself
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
        r = rows[a:a + step]
        own = np.arange(len(r))
        dist = np.abs(z[:, None, :] - z[:, r, None])  # [e, i, j]: |z_j - z_i|
        dist[:, own, r] = np.inf  # not oneself
        if k > FEW_ROUNDS:  # many neighbours: a partial selection per row
            out[:, :, a:a + step] = _select_rows(dist.reshape(-1, n), k).reshape(e, len(r), k).transpose(2, 0, 1)
        else:  # rounds of argmin along each row: the first least entry, ties by index
            envs, mine = np.arange(e)[:, None], own[None, :]
            for s in range(k):
                out[s, :, a:a + step] = nearest = dist.argmin(axis=2)
                if s + 1 < k:
                    dist[envs, mine, nearest] = np.inf
    return out


def _smallest_by_index(dist: np.ndarray, cand: np.ndarray, k: int) -> np.ndarray:
    """For each column of ``dist`` (c, m), the ``cand`` entries (vehicle indices, distinct
    in a column) of its ``k`` smallest distances, ties by vehicle index; ``NONE`` where a
    column has fewer than ``k`` finite distances. ``dist`` and ``cand`` are spoiled."""
    out = np.empty((k, dist.shape[1]), dtype=np.intp)
    for s in range(k):
        least = dist.min(axis=0)
        out[s] = np.where(dist == least, cand, NONE).min(axis=0)
        out[s][np.isinf(least)] = NONE
        if s + 1 < k:
            taken = cand == out[s]
            dist[taken] = np.inf
            cand[taken] = NONE
    return out


def bin_cells(x: np.ndarray, y: np.ndarray, x0, y0, side, ring: int):
    """Square cells for the positions ``x, y`` (E, N) of E fleets: env ``e``'s cells have
    side ``side[e]`` from the corner ``(x0[e], y0[e])`` (each (E, 1), or numbers), with
    ``ring`` empty cells around its fleet, so that a vehicle's neighbouring cells exist.

    Returns ``(key, order, starts, rows)``: ``key`` (E N,) the cell of every vehicle (env
    by env, column by column, row by row: the cells ``(cx, cy .. cy + j)`` are consecutive
    keys), ``order`` the vehicles sorted by cell (stably), ``starts`` with cell ``c`` holding
    ``order[starts[c]:starts[c + 1]]``, and ``rows`` (E,) the cells per column."""
    cx = np.floor((x - x0) / side).astype(np.int64) + ring
    cy = np.floor((y - y0) / side).astype(np.int64) + ring
    rows = cy.max(axis=1, keepdims=True) + ring + 1
    cells = (cx.max(axis=1, keepdims=True) + ring + 1) * rows
    first = np.cumsum(cells) - cells[:, 0]  # each env's first cell
    key = (first[:, None] + cx * rows + cy).reshape(-1)
    order = np.argsort(key, kind="stable")
    starts = np.zeros(int(first[-1] + cells[-1, 0]) + 1, dtype=np.int64)
    np.cumsum(np.bincount(key, minlength=len(starts) - 1), out=starts[1:])
    return key, order, starts, rows[:, 0]


def _from_runs(z: np.ndarray, order: np.ndarray, mine: np.ndarray, lo: np.ndarray, hi: np.ndarray, k: int) -> np.ndarray:
    """The ``k`` nearest (k, m) to the vehicles ``mine`` (m,) among the candidates
    ``order[lo[r]:hi[r]]`` of each of their runs ``r`` (``lo``, ``hi``: (R, m)), ties by
    index, ``NONE`` where fewer than ``k`` were found."""
    m, n = len(mine), len(z)
    most = int((hi - lo).max())
    slot = lo[:, None, :] + np.arange(most)[None, :, None]  # (R, most, m)
    inside = (slot < hi[:, None, :]).reshape(-1, m)
    cand = order[np.minimum(slot, n - 1)].reshape(-1, m)
    dist = np.abs(z[cand] - z[mine])  # [c, i]: |z_j - z_i|, j = cand[c, i]
    dist[~inside | (cand == mine)] = np.inf
    return _smallest_by_index(dist, np.where(inside, cand, NONE), k)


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
    key, order, starts, rows = bin_cells(x[None], y[None], x0, y0, side, 2)
    rows = int(rows[0])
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
            chunk = group[a:a + GRID_CHUNK]
            found[:, order[chunk]] = _from_runs(z, order, order[chunk], lo_all[:, chunk], hi_all[:, chunk], k)
    # binning rounds positions by a few ulps of the fleet's extent; distances by a few ulps
    margin = 1e-12 * (w + h + side)
    kth = np.abs(z[np.minimum(found[-1], n - 1)] - z)
    unsure = np.flatnonzero((found[-1] == NONE) | ~(kth * (1.0 + 1e-12) < side - margin))
    if len(unsure):  # the 5 x 5 cells around theirs: exact within 2 s
        first = key[unsure] + (np.arange(-2, 3) * rows - 2)[:, None]  # (5, m)
        lo, hi = starts[first], starts[first + 5]
        if int((hi - lo).max()) <= 2 * CROWDED_RUN:
            wider = _from_runs(z, order, unsure, lo, hi, k)
            kth = np.abs(z[np.minimum(wider[-1], n - 1)] - z[unsure])
            sure = (wider[-1] != NONE) & (kth * (1.0 + 1e-12) < 2.0 * side - margin)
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
    return np.moveaxis(_nearest(z, k, block), 0, -1)


def _nearest(z: np.ndarray, k: int, block: int = PAIR_BLOCK) -> np.ndarray:
    """:func:`nearest` as (k, E, N): every pair for small fleets, a grid for large ones."""
    e, n = z.shape
    if n < GRID_FROM or k == 0 or k > FEW_ROUNDS:  # the grid is for the few nearest of many
        return _nearest_dense(z, k, block)
    return np.stack([_nearest_grid(z[env], k, block) for env in range(e)], axis=1)


def wrap(theta: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[-pi, pi)``: ``remainder(theta + pi, 2 pi) - pi``, the remainder
    taken only where ``theta + pi`` is outside ``[0, 2 pi)`` (inside, it is the identity,
    and it costs ten simple passes)."""
    if np.size(theta) < SMALL:  # on a few angles, the passes cost more than the remainder
        return np.remainder(theta + math.pi, TWO_PI) - math.pi
    shifted = np.add(theta, math.pi)
    outside = (shifted < 0.0) | (shifted >= TWO_PI)
    if np.count_nonzero(outside):
        shifted[outside] = np.remainder(shifted[outside], TWO_PI)
    shifted -= math.pi
    return shifted


class Fleet:
    """State of ``num_envs`` x ``n_agents`` vehicles; every array's first axis is the env.

    Arrays: ``poses`` (E, N, 3), ``slots`` (E, N, 3), ``speeds`` and ``radii`` (E, N;
    fixed for the fleet's life, from the per-vehicle ``speeds`` and ``radii`` given),
    ``time`` and ``arrival_time`` (E,), ``arrived`` (E, N; whether the vehicle has been
    within ``pos_tol`` and ``heading_tol`` of its slot at a step end) and ``first_arrival``
    (E, N; the first such time, ``NOT_YET`` = -1.0 while ``arrived`` is False).
    """

    def __init__(self, num_envs: int, n_agents: int, dt: float, pos_tol: float, heading_tol: float,
                 speeds=1.0, radii=1.0):
        self.num_envs, self.n_agents = int(num_envs), int(n_agents)
        shape = (self.num_envs, self.n_agents)
        self.dt = float(dt)
        self.pos_tol, self.heading_tol = float(pos_tol), float(heading_tol)
        self.poses = np.zeros(shape + (3,))
        self.slots = np.zeros(shape + (3,))
        self.speeds = np.array(np.broadcast_to(np.asarray(speeds, dtype=float), shape))
        self.radii = np.array(np.broadcast_to(np.asarray(radii, dtype=float), shape))
        self.time = np.zeros(self.num_envs)
        self.arrival_time = np.ones(self.num_envs)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)  # steps taken in the episode
        self.total_steps = np.ones(self.num_envs, dtype=np.int64)  # step_count(T, dt)
        self.arrived = np.zeros(shape, dtype=bool)
        self.first_arrival = np.full(shape, NOT_YET)
        self._arrived_count = np.zeros(self.num_envs, dtype=np.int64)  # arrived.sum(axis=1), kept in step
        self._full_steps = np.full(self.num_envs, self.dt)
        self._half_rate = 0.5 * self.speeds / self.radii  # half the top turn rate
        self._env_offsets = (np.arange(self.num_envs) * self.n_agents).reshape(-1, 1)
        # the slots as complex numbers, for frame_features (kept in step by place_slots)
        self._slot_z = np.zeros(shape, dtype=complex)
        self._slot_ih = np.full(shape, 1j)

    def place_slots(self, env, slots: np.ndarray) -> None:
        """Give env ``env`` its slots (N, 3) for the episode (or envs ``env``, an index
        array, theirs, (len(env), N, 3))."""
        self.slots[env] = slots
        s = self.slots[env]
        self._slot_z[env] = s[..., 0] + 1j * s[..., 1]
        self._slot_ih[env] = 1j * np.exp(-1j * s[..., 2])

    def start_episode(self, env, arrival_time, total_steps) -> None:
        """Time 0 of an episode of ``total_steps`` (``step_count(arrival_time, dt)``) steps
        (``env`` an index, or an index array with arrays of the other two)."""
        self.arrival_time[env] = arrival_time
        self.total_steps[env] = total_steps
        self.steps[env] = 0
        self.time[env] = 0.0

    def step_durations(self) -> tuple:
        """``(dt_eff, last)``: this step's duration per env and whether it ends at T.

        Every step but the last lasts ``dt``; the last one what is left to ``T`` (see
        :func:`step_count`).
        """
        last = self.steps + 1 >= self.total_steps
        durations = self._full_steps.copy()
        if np.count_nonzero(last):
            durations[last] = last_duration(self.arrival_time[last], self.dt, self.total_steps[last])
        return durations, last

    def remaining_durations(self, env: int) -> np.ndarray:
        """The durations of every step left in env ``env``'s episode (what the env will fly)."""
        return step_durations(float(self.arrival_time[env]), self.dt, int(self.steps[env]))

    def integrate(self, commands: np.ndarray, durations: np.ndarray, envs=slice(None)) -> None:
        """Fly every vehicle of ``envs`` for ``durations`` (E,) with ``commands`` (E, N) in [-1, 1]."""
        poses = self.poses[envs]  # a view when envs is a slice
        dur = durations[:, None]
        ds = self.speeds[envs] * dur
        half = (self._half_rate[envs] * dur) * commands  # half the turn angle
        x, y, theta = arc_step(poses[..., 0], poses[..., 1], poses[..., 2], ds, half)
        poses[..., 0], poses[..., 1], poses[..., 2] = x, y, wrap(theta)
        if not isinstance(envs, slice):
            self.poses[envs] = poses
        self.steps[envs] += 1
        self.time[envs] = self.steps[envs] * self.dt  # counted, not summed: no drift, no sliver steps

    def slot_errors(self, envs=slice(None)) -> tuple:
        """``(position_error, heading_error)``, each (E, N): distance to the slot and the
        absolute wrapped heading difference."""
        d = self.poses[envs] - self.slots[envs]
        return np.hypot(d[..., 0], d[..., 1]), np.abs(wrap(d[..., 2]))

    def record_arrivals(self, envs=slice(None)) -> None:
        """Stamp the current time on vehicles that are within tolerance for the first time."""
        poses, slots = self.poses[envs], self.slots[envs]
        if poses.size < SMALL:
            d = poses - slots
            dx, dy = d[..., 0], d[..., 1]
            maybe = np.hypot(dx, dy) <= self.pos_tol
        else:  # a box around each slot holds every vehicle within pos_tol of it (hypot >= |dx|,
            # |dy|; the margin covers any rounding of hypot): the distance is taken only inside it
            box = self.pos_tol * (1.0 + 1e-9)
            dx, dy = poses[..., 0] - slots[..., 0], poses[..., 1] - slots[..., 1]
            maybe = (np.abs(dx) <= box) & (np.abs(dy) <= box)
        if not np.count_nonzero(maybe):  # the common case: nobody is at a slot
            return
        e, i = np.nonzero(maybe)
        new = ((np.hypot(dx[e, i], dy[e, i]) <= self.pos_tol)
               & (np.abs(wrap(poses[e, i, 2] - slots[e, i, 2])) <= self.heading_tol) & ~self.arrived[envs][e, i])
        if np.count_nonzero(new):
            rows = np.arange(self.num_envs)[envs][e[new]]  # env indices
            self.first_arrival[rows, i[new]] = self.time[rows]
            self.arrived[rows, i[new]] = True
            np.add.at(self._arrived_count, rows, 1)

    def reset_arrivals(self, env) -> None:
        self.arrived[env] = False
        self.first_arrival[env] = NOT_YET
        self._arrived_count[env] = 0

    def scores(self, envs=slice(None)) -> dict:
        """Formation scores of ``envs`` at the current time (meant for t = T), arrays over envs.

        (E,): ``formation_error``, the RMS over vehicles of the distance to the slot;
        ``heading_rmse``, the RMS of the wrapped heading error; ``shape_error``, the RMS
        position error after removing the mean translation; ``success``, every vehicle within
        ``pos_tol`` and ``heading_tol``. (E, N): ``position_errors``, ``heading_errors``.
        """
        d = self.poses[envs] - self.slots[envs]
        pos = np.hypot(d[..., 0], d[..., 1])
        head = np.abs(wrap(d[..., 2]))
        n = self.n_agents  # means as np.mean takes them (the sum over the axis, then / n), without its overhead
        centred = d[..., :2] - np.add.reduce(d[..., :2], axis=1, keepdims=True) / n
        return {
            "formation_error": np.sqrt(np.add.reduce(pos**2, axis=1) / n),
            "heading_rmse": np.sqrt(np.add.reduce(head**2, axis=1) / n),
            "shape_error": np.sqrt(np.add.reduce(np.add.reduce(centred**2, axis=-1), axis=1) / n),
            "success": np.logical_and.reduce((pos <= self.pos_tol) & (head <= self.heading_tol), axis=1),
            "position_errors": pos,
            "heading_errors": head,
        }

    def arrivals(self, envs=slice(None)) -> dict:
        """The arrival record so far, new arrays: ``arrived`` and ``arrival_times`` (E, N; the
        first step-end time within tolerance, ``NOT_YET`` where not arrived), ``all_arrived``
        (E,) and ``arrival_spread`` (E,; max - min of the arrival times once every vehicle has
        arrived, else ``NOT_YET``)."""
        arrived = self.arrived[envs].copy()
        first = self.first_arrival[envs].copy()
        everyone = self._arrived_count[envs] == self.n_agents
        spread = np.full(len(everyone), NOT_YET)
        if np.count_nonzero(everyone):
            spread[everyone] = first[everyone].max(axis=1) - first[everyone].min(axis=1)
        return {"arrived": arrived, "arrival_times": first, "all_arrived": everyone, "arrival_spread": spread}

    def frame_features(self, k: int) -> np.ndarray:
        """The slot and the ``k`` nearest other vehicles in each vehicle's frame, in one pass.

        Returns (E, N, 4 (k + 1)): four numbers for the slot, then four for each neighbour,
        nearest first (ties by index): x (ahead), y (left), sin and cos of its heading minus
        the vehicle's. Positions and headings are complex numbers here: ``(z_j - z_i) conj(h_i)``
        is j seen from i and ``h_j conj(h_i)`` the relative heading, ``h = exp(i theta)``; a
        pair of complex numbers ``(z, i conj(h))`` is the four floats ``x, y, sin, cos`` in
        memory. Only the distances are computed for every pair; the rest for the chosen.
        """
        p = self.poses
        e, n = p.shape[:2]
        z = np.empty((e, n), dtype=complex)  # x + i y
        z.real, z.imag = p[..., 0], p[..., 1]
        heads = np.exp(1j * p[..., 2])
        back = heads.conj()  # rotates into vehicle i's frame
        out = np.empty((e, n, k + 1, 2), dtype=complex)
        np.multiply(self._slot_z - z, back, out=out[:, :, 0, 0])
        np.multiply(self._slot_ih, heads, out=out[:, :, 0, 1])
        if k:
            order = _nearest(z, k)  # (k, E, N)
            if e > 1:
                order += self._env_offsets  # [:, e, i] indexes vehicle e * n + j of the flattened fleet
            seen = out[:, :, 1:].transpose(2, 0, 1, 3)  # (k, E, N, 2), a view
            gathered = z.reshape(-1)[order]
            gathered -= z  # in place: a second temporary this size costs more than the subtraction
            np.multiply(gathered, back, out=seen[..., 0])
            turned = 1j * back  # i conj(h_j): taken before the gather, the same numbers
            np.multiply(turned.reshape(-1)[order], heads, out=seen[..., 1])  # i conj(h_j conj(h_i))
        return out.view(np.float64).reshape(e, n, 4 * (k + 1))
