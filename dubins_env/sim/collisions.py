"""Collision geometry: vehicles as discs, obstacles as static pymunk polygons.

Contacts are checked at the end of every step (poses at step boundaries). A collision is
counted when a contact *begins*: a pair that stays in contact over several steps counts
once, and counts again only after it has separated.

Two discs touch when their squared distance is below ``(2 r)**2``, computed as pymunk's
circle test computes it (``dx*dx + dy*dy < (r + r)**2`` on the same doubles), so numpy
decides every vehicle pair of every env at once, exactly as pymunk would. Pymunk is asked
only about vehicles near an obstacle (a disc against a polygon), in one space holding the
obstacles, which every env shares.
"""

from __future__ import annotations

import functools
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pymunk

from planners.pose import real_array

from .grid import bin_cells

# A polygon whose area is at most this share of its size squared (a sliver 1e-12 as thick as it
# is long) is refused: at such flatness, with tiny coordinates, the squared lengths of pymunk's
# edge normals underflow and a disc on the polygon goes unseen
FLATNESS = 1e-12


def check_obstacles(obstacles: Any) -> List[np.ndarray]:
    """Validate obstacles: a sequence of polygons, each an (M >= 3, 2) array of finite
    vertices, simple, and not flat (area above :data:`FLATNESS` times its size squared)."""
    if obstacles is None:
        return []
    if (
        isinstance(obstacles, (str, bytes, dict, set))
        or not hasattr(obstacles, "__iter__")
        or (isinstance(obstacles, np.ndarray) and obstacles.ndim == 0)
    ):
        raise ValueError(f"obstacles must be a sequence of polygons, each an (M >= 3, 2) array; got {obstacles!r}")
    out = []
    for k, poly in enumerate(obstacles):
        try:
            arr = real_array(poly, f"obstacle {k}")
        except ValueError:
            arr = np.zeros((0,))
        if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3 or not np.all(np.isfinite(arr)):
            raise ValueError(f"obstacle {k} must be a polygon: an (M >= 3, 2) array of finite vertices")
        crossing = self_crossing(arr)
        if crossing is not None:
            raise ValueError(
                f"obstacle {k} must be a simple polygon (its edges meet only at shared vertices); "
                f"edges {crossing[0]} and {crossing[1]} cross"
            )
        area, size = abs(signed_area(arr)), float(np.ptp(arr, axis=0).max())
        if not area > 0.0:
            raise ValueError(f"obstacle {k} must be a polygon of positive area; its vertices {arr.tolist()} have none")
        if not area > FLATNESS * size * size:
            raise ValueError(
                f"obstacle {k} must be a polygon of positive area; its area {area:.3g} is at most "
                f"{FLATNESS:g} of its size squared ({size:.3g}^2): flat to within rounding, which "
                "pymunk's contact tests do not resolve"
            )
        out.append(arr)
    return out


