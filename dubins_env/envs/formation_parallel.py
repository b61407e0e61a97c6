"""PettingZoo parallel environment: a fleet of Dubins vehicles flies to formation slots and
must arrive simultaneously. Import it through :mod:`dubins_env.formation_v0`.

## Description

``n_agents`` constant-speed vehicles with bounded curvature (agents ``vehicle_0``,
``vehicle_1``, ...) start apart and must all be on their formation slots, with the slot
heading, at one arrival time ``T``. By default ``T`` is the *minimum common feasible time*:
the earliest ``T`` at which every vehicle ``i`` has a curvature-bounded path of length
``v_i * T`` to its slot (computed exactly by :func:`planners.feasible_lengths`; the sets can
have gaps, so this is not simply the largest shortest-path time). The episode ends exactly
at ``T``.

## Action space

| action_type | space | meaning |
| --- | --- | --- |
| ``"continuous"`` (default) | ``Box(-1, 1, (1,), float32)`` | turn command ``u``: curvature ``u / r_i`` (``+1`` full left, ``-1`` full right); out-of-range values are clipped, NaN/inf raise ``ValueError`` |
| ``"discrete"`` | ``Discrete(3)`` | ``0`` full right, ``1`` straight, ``2`` full left (the Dubins extremals) |

## Observation space

``Box(-inf, inf, (7 + 4k [+ 3] [+ 2k],), float32)`` per agent, ``k = min(n_neighbours, n_agents - 1)``:

{observation_table}

## Rewards

| reward | per step | at the end of the episode |
| --- | --- | --- |
| ``"sparse"`` (default) | 0 | ``-(e_i / r_i + w h_i)``, ``e_i`` the vehicle's distance to its slot, ``h_i`` its heading error in ``[0, pi]`` radians, ``w`` = ``heading_weight`` (default 1) |
| ``"shaped"`` | ``gamma * Phi(s') - Phi(s)`` with ``Phi = -dist(v_i (T - t), F_i) / r_i`` | the same ``-(e_i / r_i + w h_i)``; ``Phi`` of the terminal state is 0 |

With ``collision_penalty`` ``c > 0`` every vehicle also gets ``-c`` in the step where a
contact it is in begins (with another vehicle or an obstacle); the default 0 leaves the
rewards as above.

``F_i`` is the feasible set of lengths from the vehicle's current pose to its slot and
``dist`` the distance of the remaining flight length to it: 0 while the vehicle can still
arrive exactly on time, positive when it is too close (shorter than ``lm``) or in a gap.
Shaping is potential-based (Ng et al. 1999), so it does not change optimal policies;
``shaping_gamma`` (default 1) should equal the learner's discount.

## Starting state

``scenario="random"``: positions uniform in ``start_region`` (default ``(-5, 5, -5, 5)``, larger for a large fleet),
at least ``min_separation`` apart, headings uniform in ``[0, 2 pi)``; ``"paper-A"``,
``"paper-B"``, ``"paper-C"``: exactly the paper's Tables 1-3 (6 vehicles, formation
``"triangle"``).

## Episode end

All agents terminate in the step that reaches ``T`` (that step is shortened so the poses
are evaluated at ``T`` exactly), or, with ``on_collision="terminate"``, in the step in which
a collision begins. With ``max_cycles``, all agents are truncated after that many steps.
Finished agents are removed from ``agents`` in the step where they finish.

## Info

Every agent's info has the same keys, types and shapes at every step, from ``reset`` on,
and every value is finite (PettingZoo's seed tests, TorchRL and Tianshou rely on it).
Python scalars per episode, float64/bool arrays of shape ``(N,)`` per vehicle:

| key | type | meaning |
| --- | --- | --- |
| ``time``, ``time_to_go`` | float | ``t`` and ``T - t`` |
| ``collisions`` | int | contacts that began so far |
| ``episode_end`` | bool | True in the step that ends the episode (terminated or truncated): the results below are then the scores |
| ``arrival_time``, ``min_common_time`` | float | this episode's ``T`` and the minimum common feasible time |
| ``formation_error`` | float | RMS over vehicles of the distance to the slot at the end; -1.0 before |
| ``heading_rmse`` | float | RMS of the heading errors (radians) at the end; -1.0 before |
| ``shape_error`` | float | RMS position error after removing the mean translation, at the end; -1.0 before |
| ``success`` | bool | every vehicle within ``pos_tol`` and ``heading_tol`` at the end; False before |
| ``position_errors``, ``heading_errors`` | (N,) float | each vehicle's errors at the end; -1.0 before |
| ``position_error`` | float | this agent's entry of ``position_errors`` |
| ``arrived`` | (N,) bool | whether each vehicle has been within tolerance of its slot at a step end so far |
| ``arrival_times`` | (N,) float | the first such time; -1.0 where ``arrived`` is False |
| ``all_arrived`` | bool | every vehicle has arrived |
| ``arrival_spread`` | float | max - min of ``arrival_times`` once ``all_arrived``; -1.0 before |

-1.0 is an error or a time no episode can have: it stands for "not defined (yet)" and is
always paired with a flag (``episode_end``, ``arrived``, ``all_arrived``).

## State

``state()`` (``state_space``: ``Box((10 N + 1,), float32)``) is the global view for
centralised critics (MAPPO, QMIX): for each vehicle in index order its world-frame ``x,
y``, ``sin, cos`` of its heading, its slot's ``x, y, sin, cos``, its speed and its radius;
then the time to go ``T - t``. Sines and cosines lie in ``[-1, 1]``, speeds, radii and the
time to go are ``>= 0``. ``env(...)`` (AEC) has the same ``state()`` and ``state_space``.

## Arguments

{argument_table}

The unwrapped env exposes read-only arrays for baselines and tests: ``poses`` (N, 3),
``slots`` (N, 3), ``speeds``, ``radii``, and ``dt``, ``time``, ``arrival_time``;
``separated_plan`` (the :class:`planners.Schedule` of ``arrival_time="separated"``, else
None); and
``np_random``, the generator of the random starts (seeded by ``reset(seed=...)``; SuperSuit's
``frame_skip_v0`` draws from it).
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec_wrapper

from .. import checks
from ..task.arguments import MEANINGS, argument_table, with_arguments
from ..task.config import TaskConfig
from ..task.observations import observation_table
from .adapter import RENDER_MODES, SingleEnvAdapter

__doc__ = (__doc__ or "").replace("{observation_table}", observation_table())


class FormationParallelEnv(SingleEnvAdapter, ParallelEnv):
    """The ``formation_v0`` parallel environment (see the module docstring)."""

    metadata = {
        "render_modes": RENDER_MODES,
        "name": "formation_v0",
        "render_fps": SingleEnvAdapter.render_fps,
        "is_parallelizable": True,
    }

    def __init__(self, render_mode: Optional[str] = None, **kwargs: Any):
        self._setup(render_mode, TaskConfig.from_kwargs("formation_v0", ("render_mode",), **kwargs))
        self.possible_agents = [f"vehicle_{i}" for i in range(self.config.n_agents)]
        self.agents: list = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._agent_set = frozenset(self.possible_agents)
        self._env0 = np.array([0])
        self._np_random, self._np_random_seed = seeding.np_random(None)
        # spaces are made once, one object per agent
        self._observation_spaces = {a: self.config.observation_space() for a in self.possible_agents}
        self._action_spaces = {a: self.config.action_space() for a in self.possible_agents}
        self.state_space = self.config.state_space()

    @property
    def np_random(self) -> np.random.Generator:
        """The generator that draws random starts (seeded by ``reset(seed=...)``)."""
        return self._np_random

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        self._np_random, self._np_random_seed = value, -1

    @property
    def np_random_seed(self) -> int:
        """The seed of the last ``reset(seed=...)`` (-1 if the generator was set directly)."""
        return self._np_random_seed

    def state(self) -> np.ndarray:
        """The global state (``state_space``; layout in the module docstring), a new array."""
        return self.task.state()[0]

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self._action_spaces[agent]

    def reset(
        self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, np.ndarray], Dict[str, Dict[str, Any]]]:
        seed = checks.seed(seed)

        def begin():
            if seed is not None:
                self._np_random, self._np_random_seed = seeding.np_random(seed)
            self._begin(self._np_random, options)

        self._atomically(begin)
        self.agents = list(self.possible_agents)
        obs = self.task.observe()[0]
        return dict(zip(self.agents, obs)), self._infos(self.agents)

    def _infos(self, agents) -> Dict[str, Dict[str, Any]]:
        info = self.task.info(0)
        infos = {}
        for agent, error in zip(agents, info["position_errors"].tolist()):  # a copy per agent, its own error
            own = info.copy()
            own["position_error"] = error
            infos[agent] = own
        return infos

    def _action_array(self, actions: Dict[str, Any]) -> np.ndarray:
        # one float per vehicle; FormationTask.commands checks ranges and integrality.
        # While an episode runs every vehicle is live (they all finish in the same step).
        agents = self.agents
        if not isinstance(actions, dict):
            raise ValueError(f"actions must be a dict from agent name to action; got {type(actions).__name__}")
        if actions.keys() != self._agent_set:
            missing = [a for a in agents if a not in actions]
            extra = [a for a in actions if a not in self._agent_set]
            raise ValueError(f"actions must have one entry per live agent; missing {missing}, unknown {extra}")
        given = [actions[a] for a in agents]
        try:  # the common case in one call: one number (or a (1,) array) per agent
            values = checks.numbers(given, "actions")  # (bools among numbers are refused too)
        except ValueError:
            values = None
        if values is None or values.size != len(agents):
            # one at a time: name the agent whose action is wrong (or take numbers of mixed shapes)
            values = np.concatenate([self._one_number(a, actions[a]).reshape(-1) for a in agents])
        return values.astype(float).reshape(1, -1)

    def _one_number(self, agent: str, action: Any) -> np.ndarray:
        arr = checks.numbers(action, f"action of {agent}")
        if arr.size != 1:
            raise ValueError(f"action of {agent} must be one number; got {action!r}")
        return arr.reshape(1, 1)

    def check_action(self, agent: str, action: Any) -> None:
        """Refuse ``action`` of ``agent`` (a ``ValueError`` naming the agent) as :meth:`step`
        would: the AEC env checks each action at its agent's turn."""
        try:
            self.task.commands(self._one_number(agent, action))
        except ValueError as err:
            message = str(err)
            raise ValueError(message if message.startswith("action of") else f"action of {agent}: {message}") from None

    def step(
        self, actions: Dict[str, Any]
    ) -> Tuple[Dict[str, np.ndarray], Dict[str, float], Dict[str, bool], Dict[str, bool], Dict[str, Dict[str, Any]]]:
        if not self.agents:
            raise ValueError("step() called on a finished episode; call reset() first")
        raw = self._action_array(actions)
        try:
            commands = self.task.commands(raw)
        except ValueError:
            for agent in self.agents:  # name the agent whose action is refused
                self.check_action(agent, actions[agent])
            raise
        rewards, terminated, truncated = self.task.step(raw, envs=self._env0, commands=commands)
        term, trunc = bool(terminated[0]), bool(truncated[0])
        obs = self.task.observe()[0]
        agents = self.agents
        result = (
            dict(zip(agents, obs)),
            dict(zip(agents, rewards[0].tolist())),
            dict.fromkeys(agents, term),
            dict.fromkeys(agents, trunc),
            self._infos(agents),
        )
        if term or trunc:
            self.agents = []
        self._after_step()
        return result

    def set_planned_paths(self, paths: Dict[Any, Any]) -> None:
        """Show planned paths (agent name or vehicle index -> ``planners.Path``) in renders;
        an unknown agent or a value that is not a path is refused (``ValueError``)."""
        if not isinstance(paths, dict):
            raise ValueError(f"paths must be a dict from agent name to planners.Path; got {type(paths).__name__}")
        unknown = [a for a in paths if isinstance(a, str) and a not in self._index]
        if unknown:
            raise ValueError(f"set_planned_paths got unknown agents {unknown}; the agents are {self.possible_agents}")
        super().set_planned_paths({self._index[a] if isinstance(a, str) else a: p for a, p in paths.items()})


