"""The oracle as a teacher: its command at any state, computed from that state alone.

:class:`~dubins_env.baselines.policies.OraclePolicy` keeps the commands it planned at reset
and corrects them as it flies, so it must be asked once per step, in order, on its own
flight. Imitation learning (DAgger) asks instead "what would the oracle do here?" at the
states a learner visits. :class:`OracleTeacher` answers that without memory: for each
vehicle, the first command of the oracle's plan from its current pose to its slot with the
time left (:func:`teacher_command`); a policy too, so the teacher's own flight can be scored.

The plan from a state: the path of exactly the remaining length ``v (T - t)``
(:func:`planners.elongate`; the nearest feasible length when drift has left the remaining
one outside the feasible set), its per-step commands corrected jointly to end on the slot
at ``T`` (:func:`~dubins_env.baselines.control.shoot`). Close to the end of a flight a
vehicle slightly past its slot can only reach it exactly by a loop; a loop is not flown
when straighter commands end nearer, so the correction is also started from the straight
flight and the nearer end is kept (``MISS_RETRY`` decides when to try).

With ``deconflict=True`` (the default) the teacher, as the oracle re-planning in flight,
takes among the paths of the remaining length (:func:`planners.elongation.elongations`) the
one that keeps farthest from the paths the other vehicles would fly from where they are.
"""

from __future__ import annotations

from typing import Any, Callable, List, Sequence

import numpy as np

from planners import Path, elongate
from planners.elongation import elongations
from planners.separation import flights, pair_minima

from .control import shoot
from .policies import _PerEnv, _require_continuous, nearest_feasible

MISS_RETRY = 1e-6  # radii: a correction that misses the slot by more is tried again from the straight flight


def nearest_length(
    planner: Callable[..., Any], pose: Sequence[float], slot: Sequence[float], budget: float, r: float
) -> Any:
    """``planner(pose, slot, budget, r)``, or with the nearest feasible length to ``budget``."""
    return nearest_feasible(planner, pose, slot, budget, r)[0]


def path_commands(path: Path, v: float, durations: np.ndarray) -> np.ndarray:
    """The per-step commands (m,) that fly ``path`` at speed ``v`` over ``durations`` (m,): a
    step's command turns as much as the path does over the step's length, as
    :func:`~dubins_env.baselines.control.turn_command` of the path's tail (here from the
    path's turning angle, piecewise linear in arc length, for every step at once)."""
    lengths = np.array([seg.length for seg in path.segments], dtype=float)
    curvature = np.array(
        [0.0 if seg.kind == "S" else (1.0 if seg.kind == "L" else -1.0) / seg.radius for seg in path.segments]
    )
    at = np.concatenate([[0.0], np.cumsum(lengths)])
    turned = np.concatenate([[0.0], np.cumsum(curvature * lengths)])
    ends = np.minimum(np.concatenate([[0.0], np.cumsum(v * np.asarray(durations, dtype=float))]), path.length)
    angle = np.interp(ends, at, turned)
    ds = np.diff(ends)
    safe = np.where(ds > 0.0, ds, 1.0)
    return np.where(ds > 0.0, np.clip(np.diff(angle) * path.radius / safe, -1.0, 1.0), 0.0)


def teacher_command(
    pose: Sequence[float], slot: Sequence[float], v: float, r: float, durations: np.ndarray, path: Path
) -> float:
    """The first command of the flight along ``path`` corrected to end on ``slot`` after
    ``durations``, or of the straight flight corrected so, whichever ends nearer."""
    commands, miss = shoot(pose, slot, v, r, durations, path_commands(path, v, durations))
    if miss > MISS_RETRY * r:
        straight, straight_miss = shoot(pose, slot, v, r, durations, np.zeros(len(durations)))
        if straight_miss < miss:
            commands = straight
    return float(commands[0])


class OracleTeacher(_PerEnv):
    """The oracle's command at the current state of every vehicle, from that state alone
    (see the module docstring); ``labels`` counts the commands it gave."""

    name = "oracle-teacher"

    def __init__(self, deconflict: bool = True) -> None:
        if not isinstance(deconflict, (bool, np.bool_)):
            raise ValueError(f"deconflict must be True or False; got {deconflict!r}")
        self.deconflict = bool(deconflict)
        self.labels = 0

    def _reset_one(self, env) -> None:
        _require_continuous(env, "oracle teacher")

    def _reset_many(self, views) -> None:
        _require_continuous(views[0], "oracle teacher")

    def plans(self, env: Any) -> List[Path]:
        """Every vehicle's plan from the state of ``env``: its path of the remaining length,
        when deconflicting the one of them that keeps farthest from the others' own paths."""
        n = len(env.possible_agents)
        left = env.arrival_time - env.time
        alone: List[Path] = [
            nearest_length(elongate, env.poses[i], env.slots[i], float(env.speeds[i]) * left, float(env.radii[i]))
            for i in range(n)
        ]
        if not (self.deconflict and n > 1 and env.config.collision_radius > 0):
            return alone
        chosen = list(alone)
        for i in range(n):
            v, r = float(env.speeds[i]), float(env.radii[i])
            options = nearest_length(elongations, env.poses[i], env.slots[i], v * left, r)
            if len(options) < 2:
                continue
            others = [j for j in range(n) if j != i]
            speeds = [v] * len(options) + [float(env.speeds[j]) for j in others]
            pairs = [(a, len(options) + b) for a in range(len(options)) for b in range(len(others))]
            distance, _ = pair_minima(flights(options + [alone[j] for j in others], speeds), pairs, left)
            chosen[i] = options[int(np.argmax(distance.reshape(len(options), len(others)).min(axis=1)))]
        return chosen

    def commands(self, env: Any) -> np.ndarray:
        """Every vehicle's command (N,) at the state of ``env`` (a parallel env or an env view)."""
        durations = env.remaining_durations()
        n = len(env.possible_agents)
        if not len(durations):
            return np.zeros(n)
        plans = self.plans(env)
        self.labels += n
        return np.array(
            [
                teacher_command(env.poses[i], env.slots[i], float(env.speeds[i]), float(env.radii[i]), durations, p)
                for i, p in enumerate(plans)
            ]
        )

    def act(self, env: Any, observations: Any) -> Any:
        reset_on = getattr(self, "_env", None)
        if reset_on is None or reset_on() is not env:
            return super().act(env, observations)  # the same refusal as every baseline
        if hasattr(env, "num_envs"):
            return np.array([self.commands(view) for view in self._views], dtype=np.float32)
        u = self.commands(env)
        return {agent: np.array([u[env.possible_agents.index(agent)]], dtype=np.float32) for agent in env.agents}
