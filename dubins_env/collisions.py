"""Collision geometry in pymunk: vehicles as circles, obstacles as static polygons.

Contacts are checked at the end of every step (poses at step boundaries). A collision is
counted when a contact *begins*: a pair that stays in contact over several steps counts
once, and counts again only after it has separated.
"""

from __future__ import annotations

from typing import List, Sequence, Set, Tuple

import numpy as np
import pymunk

Contact = Tuple[int, int]  # (vehicle i, vehicle j > i), or (vehicle i, -1 - obstacle k)


def check_obstacles(obstacles) -> List[np.ndarray]:
    """Validate obstacles: a sequence of polygons, each an (M >= 3, 2) array of finite vertices."""
    out = []
    for k, poly in enumerate(obstacles or ()):
        arr = np.asarray(poly, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3 or not np.all(np.isfinite(arr)):
            raise ValueError(f"obstacle {k} must be a polygon: an (M >= 3, 2) array of finite vertices")
        out.append(arr)
    return out


class Collider:
    """One environment's collision world."""

    def __init__(self, n_agents: int, collision_radius: float, obstacles: Sequence[np.ndarray] = ()):
        self.space = pymunk.Space()
        self.enabled = collision_radius > 0.0
        self.bodies: List[pymunk.Body] = []
        self._index = {}
        if self.enabled:
            for i in range(n_agents):
                body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
                shape = pymunk.Circle(body, collision_radius)
                self.space.add(body, shape)
                self.bodies.append(body)
                self._index[shape] = i
            for k, poly in enumerate(obstacles):
                shape = pymunk.Poly(self.space.static_body, [tuple(v) for v in poly])
                self.space.add(shape)
                self._index[shape] = -1 - k
        self.touching: Set[Contact] = set()

    def reset(self) -> None:
        self.touching = set()

    def contacts(self, positions: np.ndarray) -> Set[Contact]:
        """Every pair in contact with vehicles at ``positions`` (N, 2)."""
        if not self.enabled:
            return set()
        for body, (x, y) in zip(self.bodies, positions):
            body.position = (float(x), float(y))
            self.space.reindex_shapes_for_body(body)
        found: Set[Contact] = set()
        for body in self.bodies:
            for shape in body.shapes:
                i = self._index[shape]
                for hit in self.space.shape_query(shape):
                    j = self._index.get(hit.shape)
                    if j is None or j == i:
                        continue
                    found.add((min(i, j), max(i, j)) if j >= 0 else (i, j))
        return found

    def update(self, positions: np.ndarray) -> int:
        """Move the vehicles, return how many contacts began since the last update."""
        now = self.contacts(positions)
        began = len(now - self.touching)
        self.touching = now
        return began


