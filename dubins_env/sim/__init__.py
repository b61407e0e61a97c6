"""The simulation: ``E`` environments x ``N`` vehicles as arrays, flown exactly.

``fleet`` holds the poses and integrates them (the arc step of :mod:`planners.kinematics`),
``neighbours`` finds each vehicle's nearest others, ``collisions`` decides contacts between
vehicles and with obstacles, ``grid`` bins positions into cells for both searches. Nothing
here knows about rewards, observations or any RL library.
"""
