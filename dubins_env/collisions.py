"""Collision geometry in pymunk: vehicles as circles, obstacles as static polygons.

Contacts are checked at the end of every step (poses at step boundaries). A collision is
counted when a contact *begins*: a pair that stays in contact over several steps counts
once, and counts again only after it has separated.
"""

from __future__ import annotations

import functools
from typing import List, Optional, Sequence, Set, Tuple

import numpy as np
import pymunk

from planners.pose import real_array

Contact = Tuple[int, int]  # (vehicle i, vehicle j > i), or (vehicle i, -1 - obstacle k)


def check_obstacles(obstacles) -> List[np.ndarray]:
    """Validate obstacles: a sequence of polygons, each an (M >= 3, 2) array of finite vertices."""
    if obstacles is None:
        return []
    if isinstance(obstacles, (str, bytes, dict, set)) or not hasattr(obstacles, "__iter__") or np.ndim(obstacles) == 0:
        raise ValueError(f"obstacles must be a sequence of polygons, each an (M >= 3, 2) array; got {obstacles!r}")
    out = []
    for k, poly in enumerate(obstacles):
        try:
            arr = real_array(poly, f"obstacle {k}")
        except ValueError:
            arr = np.zeros((0,))
        if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3 or not np.all(np.isfinite(arr)):
            raise ValueError(f"obstacle {k} must be a polygon: an (M >= 3, 2) array of finite vertices")
        out.append(arr)
    return out


PARKING_Y = -1e12  # where discs wait until a step first moves them


class Collider:
    """One environment's collision world; :func:`broad_phase` picks what it must check."""

    def __init__(self, n_agents: int, collision_radius: float, obstacles: Sequence[np.ndarray] = ()):
        if not collision_radius > 0.0:
            raise ValueError(f"collision_radius must be > 0 for a collision world; got {collision_radius!r}")
        self.radius = float(collision_radius)
        self.space = pymunk.Space()
        self.bodies: List[pymunk.Body] = []
        self.shapes: List[pymunk.Shape] = []
        self.obstacles: List[pymunk.Shape] = []
        for k in range(n_agents):
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            # parked apart, far away, until first moved: discs added on top of each other
            # make pymunk's tree keep every overlapping pair (N**2 / 2 of them; 10 GB
            # for 20,000 vehicles). Parked discs are never reported (see narrow_phase).
            body.position = (k * (4.0 * collision_radius + 1.0), PARKING_Y)
            shape = pymunk.Circle(body, collision_radius)
            self.space.add(body, shape)
            self.bodies.append(body)
            self.shapes.append(shape)
        for poly in obstacles:
            shape = pymunk.Poly(self.space.static_body, [tuple(v) for v in poly])
            self.space.add(shape)
            self.obstacles.append(shape)
        self._ids = {shape: k for k, shape in enumerate(self.shapes)}
        self._ids.update({shape: -1 - k for k, shape in enumerate(self.obstacles)})
        self.touching: Set[Contact] = set()

    def reset(self) -> None:
        self.touching = set()

    def narrow_phase(self, positions: np.ndarray, candidates: Sequence[Contact]) -> Set[Contact]:
        """The candidate pairs in contact, vehicles at ``positions`` (N, 2).

        Two discs touch when their squared distance is below ``(2 r)**2``, computed as
        pymunk's circle test computes it (``dx*dx + dy*dy < (r + r)**2`` on the same
        doubles), so numpy decides vehicle pairs exactly as pymunk would, all at once;
        vehicles near an obstacle are asked of pymunk."""
        found: Set[Contact] = set()
        pairs = np.array([c for c in candidates if c[1] >= 0], dtype=np.int64).reshape(-1, 2)
        if len(pairs):
            d = positions[pairs[:, 1]] - positions[pairs[:, 0]]
            mindist = self.radius + self.radius
            touch = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] < mindist * mindist
            found.update(map(tuple, pairs[touch].tolist()))
        near = [(i, j) for i, j in candidates if j < 0]
        for i in {i for i, _ in near}:
            self.bodies[i].position = (float(positions[i, 0]), float(positions[i, 1]))
            self.space.reindex_shapes_for_body(self.bodies[i])
        wanted: dict = {}
        for i, j in near:
            wanted.setdefault(i, set()).add(j)
        for i, hits in wanted.items():
            # Space.shape_query reports only shapes that really touch (Shape.shapes_collide
            # fails on a near miss); discs not moved this step are filtered out by ``hits``
            for hit in self.space.shape_query(self.shapes[i]):
                j = self._ids.get(hit.shape)
                if j in hits:
                    found.add((i, j))
        return found

    def update(self, positions: np.ndarray, candidates: Sequence[Contact]) -> int:
        """Contacts now (from the candidates); returns how many began since the last update."""
        now = self.narrow_phase(positions, candidates)
        self.began = now - self.touching
        self.touching = now
        return len(self.began)