def signed_area(poly: np.ndarray) -> float:
    """The signed area of the polygon ``poly`` (M, 2) (shoelace): positive when its vertices
    run counter-clockwise."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def self_crossing(poly: np.ndarray) -> Optional[Tuple[int, int]]:
    """Two edges of the polygon ``poly`` (M, 2) that meet although they are not neighbours
    (edge ``i`` joins vertices ``i`` and ``i + 1``; touching counts as meeting), or None for a
    simple polygon. Exact orientation tests on the vertices as given, all pairs at once."""
    m = len(poly)
    a, b = poly, np.roll(poly, -1, axis=0)
    i, j = np.triu_indices(m, 2)
    keep = (j - i) % m != m - 1  # the last edge is a neighbour of the first
    i, j = i[keep], j[keep]

    def orient(p, q, r):
        return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))

    def between(p, q, r):  # r on the segment p q, given that the three are collinear
        return (np.minimum(p, q) <= r).all(axis=1) & (r <= np.maximum(p, q)).all(axis=1)

    p1, q1, p2, q2 = a[i], b[i], a[j], b[j]
    o1, o2, o3, o4 = orient(p1, q1, p2), orient(p1, q1, q2), orient(p2, q2, p1), orient(p2, q2, q1)
    meet = ((o1 * o2 < 0) & (o3 * o4 < 0)) | ((o1 == 0) & between(p1, q1, p2)) | ((o2 == 0) & between(p1, q1, q2))
    meet |= ((o3 == 0) & between(p2, q2, p1)) | ((o4 == 0) & between(p2, q2, q1))
    hit = np.flatnonzero(meet)
    return (int(i[hit[0]]), int(j[hit[0]])) if len(hit) else None


def convex_parts(poly: np.ndarray) -> List[List[Tuple[float, float]]]:
    """The polygon ``poly`` (simple, M x 2) as convex polygons whose union it is exactly: the
    polygon itself when it is convex, else triangles (:func:`ear_triangles`)."""
    ccw = poly if signed_area(poly) > 0 else poly[::-1]
    edges = np.roll(ccw, -1, axis=0) - ccw
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    if np.all(turns >= 0.0):
        return [[tuple(v) for v in poly.tolist()]]
    return [[tuple(ccw[k].tolist()) for k in tri] for tri in ear_triangles(ccw)]


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> Any:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def ear_triangles(ccw: np.ndarray) -> List[Tuple[int, int, int]]:
    """Triangles (vertex indices) that tile the simple counter-clockwise polygon ``ccw``
    (M, 2) exactly, by ear clipping: a vertex whose triangle with its neighbours turns left
    and holds no other vertex (on its edges included) is cut off, until three are left; a
    vertex in line with its neighbours is dropped (the outline is the same without it).
    O(M^2) numpy passes; a simple polygon always has an ear (two, by the two-ears theorem)."""
    left = list(range(len(ccw)))
    out: List[Tuple[int, int, int]] = []
    while len(left) > 3:
        m = len(left)
        for k in range(m):
            a, b, c = left[k - 1], left[k], left[(k + 1) % m]
            turn = _cross(ccw[a], ccw[b], ccw[c])
            if turn == 0.0:  # b lies on the segment a c: drop it
                del left[k]
                break
            if turn < 0.0:  # a reflex corner is no ear
                continue
            others = ccw[[v for v in left if v not in (a, b, c)]]
            inside = (
                (_cross(ccw[a], ccw[b], others) >= 0.0)
                & (_cross(ccw[b], ccw[c], others) >= 0.0)
                & (_cross(ccw[c], ccw[a], others) >= 0.0)
            )
            if not inside.any():
                out.append((a, b, c))
                del left[k]
                break
        else:  # pragma: no cover - cannot happen for a simple polygon (check_obstacles refuses the rest)
            raise ValueError("an obstacle could not be split into triangles: it is not a simple polygon")
    if _cross(ccw[left[0]], ccw[left[1]], ccw[left[2]]) > 0.0:
        out.append((left[0], left[1], left[2]))
    return out


def disc_contacts(positions: np.ndarray, pairs: np.ndarray, radius: float) -> np.ndarray:
    """Which of ``pairs`` (M, 3) = (env, i, j) touch, discs of ``radius`` at ``positions``
    (E, N, 2): a bool (M,), pymunk's circle test on the same doubles."""
    e, i, j = pairs.T
    dx = positions[e, j, 0] - positions[e, i, 0]
    dy = positions[e, j, 1] - positions[e, i, 1]
    mindist = radius + radius
    return dx * dx + dy * dy < mindist * mindist


class ObstacleWorld:
    """The obstacles in one pymunk space, and a probe disc to ask it about one vehicle at a time."""

    def __init__(self, radius: float, obstacles: Sequence[np.ndarray]):
        self.space = pymunk.Space()
        self.ids: Dict[Any, int] = {}
        for k, poly in enumerate(obstacles):  # a concave obstacle is the union of convex parts
            for part in convex_parts(poly):
                shape = pymunk.Poly(self.space.static_body, part)
                self.space.add(shape)
                self.ids[shape] = k
        # the probe is not in the space: shape_query places it by its body's transform
        self.probe_body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.probe = pymunk.Circle(self.probe_body, radius)

    def touching(self, position: Sequence[float]) -> List[int]:
        """The obstacles a disc at ``position`` (x, y) touches (shape_query reports only
        shapes that really touch: Shape.shapes_collide fails on a near miss)."""
        self.probe_body.position = (float(position[0]), float(position[1]))
        return list(dict.fromkeys(self.ids[hit.shape] for hit in self.space.shape_query(self.probe)))

    def contacts(self, positions: np.ndarray, near: np.ndarray) -> np.ndarray:
        """Which of ``near`` (K, 3) = (env, vehicle, obstacle) touch: a bool (K,)."""
        found = np.zeros(len(near), dtype=bool)
        rows: Dict[Tuple[int, int], List[Tuple[int, int]]] = {}
        for m, (e, i, k) in enumerate(near.tolist()):
            rows.setdefault((e, i), []).append((m, k))
        for (e, i), wanted in rows.items():
            hits = set(self.touching(positions[e, i]))
            for m, k in wanted:
                found[m] = k in hits
        return found


