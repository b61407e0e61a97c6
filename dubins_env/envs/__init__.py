"""The front ends: thin adapters of :class:`dubins_env.task.formation_task.FormationTask`.

``formation_parallel`` is the PettingZoo parallel and AEC env (:mod:`dubins_env.formation_v0`),
``formation_env`` Gymnasium's ``Formation-v0`` (the fleet as one agent), ``arrival``
``Arrival-v0`` (one vehicle), ``formation_vector`` :class:`FormationVectorEnv` (Gymnasium's
vector API over the batched core) and ``torchrl_env`` the TorchRL env on top of it;
``adapter`` is what the single-env front ends share and ``rendering`` draws them.
"""
