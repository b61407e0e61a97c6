"""The formation task: what the vehicles are asked to do and how it is scored.

``config`` validates every env argument and builds the spaces, ``observations`` is the
observation layout, ``scenarios`` draws start poses and arrival times, ``formations``
places the slots, and ``formation_task`` is :class:`FormationTask`, the batched episode
(actions, rewards, observations, infos, episode ends) on top of :mod:`dubins_env.sim`.
"""
