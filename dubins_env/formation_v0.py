"""``formation_v0``: simultaneous arrival of a Dubins fleet in a formation (PettingZoo).

    from dubins_env import formation_v0
    env = formation_v0.parallel_env(n_agents=6, formation="triangle", scenario="paper-A")
    observations, infos = env.reset(seed=0)

``parallel_env(**kw)`` is the parallel API, ``env(**kw)`` the AEC API (through
``parallel_to_aec``) and ``raw_env(**kw)`` the unwrapped AEC env, as in PettingZoo's own
envs. Spaces, rewards, arguments and episode rules: :mod:`dubins_env.envs.formation_parallel` (also
``help(formation_v0.raw_env)``).
"""

from typing import Any

from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from .envs import formation_parallel
from .envs.formation_parallel import ARGUMENTS_SECTION, FormationParallelEnv, raw_env

__doc__ = (__doc__ or "") + "\n" + (formation_parallel.__doc__ or "")  # help(formation_v0) shows the env tables


def parallel_env(**kwargs: Any) -> FormationParallelEnv:
    """The parallel environment: ``formation_v0.parallel_env(n_agents=6, ...)``; its rules are
    in ``help(formation_v0)``."""
    return FormationParallelEnv(**kwargs)


def env(**kwargs: Any) -> OrderEnforcingWrapper:
    """The AEC environment (the parallel one through ``parallel_to_aec``); its rules are in
    ``help(formation_v0)``."""
    return OrderEnforcingWrapper(raw_env(**kwargs))


parallel_env.__doc__ = (parallel_env.__doc__ or "") + ARGUMENTS_SECTION
env.__doc__ = (env.__doc__ or "") + ARGUMENTS_SECTION


__all__ = ["env", "parallel_env", "raw_env"]
