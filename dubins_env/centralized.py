"""``dubins_env/Formation-v0``: the formation task with one centralized controller (Gymnasium).

The same task as :mod:`dubins_env.formation_v0` (see :mod:`dubins_env.multiagent` for the
full rules and arguments), seen by a single-agent algorithm that controls every vehicle.

| | |
| --- | --- |
| Action space | ``Box(-1, 1, (N,), float32)``: one turn command per vehicle; ``action_type="discrete"``: ``MultiDiscrete([3] * N)`` |
| Observation space | ``Box(-inf, inf, (N * D,), float32)``: the per-vehicle observations of ``formation_v0`` (``D = 7 + 4k [+ 3]``), vehicle 0 first |
| Reward | the sum over vehicles of the ``formation_v0`` rewards (``"sparse"`` or ``"shaped"``) |
| Starting state | as ``formation_v0`` (``scenario`` ``"random"`` or ``"paper-A/B/C"``) |
| Episode end | terminated exactly at the arrival time ``T`` (or at a collision with ``on_collision="terminate"``); truncated after ``max_cycles`` steps |
| Info | per step ``time``, ``time_to_go``, ``collisions``; at the end the formation scores (``formation_error``, ``heading_rmse``, ``shape_error``, ``arrival_times``, ``arrival_spread``, ``success``, ...) |

    import gymnasium as gym, dubins_env
    env = gym.make("dubins_env/Formation-v0", n_agents=6, scenario="paper-B")
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import gymnasium as gym
import numpy as np
from gymnasium import logger, spaces

from .rendering import Renderer
from .task import FormationTask, TaskConfig


class FormationEnv(gym.Env):
    """Centralized formation control (see the module docstring)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}

    def __init__(self, render_mode: Optional[str] = None, **kwargs: Any):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}; got {render_mode!r}")
        self.render_mode = render_mode
        self.config = TaskConfig(**kwargs)
        self.task = FormationTask(self.config, num_envs=1)
        n = self.config.n_agents
        self.observation_space = spaces.Box(-np.inf, np.inf, (n * self.config.obs_dim,), np.float32)
        if self.config.action_type == "discrete":
            self.action_space = spaces.MultiDiscrete([3] * n)
        else:
            self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self._renderer = Renderer(render_mode, self.metadata["render_fps"]) if render_mode else None
        self._finished = True

    @property
    def poses(self) -> np.ndarray:
        view = self.task.fleet.poses[0].view()
        view.flags.writeable = False
        return view

    @property
    def slots(self) -> np.ndarray:
        view = self.task.fleet.slots[0].view()
        view.flags.writeable = False
        return view

    @property
    def time(self) -> float:
        return float(self.task.fleet.time[0])

    @property
    def arrival_time(self) -> float:
        return float(self.task.fleet.arrival_time[0])

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        options = dict(options or {})
        self.task.reset(0, self.np_random, starts=options.pop("starts", None), slots=options.pop("slots", None),
                        arrival_time=options.pop("arrival_time", None))
        if options:
            logger.warn(f"reset ignores unknown options {sorted(options)}; known: starts, slots, arrival_time")
        self._finished = False
        if self._renderer is not None:
            f = self.task.fleet
            self._renderer.start_episode(f.poses[0], f.slots[0], self.config.obstacles, float(self.config.radii.max()))
        if self.render_mode == "human":
            self.render()
        return self.task.observe()[0].reshape(-1), self.task.step_info(0)

    def step(self, action):
        if self._finished:
            raise ValueError("step() called on a finished episode; call reset() first")
        try:
            raw = np.asarray(action, dtype=float).reshape(1, -1)
        except (TypeError, ValueError):
            raise ValueError(f"action must be {self.config.n_agents} numbers; got {action!r}") from None
        if raw.shape[1] != self.config.n_agents:
            raise ValueError(f"action must have {self.config.n_agents} entries (one per vehicle); got {raw.shape[1]}")
        rewards, terminated, truncated = self.task.step(raw, envs=np.array([0]))
        term, trunc = bool(terminated[0]), bool(truncated[0])
        self._finished = term or trunc
        info = self.task.final_info(0) if self._finished else self.task.step_info(0)
        if self._renderer is not None:
            self._renderer.record(self.task.fleet.poses[0])
        if self.render_mode == "human":
            self.render()
        return self.task.observe()[0].reshape(-1), float(rewards[0].sum()), term, trunc, info

    def render(self):
        if self._renderer is None:
            return None
        f = self.task.fleet
        return self._renderer.draw(f.poses[0], f.slots[0], self.config.obstacles, self.config.collision_radius,
                                   float(f.time[0]), float(f.arrival_time[0] - f.time[0]))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
