"""Gymnasium and PettingZoo environments for fleets of Dubins vehicles.

Importing the package registers ``dubins_env/Arrival-v0`` and ``dubins_env/Formation-v0``
with Gymnasium (Formation-v0 with :class:`dubins_env.formation_vector.FormationVectorEnv` as its
``vector_entry_point``, for ``gymnasium.make_vec``); the PettingZoo environment is
:mod:`dubins_env.formation_v0`.
"""

import gymnasium

__version__ = "0.2.0"

for _id, _entry, _vector in (
        ("dubins_env/Arrival-v0", "dubins_env.arrival:ArrivalEnv", None),
        ("dubins_env/Formation-v0", "dubins_env.formation_env:FormationEnv", "dubins_env.formation_vector:make_vector_env")):
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=_entry, vector_entry_point=_vector)
