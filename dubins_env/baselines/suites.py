"""The named scenario suites of the benchmark protocol and its difficulty ladder.

A suite is a set of ``formation_v0`` arguments (``SUITES``); every suite is flown with the
protocol's ``COMMON`` arguments (``dt = 0.1``, two neighbours seen, so one policy sees the
same observation layout for any fleet). A level (``LEVELS``) is a suite, the arrival time
it is flown at and the success tolerance it is scored at, so that a paper can cite
"medium" and mean one number.
"""

from __future__ import annotations

from typing import Any, Dict, NamedTuple

COMMON: Dict[str, Any] = dict(dt=0.1, n_neighbours=2)
SUITES: Dict[str, Dict[str, Any]] = {
    "paper-A": dict(scenario="paper-A"),
    "paper-B": dict(scenario="paper-B"),
    "paper-C": dict(scenario="paper-C"),
    "random-3": dict(scenario="random", n_agents=3, formation="wedge"),
    "random-6": dict(scenario="random", n_agents=6, formation="triangle"),
    "random-12": dict(scenario="random", n_agents=12, formation="wedge"),
}


class Level(NamedTuple):
    """A rung of the difficulty ladder: ``suite`` flown at ``arrival_time`` with ``extra``
    arguments, scored by the success rate at ``tolerance`` (turning radii and radians)."""

    suite: str
    tolerance: float
    arrival_time: str = "separated"
    extra: Dict[str, Any] = {}

    def env_kwargs(self) -> Dict[str, Any]:
        """The ``formation_v0`` arguments of this level (without the policy's own, such as features)."""
        return {**COMMON, **SUITES[self.suite], "arrival_time": self.arrival_time, **self.extra}


# The levels are flown at the separated arrival time, whose plans keep the vehicles apart (flown
# in steps of 0.1 the oracle still touches on random-12: 0.65 contacts an episode). The hard
# level has no obstacles: the oracle does not plan around them (on random-12 with two squares
# beside the formation it met every slot but touched them 2.7 times an episode), so a level
# with them would have no expert that solves it safely.
LEVELS: Dict[str, Level] = {
    "easy": Level("random-3", 0.5),
    "medium": Level("random-6", 0.25),
    "hard": Level("random-12", 0.1),
}


def suite_kwargs(name: str) -> Dict[str, Any]:
    """``formation_v0`` arguments of suite ``name`` with the protocol's ``COMMON`` ones."""
    if name not in SUITES:
        raise ValueError(f"suite must be one of {sorted(SUITES)}; got {name!r}")
    return {**COMMON, **SUITES[name]}
