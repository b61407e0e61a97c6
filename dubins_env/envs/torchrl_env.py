"""The formation task as a batched TorchRL env (``torchrl`` from the ``clients`` or ``benchmarl`` extra).

:class:`FormationTorchEnv` is a :class:`torchrl.envs.EnvBase` with ``batch_size=(num_envs,)``
over one :class:`~dubins_env.envs.formation_vector.FormationVectorEnv` (the batched core, stepped
as one array program, not a loop over env objects), laid out the way TorchRL's multi-agent
envs (VMAS, PettingZoo) are:

| key | shape | what |
| --- | --- | --- |
| ``("vehicle", "observation")`` | (E, N, D) float32 | ``formation_v0``'s per-vehicle observations |
| ``("vehicle", "action")`` | (E, N, 1) float32 in [-1, 1]; discrete: (E, N) int64 in {0, 1, 2} | turn commands, as ``formation_v0`` |
| ``("vehicle", "reward")`` | (E, N, 1) float32 | each vehicle's reward |
| ``("vehicle", "info", k)`` | (E, N) | ``episode_end``, ``formation_error``, ``heading_rmse``, ``success`` (the env's episode result, -1 / 0 before its end) and ``collisions`` |
| ``"state"`` | (E, 10 N + 1) float32 | ``formation_v0``'s ``state()``, the global view for centralised critics |
| ``"done"``, ``"terminated"``, ``"truncated"`` | (E, 1) bool | the vehicles of an env finish together |

The group is ``"vehicle"``, as ``PettingZooWrapper`` names ``formation_v0``'s agents. Resets
follow TorchRL: a ``"_reset"`` mask resets only those envs (the others keep running);
:meth:`set_seed` reseeds env ``i`` with ``seed + i``. Every keyword of ``formation_v0``
works (``scenario``, ``n_agents``, ``dt``, ``reward``, ``feasibility_features``, ...);
``action_type="discrete"`` gives categorical actions.

    from dubins_env.envs.torchrl_env import FormationTorchEnv
    env = FormationTorchEnv(num_envs=32, scenario="random", dt=0.1)
    td = env.rollout(200, break_when_any_done=False)   # envs reset as their episodes end
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import torch
from gymnasium import spaces
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from .. import checks
from .formation_vector import FormationVectorEnv

GROUP = "vehicle"
INFO_KEYS = ("episode_end", "formation_error", "heading_rmse", "success", "collisions")


class FormationTorchEnv(EnvBase):
    """See the module docstring. ``num_envs`` envs of ``formation_v0(**kwargs)`` on ``device``."""

    def __init__(self, num_envs: int = 1, device: Any = "cpu", seed: Optional[int] = None, **kwargs: Any):
        if "autoreset_mode" in kwargs or "observation_layout" in kwargs:
            raise ValueError(
                "FormationTorchEnv sets autoreset_mode and observation_layout itself; "
                f"got {sorted(k for k in kwargs if k in ('autoreset_mode', 'observation_layout'))}"
            )
        self.envs = FormationVectorEnv(num_envs, observation_layout="per_vehicle", autoreset_mode="Disabled", **kwargs)
        super().__init__(device=device, batch_size=torch.Size([self.envs.num_envs]))
        config = self.envs.config
        e, n = self.envs.num_envs, config.n_agents
        self.n_agents = n
        obs_space, act_space, state_space = config.observation_space(), config.action_space(), config.state_space()
        self.discrete = config.action_type == "discrete"
        self.group_map = {GROUP: [f"{GROUP}_{i}" for i in range(n)]}
        info = Composite(
            {k: Unbounded((e, n), dtype=torch.float32, device=self.device) for k in INFO_KEYS},
            shape=(e, n),
            device=self.device,
        )
        self.observation_spec = Composite(
            {
                GROUP: Composite(
                    {
                        "observation": Unbounded((e, n, *obs_space.shape), dtype=torch.float32, device=self.device),
                        "info": info,
                    },
                    shape=(e, n),
                    device=self.device,
                ),
                "state": Unbounded((e, *state_space.shape), dtype=torch.float32, device=self.device),
            },
            shape=(e,),
            device=self.device,
        )
        if isinstance(act_space, spaces.Discrete):
            action = Categorical(int(act_space.n), shape=(e, n), dtype=torch.int64, device=self.device)
        else:
            assert isinstance(act_space, spaces.Box)
            action = Bounded(
                float(act_space.low[0]),
                float(act_space.high[0]),
                shape=(e, n, *act_space.shape),
                dtype=torch.float32,
                device=self.device,
            )
        self.action_spec = Composite(
            {GROUP: Composite({"action": action}, shape=(e, n), device=self.device)}, shape=(e,), device=self.device
        )
        self.reward_spec = Composite(
            {
                GROUP: Composite(
                    {"reward": Unbounded((e, n, 1), dtype=torch.float32, device=self.device)},
                    shape=(e, n),
                    device=self.device,
                )
            },
            shape=(e,),
            device=self.device,
        )
        self.done_spec = Composite(
            {
                k: Categorical(2, shape=(e, 1), dtype=torch.bool, device=self.device)
                for k in ("done", "terminated", "truncated")
            },
            shape=(e,),
            device=self.device,
        )
        self._started = False
        if seed is not None:
            self.set_seed(seed)

    def _set_seed(self, seed: Optional[int]) -> None:
        # env i draws its episodes from seed + i (the FormationVectorEnv convention); the
        # episodes now running are replaced by the first ones of the new generators
        seed = checks.seed(seed, "None or a non-negative integer")
        self.envs.reset(seed=seed)
        self._started = True

    def _reset(self, tensordict: Optional[TensorDictBase] = None, **kwargs: Any) -> TensorDictBase:
        mask = None
        if tensordict is not None and "_reset" in tensordict.keys():
            given = tensordict.get("_reset")
            if given.dtype != torch.bool or given.numel() != self.envs.num_envs:
                raise ValueError(
                    f"'_reset' must be a bool mask of one entry per env, shape ({self.envs.num_envs}, 1) "
                    f"or ({self.envs.num_envs},); got {given.dtype} of shape {tuple(given.shape)}"
                )
            mask = given.reshape(self.envs.num_envs).cpu().numpy()
            if mask.all():
                mask = None
        if mask is None and not self._started:
            obs = self.envs.reset()[0]
        elif mask is not None and mask.any():
            obs = self.envs.reset(options={"reset_mask": mask})[0]
        else:  # just seeded, or nothing to reset
            obs = self.envs.task.observe()
        self._started = False  # the next full reset draws new episodes
        zeros = np.zeros(self.envs.num_envs, dtype=bool)
        return self._out(obs, self.envs.task.infos(zeros), zeros, zeros, rewards=None)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get((GROUP, "action")).detach().cpu().numpy()
        e, n = self.envs.num_envs, self.n_agents
        expected = (e, n) if self.discrete else (e, n, 1)
        if action.shape != expected:
            raise ValueError(f"('{GROUP}', 'action') must have shape {expected}; got {action.shape}")
        ended = np.flatnonzero(self.envs.task.done)
        if ended.size:
            raise ValueError(
                f"the episodes of envs {ended.tolist()} have ended: reset them first "
                "(a '_reset' mask, as TorchRL's rollouts and collectors do)"
            )
        self._started = False  # a reset after steps draws new episodes, even just after a seed
        obs, _, terminated, truncated, info = self.envs.step(action.reshape(e, n))
        return self._out(obs, info, terminated, truncated, rewards=info["agent_rewards"])

    def _out(self, obs: np.ndarray, info, terminated: np.ndarray, truncated: np.ndarray, rewards: Optional[np.ndarray]):
        # obs: what the vector env just returned (its observations are computed once a step)
        e, n = self.envs.num_envs, self.n_agents
        per_vehicle = {
            k: torch.as_tensor(
                np.broadcast_to(np.asarray(info[k], dtype=np.float32)[:, None], (e, n)).copy(), device=self.device
            )
            for k in INFO_KEYS
        }
        group = {
            "observation": torch.as_tensor(obs, device=self.device),
            "info": TensorDict(per_vehicle, batch_size=(e, n), device=self.device),
        }
        if rewards is not None:
            group["reward"] = torch.as_tensor(rewards, dtype=torch.float32, device=self.device).unsqueeze(-1)
        term = torch.as_tensor(terminated, device=self.device).unsqueeze(-1)
        trunc = torch.as_tensor(truncated, device=self.device).unsqueeze(-1)
        return TensorDict(
            {
                GROUP: TensorDict(group, batch_size=(e, n), device=self.device),
                "state": torch.as_tensor(self.envs.state(), device=self.device),
                "done": term | trunc,
                "terminated": term,
                "truncated": trunc,
            },
            batch_size=self.batch_size,
            device=self.device,
        )
