"""``FormationVectorEnv``: many formation episodes stepped as one array program.

A :class:`gymnasium.vector.VectorEnv` over ``num_envs`` copies of the formation task (the
same :class:`~dubins_env.task.FormationTask` core as ``formation_v0`` and
``Formation-v0``, not a loop over env objects):

| | |
| --- | --- |
| ``single_observation_space`` | ``Box(-inf, inf, (N, D), float32)``: the per-vehicle observations of ``formation_v0`` |
| ``single_action_space`` | ``Box(-1, 1, (N,), float32)`` turn commands (``action_type="discrete"``: ``MultiDiscrete([3] * N)``) |
| reward | (num_envs,) sum over the env's vehicles; per-vehicle rewards in ``info["agent_rewards"]`` (num_envs, N) |
| autoreset | ``AutoresetMode.NEXT_STEP``: the step after an episode ends resets that env (its action is ignored, reward 0) |
| info | batched: ``time``, ``time_to_go``, ``collisions``, ``agent_rewards`` every step; at the end of an episode ``formation_error``, ``heading_rmse``, ``shape_error``, ``arrival_spread``, ``success``, ``arrival_time``, each with its ``_key`` mask |

    from dubins_env.vector import FormationVectorEnv
    envs = FormationVectorEnv(num_envs=1024, n_agents=6)
    obs, info = envs.reset(seed=0)               # obs: (1024, 6, D)
    obs, rew, term, trunc, info = envs.step(envs.action_space.sample())

Every keyword of ``formation_v0`` works here (``formation``, ``scenario``, ``dt``, ``reward``, ...).
Env ``i`` is seeded with ``seed + i``.
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .adapter import readonly
from .task import FormationTask, TaskConfig

_FINAL = ("formation_error", "heading_rmse", "shape_error", "arrival_spread", "success")


class FormationVectorEnv(VectorEnv):
    """See the module docstring."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int, n_agents: int = 6, **kwargs: Any):
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer; got {num_envs!r}")
        self.num_envs = int(num_envs)
        self.config = TaskConfig(n_agents=n_agents, **kwargs)
        self.task = FormationTask(self.config, num_envs=self.num_envs)
        n, d = self.config.n_agents, self.config.obs_dim
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (n, d), np.float32)
        if self.config.action_type == "discrete":
            self.single_action_space = spaces.MultiDiscrete([3] * n)
        else:
            self.single_action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs = [np.random.default_rng() for _ in range(self.num_envs)]
        self._needs_reset = np.ones(self.num_envs, dtype=bool)
        self.render_mode = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        if seed is not None:
            self._rngs = [np.random.default_rng(seed + i) for i in range(self.num_envs)]
            self.action_space.seed(seed)
        for e in range(self.num_envs):
            self.task.reset(e, self._rngs[e])
        self._needs_reset[:] = False
        return self.task.observe(), self._info(np.zeros((self.num_envs, self.config.n_agents)))

    def step(self, actions):
        actions = np.asarray(actions)
        expected = (self.num_envs, self.config.n_agents)
        if actions.shape != expected:
            raise ValueError(f"actions must have shape {expected} (num_envs, n_agents); got {actions.shape}")
        rewards = np.zeros(expected)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        restart = np.flatnonzero(self._needs_reset)
        for e in restart:
            self.task.reset(e, self._rngs[e])
        live = np.flatnonzero(~self._needs_reset)
        if live.size:
            r, te, tr = self.task.step(actions[live], envs=live)
            rewards[live], terminated[live], truncated[live] = r, te, tr
        self._needs_reset[:] = False
        self._needs_reset[live] = terminated[live] | truncated[live]
        info = self._info(rewards, finished=np.flatnonzero(terminated | truncated))
        return self.task.observe(), rewards.sum(axis=1), terminated, truncated, info

    def reset_finished(self) -> np.ndarray:
        """Reset now the envs whose episodes ended in the last step (rather than at the next
        step, for libraries that expect same-step autoreset); returns the observations."""
        for e in np.flatnonzero(self._needs_reset):
            self.task.reset(e, self._rngs[e])
        self._needs_reset[:] = False
        return self.task.observe()

    def _info(self, agent_rewards: np.ndarray, finished: Optional[np.ndarray] = None) -> Dict[str, Any]:
        f = self.task.fleet
        info: Dict[str, Any] = {
            "time": f.time.copy(),
            "time_to_go": f.arrival_time - f.time,
            "collisions": self.task.collisions.copy(),
            "agent_rewards": agent_rewards,
        }
        for key in ("time", "time_to_go", "collisions", "agent_rewards"):
            info["_" + key] = np.ones(self.num_envs, dtype=bool)
        if finished is not None and finished.size:
            scores = f.scores()
            mask = np.zeros(self.num_envs, dtype=bool)
            mask[finished] = True
            for key in _FINAL:
                values = np.where(mask, scores[key], False if key == "success" else np.nan)
                info[key], info["_" + key] = values, mask
            info["arrival_time"], info["_arrival_time"] = np.where(mask, f.arrival_time, np.nan), mask
        return info

    @property
    def poses(self) -> np.ndarray:
        """(num_envs, N, 3), read-only."""
        return readonly(self.task.fleet.poses)

    @property
    def slots(self) -> np.ndarray:
        """(num_envs, N, 3), read-only."""
        return readonly(self.task.fleet.slots)

    @property
    def arrival_time(self) -> np.ndarray:
        return self.task.fleet.arrival_time.copy()
