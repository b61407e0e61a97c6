"""Formation-v0's former module name: everything is in :mod:`dubins_env.formation_env`."""

from .formation_env import FormationEnv

__all__ = ["FormationEnv"]