class Collisions:
    """The contacts of ``num_envs`` collision worlds, checked only when they can have changed.

    Conservative advancement: no pair can close faster than twice the env's top speed
    (``closing_speed``), so an env whose clearance at its last check (the smallest gap of
    any pair, or vehicle and obstacle, less a margin for rounding) is not yet used up by the
    flight since has no candidate and is skipped. Envs with a contact in progress are
    checked every step, to see it end. Candidates come from :func:`broad_phase` (numpy),
    contacts from pymunk (:class:`Collider`). A ``collision_radius`` of 0 turns it off.
    """

    def __init__(self, num_envs: int, n_agents: int, collision_radius: float, obstacles: Sequence[np.ndarray],
                 top_speeds: np.ndarray):
        self.radius = float(collision_radius)
        self.on = self.radius > 0.0
        self.colliders = [Collider(n_agents, self.radius, obstacles) for _ in range(num_envs)] if self.on else []
        self.boxes = obstacle_boxes(obstacles)
        self.clearance = np.full(num_envs, -np.inf)
        self.closing_speed = 2.0 * np.asarray(top_speeds, dtype=float)
        self.touching = np.zeros(num_envs, dtype=bool)

    def reset(self, env: int) -> None:
        """A new episode in ``env``: nothing touching, and a check due."""
        if self.on:
            self.colliders[env].reset()
        self.touching[env] = False
        self.clearance[env] = -np.inf

    def due(self, envs: np.ndarray, durations: Optional[np.ndarray]) -> np.ndarray:
        """Which of ``envs`` must be checked after flying ``durations`` (None: all of them)."""
        sel = slice(None) if len(envs) == len(self.clearance) else envs
        if durations is None:
            self.clearance[sel] = -np.inf
        else:
            self.clearance[sel] -= self.closing_speed[sel] * durations
        return (self.clearance[sel] <= 0.0) | self.touching[sel]

    def began(self, positions: np.ndarray, envs: np.ndarray, durations: Optional[np.ndarray] = None,
              hits: Optional[np.ndarray] = None) -> np.ndarray:
        """Contacts that began in each of ``envs`` (counts, (len(envs),)); ``positions`` (E, N, 2)
        are every env's vehicles; ``durations`` what each of ``envs`` flew since its last call.
        ``hits`` (len(envs), N), when given, gets 1 added per vehicle and contact that began."""
        out = np.zeros(len(envs), dtype=np.int64)
        if not self.on:
            return out
        due = self.due(envs, durations)
        if not np.count_nonzero(due):
            return out
        rows = np.flatnonzero(due)
        checked = envs[rows]
        where = positions[checked]
        candidates, clearance = broad_phase(where, self.radius, self.boxes)
        # a relative margin for the rounding of distances and of the running subtraction
        self.clearance[checked] = clearance * (1.0 - 1e-9) - 1e-9
        for j, (row, e) in enumerate(zip(rows.tolist(), checked.tolist())):
            collider = self.colliders[e]
            if candidates[j] or collider.touching:  # nothing near and nothing touching: no change
                out[row] = collider.update(where[j], candidates[j])
                self.touching[e] = bool(collider.touching)
                if hits is not None:
                    for a, b in collider.began:
                        hits[row, a] += 1
                        if b >= 0:
                            hits[row, b] += 1
        return out


