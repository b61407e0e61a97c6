"""The argument table of every front end, written once: what ``help()`` shows for each env.

The defaults are read off :class:`~dubins_env.task.config.TaskConfig` (and the front ends'
own signatures), so the tables cannot drift from the code; the meanings, with their units,
are written here. Lengths are in distance units, times in time units (a vehicle of speed
``v`` flies ``v`` distance units in one), angles in radians counter-clockwise from +x.
"""

from __future__ import annotations

import inspect
from dataclasses import MISSING, fields
from enum import Enum
from typing import Any, Callable, Dict, Optional, Sequence

from .config import TaskConfig

MEANINGS: Dict[str, str] = {
    "n_agents": "number of vehicles (1 to 10,000); a custom formation array has this many slots; "
    "the paper scenarios have 6",
    "formation": '``"triangle"`` (rows of 1, 2, 3, ...; the paper\'s slots for 6 vehicles), ``"line"``, '
    '``"wedge"``, ``"circle"``, ``"grid"``, or an ``(N, 2)``/``(N, 3)`` array of slots (x, y [, heading])',
    "scenario": '``"random"``, ``"paper-A"``, ``"paper-B"``, ``"paper-C"`` (the paper\'s Tables 1-3)',
    "dt": "step duration (time units); the last step is shortened to end exactly at ``T``",
    "speed": "speed of every vehicle (distance units per time unit), or a sequence of N",
    "radius": "minimum turning radius of every vehicle (distance units), or a sequence of N",
    "arrival_time": '``"min"`` (the minimum common feasible time), ``"separated"`` (the earliest ``T`` of '
    "a plan that keeps every two vehicles ``2 collision_radius + 0.05`` apart, "
    ":func:`planners.schedule_arrival` with ``separation``; its best attempt's ``T`` when none is found; "
    '``"min"`` without collisions), or a number (time units, solvable or not)',
    "arrival_slack": 'with ``"min"`` or ``"separated"``: ``T >= (1 + slack) T_min``; 0 or more',
    "max_cycles": "None, or truncate every agent after this many steps",
    "action_type": '``"continuous"``: a turn command in ``[-1, 1]`` (curvature ``u / r``); ``"discrete"``: '
    "0 full right, 1 straight, 2 full left",
    "reward": '``"sparse"`` (the final score only) or ``"shaped"`` (plus potential-based shaping)',
    "shaping_gamma": "discount of the shaping potential; should equal the learner's",
    "heading_weight": "weight of the final heading error (radians) against the position error "
    "(turning radii); 0 scores position only",
    "n_neighbours": "nearest neighbours in each observation (``k = min(n_neighbours, N - 1)``)",
    "feasibility_features": "append ``lm``, ``l1``, ``l2`` of the remaining problem (in turning radii)",
    "neighbour_intent": "append, for each neighbour, its last turn command and its spare length negated, "
    "``(lm_j - b_j) / r_j`` (what a vehicle would broadcast of its plan)",
    "pos_tol": "arrival tolerance on the position (distance units)",
    "heading_tol": "arrival tolerance on the heading (radians)",
    "collision_radius": "vehicle disc radius (distance units); 0 disables collisions",
    "collision_penalty": "reward taken off a vehicle per contact it begins; 0 or more",
    "obstacles": "static polygons, each an ``(M, 2)`` array of vertices in order, simple (convex or "
    "concave; a self-intersecting one, or one flat to within 1e-12 of its size, is refused)",
    "on_collision": '``"count"`` (count contacts) or ``"terminate"`` (end the episode at the first)',
    "start_region": "``(x0, x1, y0, y1)`` of the random starts (distance units); by default "
    "``(-5, 5, -5, 5)``, grown to hold a fleet of more than 42 (``default_start_region``)",
    "min_separation": "least distance between two random starts (distance units)",
    "formation_spacing": "distance between neighbouring slots (distance units)",
    "formation_heading": "heading of every slot and of the formation's axis (radians)",
    "assignment": '``"fixed"``: vehicle ``i`` takes slot ``i``; ``"optimal"``: the assignment with the '
    "smallest common arrival time (:func:`planners.assign_slots`)",
    "render_mode": '``None``, ``"human"`` (a pygame window) or ``"rgb_array"`` (frames)',
}


def _default(value: Any) -> str:
    if isinstance(value, Enum):
        return f"``{type(value).__name__}.{value.name}``"
    if isinstance(value, str):
        return f'``"{value}"``'
    return f"``{value!r}``"


def config_defaults() -> Dict[str, Any]:
    """TaskConfig's constructor arguments and their defaults."""
    return {f.name: f.default for f in fields(TaskConfig) if f.init and f.default is not MISSING}


def argument_table(
    signature_of: Optional[Callable] = None,
    exclude: Sequence[str] = (),
    own: Optional[Dict[str, str]] = None,
) -> str:
    """The markdown table of a front end's arguments: its own (``own``: name -> meaning, the
    defaults read from ``signature_of``), then TaskConfig's but ``exclude``."""
    own = dict(own or {})
    signature = inspect.signature(signature_of) if signature_of is not None else None
    defaults = config_defaults()
    rows = ["| argument | default | meaning |", "| --- | --- | --- |"]
    for name, meaning in own.items():
        param = signature.parameters.get(name) if signature is not None else None
        if param is not None and param.default is inspect.Parameter.empty:
            shown = "required"
        elif param is not None:
            shown = _default(param.default)
        else:
            shown = _default(defaults[name])
        rows.append(f"| ``{name}`` | {shown} | {meaning} |")
    for name, default in defaults.items():
        if name in exclude or name in own:
            continue
        rows.append(f"| ``{name}`` | {_default(default)} | {MEANINGS[name]} |")
    return "\n".join(rows)


def with_arguments(doc: Optional[str], table: str, heading: str = "Arguments") -> str:
    """``doc`` followed by the argument table (what ``help()`` shows)."""
    return f"{(doc or '').rstrip()}\n\n{heading}:\n\n{table}\n"
