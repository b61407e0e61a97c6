"""Gymnasium and PettingZoo environments for fleets of Dubins vehicles.

The environments are built on :mod:`planners`; this package also holds the ``dubins-env``
command line (:mod:`dubins_env.cli`).
"""

__version__ = "0.1.0"