class Collisions:
    """The contacts of ``num_envs`` collision worlds, checked only when they can have changed.

    Conservative advancement: no pair can close faster than twice the env's top speed
    (``closing_speed``), so an env whose clearance at its last check (the smallest gap of
    any pair, or vehicle and obstacle, less a margin for rounding) is not yet used up by the
    flight since has no candidate and is skipped. Envs with a contact in progress are
    checked every step, to see it end. Candidates come from :func:`broad_phase`, contacts
    from :func:`disc_contacts` and the :class:`ObstacleWorld`, for every checked env at once.
    The contacts in progress are kept as one sorted array of keys, ``(env * N + i) * (N + K)
    + j`` for vehicles ``i < j`` and ``... + N + k`` for obstacle ``k``. A
    ``collision_radius`` of 0 turns it off.

    It keeps the tallies of the episodes: ``counts`` (E,), the contacts that began in each
    env's episode, and, with ``track_hits``, ``hits`` (E, N), the contacts each vehicle took
    part in that began at the env's last check (a vehicle and an obstacle count once, two
    vehicles once each).
    """

    def __init__(
        self,
        num_envs: int,
        n_agents: int,
        collision_radius: float,
        obstacles: Sequence[np.ndarray],
        top_speeds: np.ndarray,
        track_hits: bool = False,
    ):
        self.radius = float(collision_radius)
        self.on = self.radius > 0.0
        self.n_agents = int(n_agents)
        self.world = ObstacleWorld(self.radius, obstacles) if self.on and len(obstacles) else None
        self.boxes = obstacle_boxes(obstacles)
        self.width = self.n_agents + len(self.boxes)  # keys per vehicle
        self.stride = self.n_agents * self.width  # keys per env
        self.keys = np.zeros(0, dtype=np.int64)  # the contacts in progress, sorted
        self.clearance = np.full(num_envs, -np.inf)
        self.closing_speed = 2.0 * np.asarray(top_speeds, dtype=float)
        self.touching = np.zeros(num_envs, dtype=bool)
        self.counts = np.zeros(num_envs, dtype=np.int64)
        self.hits = np.zeros((num_envs, self.n_agents)) if track_hits else None

    def reset(self, env: Any) -> None:
        """A new episode in ``env`` (an index, or an index array of envs): nothing touching,
        and a check due."""
        if np.count_nonzero(self.touching[env]):
            dropped = np.zeros(len(self.touching), dtype=bool)
            dropped[env] = True
            self.keys = self.keys[~dropped[self.keys // self.stride]]
        self.touching[env] = False
        self.clearance[env] = -np.inf
        self.counts[env] = 0
        if self.hits is not None:
            self.hits[env] = 0.0

    def _split(self, keys: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(env, i, j)`` of contact keys; ``j >= N`` is obstacle ``j - N``."""
        env, rest = np.divmod(keys, self.stride)
        return (env, *np.divmod(rest, self.width))

    def contacts(self, env: int) -> List[Tuple[int, int]]:
        """The contacts in progress in ``env``: ``(i, j)`` for vehicles, ``(i, -1 - k)`` for obstacle ``k``."""
        owner, i, j = self._split(self.keys)
        mine = owner == env
        return [
            (a, b if b < self.n_agents else self.n_agents - 1 - b) for a, b in zip(i[mine].tolist(), j[mine].tolist())
        ]

    def due(self, envs: np.ndarray, durations: Optional[np.ndarray]) -> np.ndarray:
        """Which of ``envs`` must be checked after flying ``durations`` (None: all of them)."""
        sel = slice(None) if len(envs) == len(self.clearance) else envs
        if durations is None:
            self.clearance[sel] = -np.inf
        else:
            self.clearance[sel] -= self.closing_speed[sel] * durations
        return (self.clearance[sel] <= 0.0) | self.touching[sel]

    def began(
        self, positions: np.ndarray, envs: np.ndarray, durations: Optional[np.ndarray] = None, count: bool = True
    ) -> np.ndarray:
        """Check ``envs`` and return the contacts that began in each (counts, (len(envs),));
        ``positions`` (E, N, 2) are every env's vehicles; ``durations`` what each of ``envs``
        flew since its last call. With ``count``, they are added to ``counts`` and, when
        tracked, ``hits`` of ``envs`` holds this check's (contacts at an episode's start,
        checked with ``count=False``, do not count)."""
        out = self._began(positions, envs, durations, count and self.hits is not None)
        if count:
            self.counts[slice(None) if len(envs) == len(self.counts) else envs] += out
        return out

    def _began(
        self, positions: np.ndarray, envs: np.ndarray, durations: Optional[np.ndarray], track: bool
    ) -> np.ndarray:
        out = np.zeros(len(envs), dtype=np.int64)
        hits = np.zeros((len(envs), self.n_agents)) if track else None
        store = self.hits if track else None
        if store is not None:
            store[envs] = 0.0
        if not self.on:
            return out
        due = self.due(envs, durations)
        if not np.count_nonzero(due):
            return out
        rows = np.flatnonzero(due)
        checked = envs[rows]
        where = positions[checked]
        pairs, near, clearance = broad_phase(where, self.radius, self.boxes)
        # a relative margin for the rounding of distances and of the running subtraction
        self.clearance[checked] = clearance * (1.0 - 1e-9) - 1e-9
        if not (len(pairs) or len(near) or np.count_nonzero(self.touching[checked])):
            return out  # nothing near and nothing touching: no change
        pairs = pairs[disc_contacts(where, pairs, self.radius)]
        if len(near):  # near holds pairs only when there are obstacles, and so a world
            assert self.world is not None
            near = near[self.world.contacts(where, near)]
        n, width = self.n_agents, self.width
        base = (
            checked[np.concatenate([pairs[:, 0], near[:, 0]])] * n + np.concatenate([pairs[:, 1], near[:, 1]])
        ) * width
        now = np.sort(base + np.concatenate([pairs[:, 2], n + near[:, 2]]))
        checked_env = np.zeros(len(self.clearance), dtype=bool)
        checked_env[checked] = True
        was = checked_env[self.keys // self.stride]  # the old contacts of the checked envs
        old = self.keys[was]  # sorted, as now is: a binary search finds which contacts are new
        new = now[old[np.minimum(np.searchsorted(old, now), len(old) - 1)] != now] if len(old) else now
        self.keys = np.sort(np.concatenate([self.keys[~was], now]))
        self.touching[checked] = False
        self.touching[now // self.stride] = True
        if len(new):
            row_of = np.empty(len(self.clearance), dtype=np.int64)
            row_of[envs] = np.arange(len(envs))
            env, i, j = self._split(new)
            row = row_of[env]
            np.add.at(out, row, 1)
            if hits is not None:
                np.add.at(hits, (row, i), 1)
                vehicle = j < n
                np.add.at(hits, (row[vehicle], j[vehicle]), 1)
        if store is not None:
            store[envs] = hits
        return out


def obstacle_boxes(obstacles: Sequence[np.ndarray]) -> np.ndarray:
    """Axis-aligned bounding boxes (K, 4) = xmin, ymin, xmax, ymax of the obstacles."""
    if not obstacles:
        return np.zeros((0, 4))
    return np.array([[p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max()] for p in obstacles])


SWEEP_FROM = 100  # fleets larger than this use a grid (or the sweep) instead of the full square
NO_PAIRS = np.zeros((0, 3), dtype=np.int64)


@functools.lru_cache(maxsize=64)
def _upper(n: int) -> np.ndarray:
    return np.triu(np.ones((n, n), dtype=bool), 1)


def _square(positions: np.ndarray, reach: float):
    """Every pair: ``(clearance (E,), close pairs (M, 3) = (e, i, j) with i < j, sorted)``."""
    e_count, n = positions.shape[:2]
    x, y = positions[..., 0], positions[..., 1]
    dx = x[:, :, None] - x[:, None, :]  # the full N x N square: broadcasting beats gathering pairs
    dy = y[:, :, None] - y[:, None, :]
    d2 = dx * dx + dy * dy
    d2.reshape(e_count, n * n)[:, :: n + 1] = np.inf  # a vehicle and itself
    clearance = np.sqrt(np.minimum.reduce(d2.reshape(e_count, n * n), axis=1)) - reach
    close = d2 < reach * reach
    if not np.count_nonzero(close):
        return clearance, NO_PAIRS
    close &= _upper(n)
    if close.size < 4096:  # one call is cheaper on a few envs
        return clearance, np.argwhere(close).astype(np.int64)
    e, rest = np.divmod(np.flatnonzero(close), n * n)  # in the order of np.argwhere, without its cost
    return clearance, np.column_stack([e, *np.divmod(rest, n)]).astype(np.int64)


def _sweep(positions: np.ndarray, reach: float):
    """Sort and sweep, the same answer as :func:`_square` for large fleets, but a clearance
    capped at ``reach`` (a lower bound is all conservative advancement needs).

    Vehicles are sorted along each env's wider axis; the pairs ``o`` places apart in that
    order are compared for ``o = 1, 2, ...`` while any of them is closer than ``2 reach``
    along the axis. A pair never compared is at least ``2 reach`` apart.
    """
    e_count, n = positions.shape[:2]
    extent = positions.max(axis=1) - positions.min(axis=1)  # (E, 2)
    along = (extent[:, 1] > extent[:, 0]).astype(int)[:, None]  # 0: x, 1: y
    a = np.where(along == 0, positions[..., 0], positions[..., 1])
    b = np.where(along == 0, positions[..., 1], positions[..., 0])
    order = np.argsort(a, axis=1, kind="stable")
    a, b = np.take_along_axis(a, order, 1), np.take_along_axis(b, order, 1)
    cut = 2.0 * reach
    nearest = np.full(e_count, cut * cut)
    found = []
    for o in range(1, n):
        da = a[:, o:] - a[:, :-o]
        near = da < cut
        if not np.count_nonzero(near):
            break
        db = b[:, o:] - b[:, :-o]
        d2 = np.where(near, da * da + db * db, np.inf)
        np.minimum(nearest, d2.min(axis=1), out=nearest)
        e, k = np.nonzero(d2 < reach * reach)
        if len(e):
            i, j = order[e, k], order[e, k + o]
            found.append(np.column_stack([e, np.minimum(i, j), np.maximum(i, j)]))
    if not found:
        return np.sqrt(nearest) - reach, NO_PAIRS
    pairs = np.concatenate(found).astype(np.int64)
    return np.sqrt(nearest) - reach, pairs[np.lexsort(pairs.T[::-1])]


GRID_CROWD = 32  # candidates per vehicle beyond which the grid gives way to the sweep


def _grid(positions: np.ndarray, reach: float):
    """The answer of :func:`_sweep` to the bit, from a grid: ``(clearance capped at reach
    (E,), close pairs (M, 3), sorted)``, or None where the fleet is too crowded for one.

    Each env's vehicles are binned in square cells of side at least ``2 reach`` (the
    sweep's cut, plus a margin for the rounding of the binning), so every pair closer than
    that lies in one cell or two neighbouring ones. Each vehicle is compared with those
    after it in its own cell and the cell above it (consecutive keys: one run of the sorted
    order) and with the three cells to its right (another run): every neighbouring pair
    once. The sweep's clearance is the least ``dx dx + dy dy`` below ``cut cut`` of the
    pairs it compares, and every pair it compares below that is among these (a pair in
    cells further apart is at least ``cut`` apart along an axis, so its ``d2`` rounds to at
    least ``cut cut``); ``d2`` is the same double whichever vehicle comes first.
    """
    e_count, n = positions.shape[:2]
    cut = 2.0 * reach
    x, y = positions[..., 0], positions[..., 1]
    x0, y0 = x.min(axis=1, keepdims=True), y.min(axis=1, keepdims=True)
    w, h = x.max(axis=1, keepdims=True) - x0, y.max(axis=1, keepdims=True) - y0
    # cut and a margin for the binning's rounding, a few ulps of the extent; at most about
    # 4 N cells (a fleet spread wide has wider cells, and is compared more)
    side = np.maximum(cut + 1e-9 * (cut + w + h), np.maximum(np.sqrt(w * h / (4.0 * n)), np.maximum(w, h) / (4.0 * n)))
    key, order, starts, rows = bin_cells(x, y, x0, y0, side, 1)
    k = key[order]
    right = np.repeat(rows, n)[order]  # the next column's cell is `right` keys on
    lo = np.stack([np.arange(1, e_count * n + 1), starts[k + right - 1]])  # after oneself; the right column
    hi = np.stack([starts[k + 2], starts[k + right + 2]])
    counts = (hi - lo).reshape(-1)
    total = int(counts.sum())
    if total > GRID_CROWD * e_count * n:
        return None
    # the candidates as one flat list: (owner, other) positions in the sorted order
    owner = np.repeat(np.tile(np.arange(e_count * n), 2), counts)
    other = np.arange(total) + np.repeat(lo.reshape(-1) - (np.cumsum(counts) - counts), counts)
    i, j = order[owner], order[other]  # flat vehicle indices env * n + vehicle
    xf, yf = x.reshape(-1), y.reshape(-1)
    dx, dy = xf[j] - xf[i], yf[j] - yf[i]
    d2 = dx * dx + dy * dy
    env = i // n
    nearest = np.full(e_count, cut * cut)
    np.minimum.at(nearest, env, d2)
    close = np.flatnonzero(d2 < reach * reach)
    if not len(close):
        return np.sqrt(nearest) - reach, NO_PAIRS
    a, b = i[close] - env[close] * n, j[close] - env[close] * n
    pairs = np.column_stack([env[close], np.minimum(a, b), np.maximum(a, b)])
    return np.sqrt(nearest) - reach, pairs[np.lexsort(pairs.T[::-1])]


def broad_phase(positions: np.ndarray, radius: float, boxes: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate contacts for positions (E, N, 2), and each env's clearance.

    Returns ``(pairs, near, clearance)``: ``pairs`` (M, 3) = (env, i, j), vehicle pairs
    ``i < j`` closer than ``2 radius`` (plus a margin of 1e-9), sorted; ``near`` (K, 3) =
    (env, vehicle, obstacle), the vehicle/obstacle pairs whose bounding boxes overlap:
    exact for the narrow phase, no contact pymunk would report is left out. The clearance
    (E,) is a lower bound on how much closer any pair, or any vehicle and obstacle box (in
    the max-norm), must come before it becomes a candidate: exact with up to ``SWEEP_FROM``
    vehicles, capped at the pair reach above that (see :func:`_grid`, and :func:`_sweep`
    for the crowded fleets a grid would compare nearly pair by pair); ``inf`` with
    nothing to collide with, <= 0 when there are candidates.
    """
    e_count, n = positions.shape[:2]
    pairs, near = NO_PAIRS, NO_PAIRS
    clearance = np.full(e_count, np.inf)
    if radius <= 0.0:
        return pairs, near, clearance
    reach = 2.0 * radius * (1.0 + 1e-9) + 1e-12
    if n > 1:
        found = _square(positions, reach) if n <= SWEEP_FROM else _grid(positions, reach)
        clearance, pairs = found if found is not None else _sweep(positions, reach)
    if len(boxes):
        x, y = positions[..., 0, None], positions[..., 1, None]
        # max-norm distance to each box; the box is hit once it is <= radius
        gap = np.maximum(np.maximum(boxes[:, 0] - x, x - boxes[:, 2]), np.maximum(boxes[:, 1] - y, y - boxes[:, 3]))
        np.minimum(clearance, gap.min(axis=(1, 2)) - radius, out=clearance)
        near = np.argwhere(gap <= radius).astype(np.int64)
    return pairs, near, clearance
