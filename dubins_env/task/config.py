"""``TaskConfig``: every argument of the environments, validated, and the spaces they imply."""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field, fields
from typing import Any, Optional, Sequence, Union

import numpy as np
from gymnasium import spaces

from planners.pose import per_vehicle

from .. import checks
from ..checks import MAX_MAGNITUDE  # noqa: F401  (re-exported: the scale every argument keeps to)
from ..sim.collisions import check_obstacles
from ..sim.fleet import NOT_YET
from .formations import formation_slots
from .observations import ObservationLayout
from .scenarios import SCENARIOS, check_arrival_time, default_start_region

ACTION_TYPES = ("continuous", "discrete")
REWARDS = ("sparse", "shaped")
ON_COLLISION = ("count", "terminate")
ASSIGNMENTS = ("fixed", "optimal")
# episode results, defined at the end of an episode; before it (``episode_end`` False) they hold these
# placeholders, -1.0 being no error or time any episode can have
RESULTS = {
    "formation_error": NOT_YET,
    "heading_rmse": NOT_YET,
    "shape_error": NOT_YET,
    "success": False,
    "position_errors": NOT_YET,
    "heading_errors": NOT_YET,
}
PER_VEHICLE = ("position_errors", "heading_errors")
MAX_AGENTS = 10_000  # vehicles in one env
MAX_VEHICLES = 10_000_000  # vehicles in one core (num_envs * n_agents): about 1.1 kB of state each
STATE_PER_VEHICLE = 10  # x, y, sin, cos of the pose; x, y, sin, cos of the slot; speed; radius


class UnknownArgumentError(ValueError, TypeError):
    """An argument that no front end takes. A ValueError, as every bad argument here; also the
    TypeError Python raises for it, with its words ("got an unexpected keyword argument"),
    which libraries that probe for optional arguments (TorchRL's ``GymEnv`` with
    ``frameskip``) catch."""


