"""``dubins_env/Formation-v0``: the formation task with one centralized controller (Gymnasium).

The same task as :mod:`dubins_env.formation_v0` (see :mod:`dubins_env.envs.formation_parallel` for the
full rules; the arguments are in the table below), seen by a single-agent algorithm that controls every vehicle.

| | |
| --- | --- |
| Action space | ``Box(-1, 1, (N,), float32)``: one turn command per vehicle; ``action_type="discrete"``: ``MultiDiscrete([3] * N)`` |
| Observation space | ``Box(-inf, inf, (N * D,), float32)``: the per-vehicle observations of ``formation_v0`` (``D = 7 + 4k [+ 3] [+ 2k]``), vehicle 0 first |
| Reward | the sum over vehicles of the ``formation_v0`` rewards (``"sparse"`` or ``"shaped"``) |
| Starting state | as ``formation_v0`` (``scenario`` ``"random"`` or ``"paper-A/B/C"``) |
| Episode end | terminated exactly at the arrival time ``T`` (or at a collision with ``on_collision="terminate"``); truncated after ``max_cycles`` steps |
| Info | the keys of ``formation_v0``'s info at every step (same keys, types and shapes from ``reset`` on, all finite; the scores ``formation_error``, ``heading_rmse``, ``success``, ... when ``episode_end`` is True, -1.0 before) and ``agent_rewards`` (N,), each vehicle's reward |

    import gymnasium as gym, dubins_env
    env = gym.make("dubins_env/Formation-v0", n_agents=6, scenario="paper-B")
    envs = gym.make_vec("dubins_env/Formation-v0", num_envs=64)   # FormationVectorEnv, same spaces
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import gymnasium as gym
import numpy as np

from .. import checks
from ..task.arguments import MEANINGS, argument_table, with_arguments
from ..task.config import TaskConfig
from .adapter import RENDER_MODES, SingleEnvAdapter


class FormationEnv(SingleEnvAdapter, gym.Env):
    """Centralized formation control (see the module docstring)."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": SingleEnvAdapter.render_fps}

    def __init__(self, render_mode: Optional[str] = None, **kwargs: Any):
        self._setup(render_mode, TaskConfig.from_kwargs("Formation-v0", ("render_mode",), **kwargs))
        self.observation_space = self.config.fleet_observation_space()
        self.action_space = self.config.fleet_action_space()

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        seed = checks.seed(seed)

        def begin():
            super(FormationEnv, self).reset(seed=seed)
            self._begin(self.np_random, options)

        self._atomically(begin)
        return self.task.observe()[0].reshape(-1), self._info(np.zeros(self.config.n_agents))

    def _info(self, agent_rewards: np.ndarray) -> Dict[str, Any]:
        info = self.task.info(0)
        info["agent_rewards"] = agent_rewards
        return info

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        if self.task.done[0]:
            raise ValueError("step() called on a finished episode; call reset() first")
        raw = (
            checks.numbers(action, "action").astype(float).reshape(1, -1)
        )  # refuses anything but numbers, naming its dtype
        if raw.shape[1] != self.config.n_agents:
            raise ValueError(f"action must have {self.config.n_agents} entries (one per vehicle); got {raw.shape[1]}")
        rewards, terminated, truncated = self.task.step(raw, envs=np.array([0]))
        term, trunc = bool(terminated[0]), bool(truncated[0])
        info = self._info(rewards[0].copy())
        self._after_step()
        return self.task.observe()[0].reshape(-1), float(rewards[0].sum()), term, trunc, info


FormationEnv.__doc__ = with_arguments(
    __doc__,
    argument_table(FormationEnv.__init__, own={"render_mode": MEANINGS["render_mode"]}),
)
