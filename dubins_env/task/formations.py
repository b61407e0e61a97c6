"""Formation slots: where the vehicles must be, and facing where, at the arrival time.

Every formation is an ``(N, 3)`` float array of slot poses ``(x, y, theta)`` centred near
the origin; all named formations face +x (``heading`` rotates the headings only).
"""

from __future__ import annotations

import math
from typing import Union

import numpy as np

from planners.paper import SLOTS as PAPER_SLOTS
from planners.pose import real_array

from .. import checks

NAMES = ("triangle", "line", "wedge", "circle", "grid")


def triangle_rows(n: int, spacing: float = 2.0) -> np.ndarray:
    """``n`` positions on a triangular lattice, in rows of 1, 2, 3, ...: row ``k`` at ``x = (1 -
    k) spacing sqrt(3) / 2`` has its ``k + 1`` slots at ``y = (k / 2 - j) spacing``, from +y to
    -y; a last row that is not full takes its most central lattice points, so that no two
    slots are closer than ``spacing``."""
    pitch = spacing * math.sqrt(3.0) / 2.0
    out: list = []
    row = 0
    while len(out) < n:
        count = min(row + 1, n - len(out))
        first = (row + 1 - count) // 2
        out.extend(((1 - row) * pitch, (row / 2.0 - j) * spacing) for j in range(first, first + count))
        row += 1
    return np.array(out, dtype=float)


def formation_slots(
    formation: Union[str, np.ndarray, list, tuple], n_agents: int, spacing: float = 2.0, heading: float = 0.0
) -> np.ndarray:
    """Slot poses for ``n_agents`` vehicles.

    ``formation`` is one of:

    - ``"triangle"``: rows of 1, 2, 3, ... slots behind a leader on a triangular lattice (a
      last row that is not full takes its central points); every slot ``spacing`` from its
      neighbours (rows ``spacing * sqrt(3) / 2``
      apart). With 6 vehicles these are exactly the paper's slots, in its order (``spacing``
      2 is the paper's);
    - ``"line"``: abreast, perpendicular to the heading, ``spacing`` apart;
    - ``"wedge"``: a V opening backwards, leader in front, ``spacing`` between ranks;
    - ``"circle"``: evenly on a circle whose neighbouring slots are ``spacing`` apart;
    - ``"grid"``: rows of ``ceil(sqrt(N))`` abreast, ``spacing`` apart;
    - an array of shape ``(N, 2)`` (heading 0) or ``(N, 3)``: custom slots.
    """
    checks.count(n_agents, "n_agents", 1, allowed="a positive integer")
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"formation spacing must be positive and finite; got {spacing!r}")
    n = int(n_agents)
    if isinstance(formation, str):
        if formation == "triangle":
            # the paper's six slots keep the paper's order (its UAV 1..6); triangle_rows gives that set
            xy = np.asarray(PAPER_SLOTS, dtype=float) * (spacing / 2.0) if n == 6 else triangle_rows(n, spacing)
        elif formation == "line":
            xy = np.column_stack([np.zeros(n), (np.arange(n) - (n - 1) / 2.0) * spacing])
        elif formation == "wedge":
            rank = (np.arange(n) + 1) // 2
            side = np.where(np.arange(n) % 2 == 1, 1.0, -1.0)
            xy = np.column_stack(
                [-rank * spacing * math.cos(math.pi / 6), side * rank * spacing * math.sin(math.pi / 6)]
            )
            xy[:, 0] -= xy[:, 0].mean()
        elif formation == "circle":
            if n == 1:
                xy = np.zeros((1, 2))
            else:
                radius = spacing / (2.0 * math.sin(math.pi / n))
                ang = 2 * math.pi * np.arange(n) / n
                xy = radius * np.column_stack([np.cos(ang), np.sin(ang)])
        elif formation == "grid":
            cols = math.ceil(math.sqrt(n))
            idx = np.arange(n)
            xy = np.column_stack([-(idx // cols) * spacing, (idx % cols) * spacing])
            xy -= xy.mean(axis=0)
        else:
            raise ValueError(f"formation must be one of {NAMES} or an (N, 2)/(N, 3) array; got {formation!r}")
        slots = np.column_stack([xy, np.full(n, float(heading))])
    else:
        arr = real_array(formation, "formation")
        if arr.ndim != 2 or arr.shape[1] not in (2, 3):
            raise ValueError(f"custom formation must have shape (N, 2) or (N, 3); got {arr.shape}")
        if arr.shape[0] != n:
            raise ValueError(f"custom formation has {arr.shape[0]} slots; n_agents is {n}")
        if not np.all(np.isfinite(arr)):
            raise ValueError("custom formation slots must be finite")
        slots = arr.copy() if arr.shape[1] == 3 else np.column_stack([arr, np.full(n, float(heading))])
    return slots
