"""Formation slots: where the vehicles must be, and facing where, at the arrival time.

Every formation is an ``(N, 3)`` float array of slot poses ``(x, y, theta)`` centred near
the origin; all named formations face +x (``heading`` rotates the headings only).
"""

from __future__ import annotations

import math
from typing import Union

import numpy as np

from planners.paper import SLOTS as PAPER_SLOTS

NAMES = ("triangle", "line", "wedge", "circle", "grid")


def formation_slots(
    formation: Union[str, np.ndarray, list, tuple], n_agents: int, spacing: float = 2.0, heading: float = 0.0
) -> np.ndarray:
    """Slot poses for ``n_agents`` vehicles.

    ``formation`` is one of:

    - ``"triangle"``: the paper's six slots (``n_agents`` must be 6; ``spacing`` 2 is the
      paper's: neighbouring slots are 2 apart);
    - ``"line"``: abreast, perpendicular to the heading, ``spacing`` apart;
    - ``"wedge"``: a V opening backwards, leader in front, ``spacing`` between ranks;
    - ``"circle"``: evenly on a circle whose neighbouring slots are ``spacing`` apart;
    - ``"grid"``: rows of ``ceil(sqrt(N))`` abreast, ``spacing`` apart;
    - an array of shape ``(N, 2)`` (heading 0) or ``(N, 3)``: custom slots.
    """
    if not isinstance(n_agents, (int, np.integer)) or n_agents < 1:
        raise ValueError(f"n_agents must be a positive integer; got {n_agents!r}")
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"formation spacing must be positive and finite; got {spacing!r}")
    n = int(n_agents)
    if isinstance(formation, str):
        if formation == "triangle":
            if n != 6:
                raise ValueError(f"the 'triangle' formation has 6 slots; n_agents is {n}")
            xy = np.asarray(PAPER_SLOTS, dtype=float) * (spacing / 2.0)
        elif formation == "line":
            xy = np.column_stack([np.zeros(n), (np.arange(n) - (n - 1) / 2.0) * spacing])
        elif formation == "wedge":
            rank = (np.arange(n) + 1) // 2
            side = np.where(np.arange(n) % 2 == 1, 1.0, -1.0)
            xy = np.column_stack([-rank * spacing * math.cos(math.pi / 6), side * rank * spacing * math.sin(math.pi / 6)])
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
        arr = np.asarray(formation, dtype=float)
        if arr.ndim != 2 or arr.shape[1] not in (2, 3):
            raise ValueError(f"custom formation must have shape (N, 2) or (N, 3); got {arr.shape}")
        if arr.shape[0] != n:
            raise ValueError(f"custom formation has {arr.shape[0]} slots; n_agents is {n}")
        if not np.all(np.isfinite(arr)):
            raise ValueError("custom formation slots must be finite")
        slots = arr.copy() if arr.shape[1] == 3 else np.column_stack([arr, np.full(n, float(heading))])
    return slots
