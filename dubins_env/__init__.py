"""Gymnasium and PettingZoo environments for fleets of Dubins vehicles.

The names users type:

- ``from dubins_env import formation_v0``: the PettingZoo env (``formation_v0.env()``,
  ``formation_v0.parallel_env()``, ``formation_v0.raw_env()``);
- ``gymnasium.make("dubins_env/Formation-v0")`` and ``gymnasium.make("dubins_env/Arrival-v0")``,
  registered on import (Formation-v0 with :class:`FormationVectorEnv` behind
  ``gymnasium.make_vec``);
- :class:`FormationVectorEnv`, many envs as one Gymnasium vector env;
- :class:`OraclePolicy`, :class:`ShortestPolicy`, :func:`make_policy` and :func:`evaluate`,
  the baselines and the benchmark's scoring;
- :class:`TaskConfig`, every env argument validated.

The rooms of the package: ``sim`` (the fleet, its neighbours and collisions), ``task``
(config, observations, scenarios, formations, the batched episode), ``envs`` (the
Gymnasium, PettingZoo, vector and TorchRL front ends), ``baselines`` (policies, the
oracle's control, evaluation), ``integrations`` (Stable-Baselines3, RLlib, BenchMARL), and
``cli`` and ``figures`` for the command line.
"""

from __future__ import annotations

import importlib
from typing import Any

import gymnasium

__version__ = "0.2.0"

for _id, _entry, _vector in (
    ("dubins_env/Arrival-v0", "dubins_env.envs.arrival:ArrivalEnv", None),
    (
        "dubins_env/Formation-v0",
        "dubins_env.envs.formation_env:FormationEnv",
        "dubins_env.envs.formation_vector:make_vector_env",
    ),
):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=_entry, vector_entry_point=_vector)

# imported on first use, so that `import dubins_env` stays light (no pettingzoo, pymunk or planners)
_PUBLIC = {
    "ArrivalEnv": "dubins_env.envs.arrival",
    "FormationEnv": "dubins_env.envs.formation_env",
    "FormationParallelEnv": "dubins_env.envs.formation_parallel",
    "FormationVectorEnv": "dubins_env.envs.formation_vector",
    "TaskConfig": "dubins_env.task.config",
    "Policy": "dubins_env.baselines.policies",
    "OraclePolicy": "dubins_env.baselines.policies",
    "ShortestPolicy": "dubins_env.baselines.policies",
    "RandomPolicy": "dubins_env.baselines.policies",
    "make_policy": "dubins_env.baselines.policies",
    "evaluate": "dubins_env.baselines.evaluation",
}

__all__ = sorted(_PUBLIC) + ["formation_v0"]


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
        globals()[name] = value
        return value
    if name == "formation_v0":
        return importlib.import_module("dubins_env.formation_v0")
    raise AttributeError(f"module 'dubins_env' has no attribute {name!r}")


def __dir__() -> list:
    return sorted(set(globals()) | set(__all__))
