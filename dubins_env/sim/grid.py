"""Square cells for E fleets at once: the binning that the neighbour search
(:mod:`dubins_env.sim.neighbours`) and the collision grid (:mod:`dubins_env.sim.collisions`)
share."""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np


def bin_cells(
    x: np.ndarray, y: np.ndarray, x0: Any, y0: Any, side: Any, ring: int
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