ARGUMENTS = argument_table(FormationParallelEnv.__init__, own={"render_mode": MEANINGS["render_mode"]})
__doc__ = __doc__.replace("{argument_table}", ARGUMENTS)
ARGUMENTS_SECTION = with_arguments("", ARGUMENTS)  # what help(formation_v0.env) shows after its line
FormationParallelEnv.__doc__ = __doc__  # help() on an env shows its tables


class raw_env(parallel_to_aec_wrapper):
    """The unwrapped AEC environment (PettingZoo's convention for ``raw_env``): the parallel
    environment seen one agent at a time. ``formation_v0.env(**kw)`` is this class wrapped
    in PettingZoo's ``OrderEnforcingWrapper``."""

    def __init__(self, render_mode: Optional[str] = None, **kwargs: Any):
        super().__init__(FormationParallelEnv(render_mode=render_mode, **kwargs))

    def step(self, action: Any) -> None:
        """PettingZoo's AEC step, with ``action`` checked at its own agent's turn: a refused
        action (``ValueError`` naming the agent) is not taken, and that agent may act again."""
        agent = self.agent_selection
        if not (self.terminations.get(agent) or self.truncations.get(agent)):
            self.env.check_action(agent, action)
        super().step(action)


raw_env.__doc__ = (raw_env.__doc__ or "") + "\n" + (__doc__ or "")
