"""The PettingZoo env's former module name: everything is in :mod:`dubins_env.formation_parallel`."""

from .formation_parallel import FormationParallelEnv, raw_env

__all__ = ["FormationParallelEnv", "raw_env"]
