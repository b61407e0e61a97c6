"""The vector env's former module name: everything is in :mod:`dubins_env.formation_vector`."""

from .formation_vector import MASKED_BY_FINAL, OBSERVATION_LAYOUTS, FormationVectorEnv, make_vector_env

__all__ = ["FormationVectorEnv", "MASKED_BY_FINAL", "OBSERVATION_LAYOUTS", "make_vector_env"]