def obstacle_boxes(obstacles: Sequence[np.ndarray]) -> np.ndarray:
    """Axis-aligned bounding boxes (K, 4) = xmin, ymin, xmax, ymax of the obstacles."""
    if not obstacles:
        return np.zeros((0, 4))
    return np.array([[p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max()] for p in obstacles])


SWEEP_FROM = 100  # fleets larger than this use the sweep instead of the full square


@functools.lru_cache(maxsize=64)
def _upper(n: int) -> np.ndarray:
    return np.triu(np.ones((n, n), dtype=bool), 1)


def _square(positions: np.ndarray, reach: float):
    """Every pair: ``(clearance (E,), close pairs [(e, i, j), ...] with i < j)``."""
    e_count, n = positions.shape[:2]
    x, y = positions[..., 0], positions[..., 1]
    dx = x[:, :, None] - x[:, None, :]  # the full N x N square: broadcasting beats gathering pairs
    dy = y[:, :, None] - y[:, None, :]
    d2 = dx * dx + dy * dy
    d2.reshape(e_count, n * n)[:, ::n + 1] = np.inf  # a vehicle and itself
    clearance = np.sqrt(d2.min(axis=(1, 2))) - reach
    close = d2 < reach * reach
    close &= _upper(n)
    return clearance, (np.argwhere(close).tolist() if np.count_nonzero(close) else [])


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
        for e, k in np.argwhere(d2 < reach * reach).tolist():
            i, j = int(order[e, k]), int(order[e, k + o])
            found.append((e, min(i, j), max(i, j)))
    return np.sqrt(nearest) - reach, sorted(found)


def broad_phase(positions: np.ndarray, radius: float, boxes: np.ndarray) -> Tuple[List[List[Contact]], np.ndarray]:
    """Candidate contacts per env for positions (E, N, 2), and each env's clearance.

    Candidates are vehicle pairs closer than ``2 radius`` (plus a margin of 1e-9) and
    vehicle/obstacle pairs whose bounding boxes overlap: exact for the narrow phase, no
    contact pymunk would report is left out. The clearance (E,) is a lower bound on how
    much closer any pair, or any vehicle and obstacle box (in the max-norm), must come
    before it becomes a candidate: exact with up to ``SWEEP_FROM`` vehicles, capped at the
    pair reach above that (see :func:`_sweep`); ``inf`` with nothing to collide with,
    <= 0 when there are candidates.
    """
    e_count, n = positions.shape[:2]
    out: List[List[Contact]] = [[] for _ in range(e_count)]
    clearance = np.full(e_count, np.inf)
    if radius <= 0.0:
        return out, clearance
    reach = 2.0 * radius * (1.0 + 1e-9) + 1e-12
    if n > 1:
        clearance, close = (_square if n <= SWEEP_FROM else _sweep)(positions, reach)
        for e, i, j in close:
            out[e].append((i, j))
    if len(boxes):
        x, y = positions[..., 0, None], positions[..., 1, None]
        # max-norm distance to each box; the box is hit once it is <= radius
        gap = np.maximum(np.maximum(boxes[:, 0] - x, x - boxes[:, 2]), np.maximum(boxes[:, 1] - y, y - boxes[:, 3]))
        np.minimum(clearance, gap.min(axis=(1, 2)) - radius, out=clearance)
        for e, i, k in np.argwhere(gap <= radius).tolist():
            out[e].append((i, -1 - k))
    return out, clearance
