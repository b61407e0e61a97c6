"""Glue for RLlib (the ``rllib`` extra); the core package never imports it.

- :func:`register` registers ``formation_v0`` with Ray Tune under a name, wrapped in
  RLlib's ``ParallelPettingZooEnv``; the env config is the ``formation_v0`` keyword arguments.
- :class:`RLlibPolicy` turns a trained RLModule into a :mod:`dubins_env.baselines.policies` policy,
  so that :func:`dubins_env.baselines.evaluation.evaluate` scores it like the baselines.
"""

from __future__ import annotations

from typing import Any, Dict

import numpy as np

from ..baselines.policies import Policy


def register(name: str = "formation_v0") -> str:
    """Register ``formation_v0.parallel_env(**env_config)`` as an RLlib multi-agent env; returns ``name``."""
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.tune.registry import register_env

    from .. import formation_v0

    register_env(name, lambda env_config: ParallelPettingZooEnv(formation_v0.parallel_env(**dict(env_config))))
    return name


class RLlibPolicy(Policy):
    """Act with one RLModule shared by every vehicle: the mean action (deterministic) by default."""

    name = "rllib"

    def __init__(self, module: Any, deterministic: bool = True, name: str = "rllib"):
        self.module, self.deterministic, self.name = module, deterministic, name
        self._dist = module.get_inference_action_dist_cls()

    def act(self, env: Any, observations: Dict[str, np.ndarray]) -> Dict[str, Any]:
        import torch

        agents = list(observations)
        batch = torch.from_numpy(np.stack([observations[a] for a in agents]))
        with torch.no_grad():
            out = self.module.forward_inference({"obs": batch})
        dist = self._dist.from_logits(out["action_dist_inputs"])
        actions = (dist.to_deterministic() if self.deterministic else dist).sample().numpy()
        return {a: actions[k] for k, a in enumerate(agents)}
