"""``dubins_env/Arrival-v0``: one Dubins vehicle must reach an oriented goal at time ``T``.

The single-vehicle version of the formation task (same core, rewards and observation
layout as :mod:`dubins_env.envs.formation_parallel`, with no neighbours). The point is the timing: a
curvature-bounded vehicle cannot fly every length, so ``T`` is drawn from what is feasible.

| | |
| --- | --- |
| Action space | ``Box(-1, 1, (1,), float32)`` turn command (curvature ``u / r``); ``action_type="discrete"``: ``Discrete(3)`` (right, straight, left) |
| Observation space | ``Box(-inf, inf, (7 [+ 3],), float32)``: goal x, y in the vehicle's frame, sin and cos of the heading offset, time to go, speed, radius [, ``(lm - b)/r``, ``(l1 - b)/r``, ``(l2 - b)/r`` with ``b = v (T - t)``] |
| Reward | ``"sparse"``: ``-(e / r + w h)`` at the end (``e`` the distance to the goal, ``h`` the heading error in radians, ``w`` = ``heading_weight``, default 1); ``"shaped"``: plus ``gamma Phi(s') - Phi(s)``, ``Phi = -dist(v (T - t), F) / r`` |
| Starting state | start and goal poses uniform in ``start_region`` (default ``(-5, 5, -5, 5)``), headings uniform in ``[0, 2 pi)`` |
| Episode end | terminated exactly at ``T`` (the last step is shortened); truncated after ``max_cycles`` steps if given |
| Info | the keys of ``formation_v0``'s info at every step (same keys, types and shapes from ``reset`` on, all finite; the scores when ``episode_end`` is True, -1.0 before), ``position_error`` and ``length_drawn`` |

``arrival_time`` (also a reset option, for curricula):

| value | ``T`` |
| --- | --- |
| ``"random"`` (default) | ``s / v`` with ``s`` uniform over the feasible lengths in ``[lm, lm + max_extra_length * r]`` (always solvable) |
| ``"min"`` | ``lm / v``, the shortest path |
| ``"gap"`` | ``s / v`` with ``s`` uniform in the gap ``(l1, l2)``: unsolvable on purpose (pairs are redrawn until one has a gap) |
| a number | exactly that |

Reset options: ``arrival_time`` (above), ``starts`` and ``slots`` (the start and the goal,
a pose or a ``(1, 3)`` array; either one not given is drawn). A refused reset (a bad
option) raises ``ValueError`` and changes nothing: the running episode, the generator and
``length_drawn`` stay as they were.

The other arguments are in the table below.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np

from planners import feasible_lengths
from planners.pose import is_real, pose_array, real_array

from .. import checks
from ..task.arguments import MEANINGS, argument_table, with_arguments
from ..task.config import TaskConfig
from ..task.scenarios import check_arrival_time, draw_length
from .adapter import RENDER_MODES, SingleEnvAdapter

ARRIVAL_MODES = ("random", "min", "gap")
_NOT_HERE = (
    "n_agents",
    "formation",
    "scenario",
    "n_neighbours",
    "neighbour_intent",
    "arrival_slack",
    "formation_spacing",
    "formation_heading",
    "min_separation",
)


def _random_pose(rng: np.random.Generator, x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
    return np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(0, 2 * math.pi)])


def _one_pose(value: Any, name: str) -> np.ndarray:
    """A pose given as ``(x, y, theta)`` or as a ``(1, 3)`` array, validated."""
    arr = real_array(value, name)
    return pose_array(arr[None] if arr.shape == (3,) else arr, 1, name)[0]


class ArrivalEnv(SingleEnvAdapter, gym.Env):
    """One vehicle, one goal, one arrival time (see the module docstring)."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": SingleEnvAdapter.render_fps}

    def __init__(
        self,
        render_mode: Optional[str] = None,
        arrival_time: Any = "random",
        max_extra_length: float = 2 * math.pi,
        **kwargs: Any,
    ):
        bad = [k for k in kwargs if k in _NOT_HERE]
        if bad:
            raise ValueError(f"Arrival-v0 has one vehicle and no formation; it takes no {bad}")
        self.arrival_mode = check_arrival_time(arrival_time, ARRIVAL_MODES)
        if not (is_real(max_extra_length) and math.isfinite(float(max_extra_length)) and max_extra_length > 0):
            raise ValueError(f"max_extra_length must be positive and finite; got {max_extra_length!r}")
        self.max_extra_length = float(max_extra_length)
        self._setup(
            render_mode,
            TaskConfig.from_kwargs(
                "Arrival-v0",
                ("render_mode", "arrival_time", "max_extra_length"),
                n_agents=1,
                formation=np.zeros((1, 3)),
                **kwargs,
            ),
        )
        self.observation_space = self.config.observation_space()
        self.action_space = self.config.action_space()
        self.length_drawn = math.nan

    def _draw_problem(self, mode, start=None, goal=None):
        """Start, goal, the length to fly and the pair's feasible set, for this episode's mode
        (``start`` and ``goal`` when the reset options gave them)."""
        rng, cfg = self.np_random, self.config
        x0, x1, y0, y1 = cfg.start_region
        r, v = float(cfg.radii[0]), float(cfg.speeds[0])
        if start is not None or goal is not None:
            start = _random_pose(rng, x0, x1, y0, y1) if start is None else _one_pose(start, "starts")
            goal = _random_pose(rng, x0, x1, y0, y1) if goal is None else _one_pose(goal, "slots")
            fs = feasible_lengths(start, goal, r)
            length = mode * v if not isinstance(mode, str) else draw_length(mode, fs, rng, self.max_extra_length * r)
            if length is None:
                raise ValueError(
                    f"arrival_time 'gap': the pair given has no gap in its feasible lengths {fs.intervals}"
                )
            return start, goal, length, fs
        for _ in range(10000):
            start = _random_pose(rng, x0, x1, y0, y1)
            goal = _random_pose(rng, x0, x1, y0, y1)
            fs = feasible_lengths(start, goal, r)
            length = mode * v if not isinstance(mode, str) else draw_length(mode, fs, rng, self.max_extra_length * r)
            if length is not None:
                return start, goal, length, fs
        raise ValueError("no start/goal pair with a gap was found in start_region")  # pragma: no cover

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        options = checks.options(options, "keys starts, slots, arrival_time")
        seed = checks.seed(seed)
        mode = check_arrival_time(options.pop("arrival_time", self.arrival_mode), ARRIVAL_MODES)
        given = (options.pop("starts", None), options.pop("slots", None))

        def begin():
            super(ArrivalEnv, self).reset(seed=seed)
            start, goal, length, fs = self._draw_problem(mode, *given)
            if length <= 0:
                length = self.max_extra_length * float(self.config.radii[0])  # start on the goal: fly a loop's worth
            self._begin(
                self.np_random,
                options,
                known=(),
                starts=start[None],
                slots=goal[None],
                arrival_time=length / float(self.config.speeds[0]),
                sets=[fs],
            )
            return float(length)

        self.length_drawn = self._atomically(begin)  # a refused reset keeps the running episode's
        return self.task.observe()[0, 0], self._info()

    def _info(self) -> Dict[str, Any]:
        info = self.task.info(0)
        info["position_error"] = float(info["position_errors"][0])
        info["length_drawn"] = self.length_drawn
        return info

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        if self.task.done[0]:
            raise ValueError("step() called on a finished episode; call reset() first")
        raw = (
            checks.numbers(action, "action").astype(float).reshape(-1)
        )  # refuses anything but numbers, naming its dtype
        if raw.size != 1:
            raise ValueError(f"action must be one number (shape (1,)); got shape {np.shape(action)}")
        rewards, terminated, truncated = self.task.step(raw.reshape(1, 1), envs=np.array([0]))
        term, trunc = bool(terminated[0]), bool(truncated[0])
        info = self._info()
        self._after_step()
        return self.task.observe()[0, 0], float(rewards[0, 0]), term, trunc, info


ArrivalEnv.__doc__ = with_arguments(
    __doc__,
    argument_table(
        ArrivalEnv.__init__,
        exclude=_NOT_HERE,
        own={
            "arrival_time": '``"random"``, ``"min"``, ``"gap"`` or a number (time units): the table above',
            "max_extra_length": 'with ``"random"``: the feasible lengths drawn lie in ``[lm, lm + '
            "max_extra_length * r]`` (in turning radii; positive)",
            "render_mode": MEANINGS["render_mode"],
        },
    ),
)