@dataclass
class TaskConfig:
    """Every constructor argument of the environments, validated (see the env docstrings).

    ``speed`` and ``radius`` are the arguments as given (a number, or one per vehicle);
    ``speeds`` and ``radii`` (derived, arrays of shape (N,)) are what every vehicle gets.
    ``slots`` (N, 3) are the formation's, from ``formation``.
    """

    n_agents: int = 6
    formation: Any = "triangle"
    scenario: str = "random"
    dt: float = 0.05
    speed: Any = 1.0
    radius: Any = 1.0
    arrival_time: Union[str, float] = "min"
    arrival_slack: float = 0.0
    max_cycles: Optional[int] = None
    action_type: str = "continuous"
    reward: str = "sparse"
    shaping_gamma: float = 1.0
    heading_weight: float = 1.0
    n_neighbours: int = 3
    feasibility_features: bool = False
    neighbour_intent: bool = False
    pos_tol: float = 0.1
    heading_tol: float = 0.1
    collision_radius: float = 0.25
    collision_penalty: float = 0.0
    obstacles: Sequence = ()
    on_collision: str = "count"
    start_region: Optional[Sequence[float]] = None  # None: default_start_region(n_agents, min_separation)
    min_separation: float = 1.0
    formation_spacing: float = 2.0
    formation_heading: float = 0.0
    assignment: str = "fixed"
    speeds: np.ndarray = field(init=False, repr=False)
    radii: np.ndarray = field(init=False, repr=False)
    slots: np.ndarray = field(init=False, repr=False)

    @classmethod
    def from_kwargs(cls, who: str, own: Sequence[str] = (), **kwargs: Any) -> "TaskConfig":
        """``TaskConfig(**kwargs)`` for the front end ``who``, whose own arguments are ``own``:
        an unknown name raises :class:`UnknownArgumentError`, which names it and the closest
        valid names (not Python's TypeError about ``TaskConfig.__init__``)."""
        valid = sorted({f.name for f in fields(cls) if f.init} | set(own))
        unknown = [k for k in kwargs if k not in valid]
        if unknown:
            name = unknown[0]
            close = difflib.get_close_matches(name, valid, n=2, cutoff=0.6)
            hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
            raise UnknownArgumentError(
                f"{who} got an unexpected keyword argument {name!r}{hint}; its arguments are {', '.join(valid)}"
            )
        return cls(**kwargs)

    def __post_init__(self) -> None:
        self.n_agents = checks.count(self.n_agents, "n_agents", 1, MAX_AGENTS)
        self.dt = checks.positive(self.dt, "dt")
        self.speeds = checks.scaled(per_vehicle(self.speed, self.n_agents, "speed"), "speed")
        self.radii = checks.scaled(per_vehicle(self.radius, self.n_agents, "radius"), "radius")
        checks.choice(self.scenario, SCENARIOS, "scenario")
        if self.scenario != "random" and self.n_agents != 6:
            raise ValueError(f"scenario {self.scenario!r} has the paper's 6 vehicles; n_agents is {self.n_agents}")
        self.formation_spacing = checks.positive(self.formation_spacing, "formation_spacing")
        self.formation_heading = checks.finite(self.formation_heading, "formation_heading")
        self.slots = formation_slots(self.formation, self.n_agents, self.formation_spacing, self.formation_heading)
        self.arrival_time = check_arrival_time(self.arrival_time)
        self.arrival_slack = checks.positive(self.arrival_slack, "arrival_slack", allow_zero=True)
        if self.max_cycles is not None:
            self.max_cycles = checks.count(self.max_cycles, "max_cycles (None or a count)", 1)
        checks.choice(self.action_type, ACTION_TYPES, "action_type")
        checks.choice(self.reward, REWARDS, "reward")
        self.shaping_gamma = checks.positive(self.shaping_gamma, "shaping_gamma")
        self.heading_weight = checks.positive(self.heading_weight, "heading_weight", allow_zero=True)
        self.n_neighbours = checks.count(self.n_neighbours, "n_neighbours", 0)
        self.feasibility_features = checks.flag(self.feasibility_features, "feasibility_features")
        self.neighbour_intent = checks.flag(self.neighbour_intent, "neighbour_intent")
        self.pos_tol = checks.positive(self.pos_tol, "pos_tol")
        self.heading_tol = checks.positive(self.heading_tol, "heading_tol")
        self.collision_radius = checks.positive(self.collision_radius, "collision_radius", allow_zero=True)
        self.collision_penalty = checks.positive(self.collision_penalty, "collision_penalty", allow_zero=True)
        self.obstacles = check_obstacles(self.obstacles)
        checks.choice(self.on_collision, ON_COLLISION, "on_collision")
        self.min_separation = checks.positive(self.min_separation, "min_separation", allow_zero=True)
        if self.start_region is None:  # (-5, 5, -5, 5), grown to hold a large fleet
            self.start_region = default_start_region(self.n_agents, self.min_separation)
        self.start_region = checks.region(self.start_region)
        checks.choice(self.assignment, ASSIGNMENTS, "assignment")

    @property
    def k(self) -> int:
        """Neighbours in each observation: ``min(n_neighbours, n_agents - 1)``."""
        return min(int(self.n_neighbours), self.n_agents - 1)

    @property
    def layout(self) -> ObservationLayout:
        """Where each quantity sits in an observation."""
        return ObservationLayout.make(self.k, self.feasibility_features, self.neighbour_intent)

    @property
    def obs_dim(self) -> int:
        """Length ``D`` of one vehicle's observation: ``7 + 4 k`` (``+ 3`` with the features,
        ``+ 2 k`` with the neighbours' intent)."""
        return self.layout.size

    def observation_space(self) -> spaces.Box:
        """One vehicle's observation: ``Box(-inf, inf, (D,), float32)`` (layout: :attr:`layout`)."""
        return spaces.Box(-np.inf, np.inf, (self.obs_dim,), np.float32)

    def action_space(self) -> spaces.Space:
        """One vehicle's action: ``Box(-1, 1, (1,), float32)``, the turn command, or
        ``Discrete(3)`` (right, straight, left) with ``action_type="discrete"``."""
        if self.action_type == "discrete":
            return spaces.Discrete(3)
        return spaces.Box(-1.0, 1.0, (1,), np.float32)

    def fleet_observation_space(self, per_vehicle: bool = False) -> spaces.Box:
        """The whole fleet's observation: every vehicle's, vehicle 0 first, flat ``(N * D,)``
        or, with ``per_vehicle``, ``(N, D)``."""
        shape = (self.n_agents, self.obs_dim) if per_vehicle else (self.n_agents * self.obs_dim,)
        return spaces.Box(-np.inf, np.inf, shape, np.float32)

    def fleet_action_space(self) -> spaces.Space:
        """The whole fleet's action: ``Box(-1, 1, (N,), float32)``, one turn command a
        vehicle, or ``MultiDiscrete([3] * N)`` with ``action_type="discrete"``."""
        if self.action_type == "discrete":
            return spaces.MultiDiscrete([3] * self.n_agents)
        return spaces.Box(-1.0, 1.0, (self.n_agents,), np.float32)

    def state_space(self) -> spaces.Box:
        """``Box`` of the global state (see :meth:`FormationTask.state`): positions unbounded,
        sines and cosines in [-1, 1], speeds, radii and the time to go >= 0."""
        inf = np.inf
        low = np.array([-inf, -inf, -1, -1, -inf, -inf, -1, -1, 0, 0])
        high = np.array([inf, inf, 1, 1, inf, inf, 1, 1, inf, inf])
        return spaces.Box(
            np.append(np.tile(low, self.n_agents), 0.0).astype(np.float32),
            np.append(np.tile(high, self.n_agents), inf).astype(np.float32),
            dtype=np.float32,
        )

    @property
    def state_dim(self) -> int:
        """Length of the global state: ``STATE_PER_VEHICLE`` numbers per vehicle, then the time to go."""
        return STATE_PER_VEHICLE * self.n_agents + 1
