"""Baseline policies for ``formation_v0``, behind one small interface.

A policy is any object with

- ``reset(env)``: called once per episode right after ``env.reset``; ``env`` is the
  parallel env, whose read-only ``poses``, ``slots``, ``speeds``, ``radii``, ``dt``,
  ``time`` and ``arrival_time`` a planner may use;
- ``act(env, observations) -> {agent: action}``: one action per live agent.

The three baselines also drive a :class:`~dubins_env.envs.formation_vector.FormationVectorEnv`:
``reset(envs)`` once after ``envs.reset``, then ``act(envs, observations)`` returns a
``(num_envs, N)`` action array; envs that autoreset are re-planned by the policy itself.

:class:`OraclePolicy` flies the analytically elongated paths of :mod:`planners`;
:class:`ShortestPolicy` flies shortest paths and arrives early; :class:`RandomPolicy`
samples the action spaces. A learned policy only needs ``act`` (``reset`` may do nothing).
"""

from __future__ import annotations

import weakref
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from planners import (
    InfeasibleLengthError,
    Path,
    batch_elongation,
    elongate,
    schedule_at,
    shortest_path,
)
from planners.elongation import elongations
from planners.pose import MAX_COORD, is_real
from planners.separation import flights, pair_minima

from .. import checks
from ..task.scenarios import SEPARATION_MARGIN, planned_separation
from .control import shoot, turn_command


class Policy:
    """The interface (see the module docstring). Subclasses override :meth:`act`."""

    name = "policy"

    def reset(self, env: Any) -> None:  # noqa: B027 - optional hook
        """Called once per episode after ``env.reset``."""

    def act(self, env: Any, observations: Dict[str, Any]) -> Dict[str, Any]:
        raise NotImplementedError


class EnvView:
    """Env ``e`` of a :class:`~dubins_env.envs.formation_vector.FormationVectorEnv`, seen through the
    read-only attributes the baselines read from a parallel env (``poses``, ``slots``,
    ``speeds``, ``radii``, ``dt``, ``time``, ``arrival_time``, ``remaining_durations()``);
    its agents are the vehicle indices."""

    def __init__(self, envs: Any, e: int) -> None:
        self._task, self._fleet, self.e, self.config = envs.task, envs.task.fleet, int(e), envs.config
        self.possible_agents = self.agents = list(range(envs.config.n_agents))

    @property
    def poses(self) -> np.ndarray:
        return self._fleet.poses[self.e]

    @property
    def slots(self) -> np.ndarray:
        return self._fleet.slots[self.e]

    @property
    def speeds(self) -> np.ndarray:
        return self._fleet.speeds[self.e]

    @property
    def radii(self) -> np.ndarray:
        return self._fleet.radii[self.e]

    @property
    def dt(self) -> float:
        return self._fleet.dt

    @property
    def time(self) -> float:
        return float(self._fleet.time[self.e])

    @property
    def arrival_time(self) -> float:
        return float(self._fleet.arrival_time[self.e])

    @property
    def steps(self) -> int:
        return int(self._fleet.steps[self.e])

    @property
    def separated_plan(self) -> Any:
        return self._task.plans[self.e]

    def remaining_durations(self) -> np.ndarray:
        return self._fleet.remaining_durations(self.e)


def _is_vector(env) -> bool:
    from ..envs.formation_vector import FormationVectorEnv

    return isinstance(env, FormationVectorEnv)


class _PerEnv(Policy):
    """A baseline that drives a :class:`~dubins_env.envs.formation_vector.FormationVectorEnv` too:
    ``reset(envs)`` and ``act(envs, observations)`` then work on every env, ``act``
    returning a ``(num_envs, N)`` action array. An env that autoresets (its step count went
    back) is reset in the policy at the next ``act``."""

    def reset(self, env: Any) -> None:
        self._env = weakref.ref(env)  # act() must be asked of this env
        if not _is_vector(env):
            self._reset_one(env)
            return
        self._views = [EnvView(env, e) for e in range(env.num_envs)]
        self._reset_many(self._views)
        self._seen = np.array([view.steps for view in self._views])

    def act(self, env: Any, observations: Any) -> Any:  # a dict per agent, or an array (num_envs, N)
        reset_on = getattr(self, "_env", None)
        if reset_on is None or reset_on() is not env:
            raise ValueError(
                f"{type(self).__name__} plans for the env it was reset on: call reset(env) with this env "
                "before act(env, observations)"
            )
        if not _is_vector(env):
            return {
                agent: np.array([self._act_one(env, env.possible_agents.index(agent))], dtype=np.float32)
                for agent in env.agents
            }
        steps = np.array([view.steps for view in self._views])
        for e in np.flatnonzero(steps < self._seen):  # a new episode began in env e
            self._reset_env(self._views[e])
        self._seen = steps
        n = env.config.n_agents
        return np.array([[self._act_one(view, i) for i in range(n)] for view in self._views], dtype=np.float32)

    def _reset_many(self, views) -> None:
        for view in views:
            self._reset_env(view)

    def _reset_one(self, env) -> None:
        self._reset_env(env)

    def _reset_env(self, env) -> None:  # noqa: B027 - optional hook
        pass

    def _act_one(self, env, i: int) -> float:
        raise NotImplementedError


def _require_continuous(env, who: str) -> None:
    if env.config.action_type != "continuous":
        raise ValueError(f"the {who} policy gives turn commands; use action_type='continuous'")


def _step_length(env, i: int) -> float:
    return float(env.speeds[i]) * min(env.dt, env.arrival_time - env.time)


def nearest_feasible(
    planner: Callable[..., Any], pose: Sequence[float], slot: Sequence[float], budget: float, r: float
) -> Tuple[Any, bool]:
    """``planner(pose, slot, budget, r)`` (:func:`planners.elongate` or
    :func:`planners.elongation.elongations`), or, when ``budget`` is outside the feasible set,
    the same at the nearest feasible length (the error names the ones below and above it);
    and whether it had to fall back so."""
    try:
        return planner(pose, slot, budget, r), False
    except InfeasibleLengthError as err:
        below, above = err.below, err.above
        if above is not None and (below is None or above - budget < budget - below):
            return planner(pose, slot, above, r), True
        return planner(pose, slot, below, r), True


MIN_STEPS = 3  # the oracle steers three residuals (x, y, heading) with one command a step


class OraclePolicy(_PerEnv):
    """Flies the analytically elongated paths, as exactly as constant commands per step allow.

    At reset every vehicle gets a path of exactly ``v_i T`` to its slot (:func:`planners.elongate`).
    A path's switches fall inside steps, so its per-step commands (:func:`turn_command`)
    miss the slot by ``O(ds^2)`` per switch; the commands of the whole remaining flight are
    therefore corrected jointly (:func:`shoot`) to end on the slot at ``T``. Each step the
    vehicle takes the first command and keeps the rest for the next step (closed loop: the
    correction is re-solved from the current pose). If the miss grows, the path is
    re-elongated from the current pose with the remaining time (``replans`` counts those),
    falling back to the nearest feasible length when drift has put that length outside the
    feasible set (``fallbacks``); a deconflicting oracle takes, among the paths of that
    length, the one farthest from the rest of the others' paths. ``plans`` holds the paths
    planned at reset (``env.set_planned_paths(plans)`` draws them).

    **Deconfliction.** With collisions on (``collision_radius > 0``) and ``deconflict=True``
    (the default) the paths are chosen together, kept ``separation = 2 * collision_radius +
    margin`` apart (``margin`` defaults to ``SEPARATION_MARGIN = 0.05``) by
    :func:`planners.schedule_at` at the env's ``T``; where no choice at that ``T`` keeps
    every pair apart it flies the one that keeps them farthest apart (``min_separation``
    holds the closest approach planned, one per env on a vector env). With
    ``arrival_time="separated"`` the env's own separated plan is flown.
    ``deconflict=False`` plans every vehicle alone, as the paper does.

    On a :class:`~dubins_env.envs.formation_vector.FormationVectorEnv` the per-vehicle paths of
    every env are planned in one batched call (:func:`planners.batch_elongation.elongate`), the
    deconflicted ones env by env, and ``plans`` is a list, one dict per env; each env is
    flown exactly as the single env would be.
    """

    name = "oracle"

    def __init__(self, deconflict: bool = True, margin: float = SEPARATION_MARGIN) -> None:
        if not isinstance(deconflict, (bool, np.bool_)):
            raise ValueError(f"deconflict must be True or False; got {deconflict!r}")
        if not (is_real(margin) and 0.0 <= float(margin) <= MAX_COORD):
            raise ValueError(f"margin must be a distance in [0, {MAX_COORD:.0e}]; got {margin!r}")
        self.deconflict, self.margin = bool(deconflict), float(margin)
        self.fallbacks = 0
        self.replans = 0
        self.plans: Any = {}  # vehicle index -> the path planned at reset (a list of those for a vector env)
        self.min_separation: Any = None  # the planned closest approach (a list for a vector env), when deconflicted

    def separation(self, env: Any) -> float:
        """The distance this oracle keeps between the vehicles of ``env`` (0: none)."""
        if not self.deconflict or len(env.possible_agents) < 2:
            return 0.0
        return planned_separation(env.config.collision_radius, self.margin)

    def _plan_fleet(self, env):
        """Every vehicle's path at reset, deconflicted if asked; and the planned closest approach."""
        n = len(env.possible_agents)
        separation = self.separation(env)
        if separation == 0.0:
            return {i: self.plan(env, i) for i in range(n)}, None
        plan = getattr(env, "separated_plan", None)
        if plan is None or plan.arrival_time != env.arrival_time or plan.separation != separation:
            try:
                plan = schedule_at(env.poses, env.slots, env.arrival_time, env.speeds, env.radii, separation)
            except InfeasibleLengthError:  # a T some vehicle cannot make: every vehicle alone, nearest lengths
                return {i: self.plan(env, i) for i in range(n)}, None
        return dict(enumerate(plan.paths)), plan.min_separation

    def plan(self, env: Any, i: int) -> Path:
        """A path from vehicle ``i``'s pose to its slot of (the nearest feasible to) the remaining length."""
        return self._remaining(env, i, elongate)

    def _remaining(self, env, i: int, planner):
        """``planner(pose, slot, length, radius)`` for vehicle ``i`` with the remaining
        length, or, when drift has put that outside the feasible set, the nearest feasible
        one (counted in ``fallbacks``)."""
        budget = float(env.speeds[i]) * (env.arrival_time - env.time)
        plan, fell_back = nearest_feasible(planner, env.poses[i], env.slots[i], budget, float(env.radii[i]))
        self.fallbacks += fell_back
        return plan

    def _commands(self, env, i: int, durations: np.ndarray, path: Path) -> tuple:
        v, r = float(env.speeds[i]), float(env.radii[i])
        ends = np.concatenate([[0.0], np.cumsum(v * durations)])
        ends = np.minimum(ends, path.length)
        guess = np.array([turn_command(path.tail(a), b - a) for a, b in zip(ends[:-1], ends[1:])])
        return shoot(env.poses[i], env.slots[i], v, r, durations, guess)

    def _check(self, env) -> np.ndarray:
        _require_continuous(env, "oracle")
        durations = env.remaining_durations()  # the env's own step schedule
        if len(durations) < MIN_STEPS:
            raise ValueError(
                f"dt = {env.dt} is too coarse for the oracle: this episode (T = {env.arrival_time:.6g}) has "
                f"{len(durations)} step(s), and one turn command a step needs at least {MIN_STEPS} to "
                f"steer x, y and heading onto the slot; use dt <= {env.arrival_time / MIN_STEPS:.6g}"
            )
        return durations

    def _start(self, env, plans: Dict[int, Path]) -> dict:
        """Per vehicle: its commands, their miss, and the path it flies with the time it began it."""
        durations = env.remaining_durations()
        return {i: (*self._commands(env, i, durations, p), p, env.time) for i, p in plans.items()}

    def _replan(self, env, i: int, state: dict) -> Path:
        """A new path for vehicle ``i`` from where it is, with the time left: when the oracle
        deconflicts, the one of :func:`~planners.elongation.elongations` that keeps farthest
        from the rest of the paths the others fly (not a path planned alone)."""
        if self.separation(env) == 0.0:
            return self.plan(env, i)
        t, T, v = env.time, env.arrival_time, float(env.speeds[i])
        options = self._remaining(env, i, elongations)
        others = [j for j in state if j != i]
        if len(options) == 1 or not others:
            return options[0]
        tails = [state[j][2].tail(min(float(env.speeds[j]) * (t - state[j][3]), state[j][2].length)) for j in others]
        speeds = [v] * len(options) + [float(env.speeds[j]) for j in others]
        pairs = [(a, len(options) + b) for a in range(len(options)) for b in range(len(others))]
        distance, _ = pair_minima(flights(options + tails, speeds), pairs, T - t)
        return options[int(np.argmax(distance.reshape(len(options), len(others)).min(axis=1)))]

    def _reset_one(self, env) -> None:
        self.fallbacks = self.replans = 0
        self._check(env)
        self.plans, self.min_separation = self._plan_fleet(env)
        self._state = self._start(env, self.plans)

    def _reset_many(self, views) -> None:
        self.fallbacks = self.replans = 0
        for view in views:
            self._check(view)
        if self.separation(views[0]) > 0.0:
            planned = [self._plan_fleet(view) for view in views]
            self.plans, self.min_separation = [p for p, _ in planned], [d for _, d in planned]
            self._states = [self._start(view, plans) for view, plans in zip(views, self.plans)]
            return
        n = len(views[0].possible_agents)
        starts = np.concatenate([view.poses for view in views])
        goals = np.concatenate([view.slots for view in views])
        lengths = np.concatenate([view.speeds * view.arrival_time for view in views])
        radii = np.concatenate([view.radii for view in views])
        try:
            paths = batch_elongation.elongate(starts, goals, lengths, radii)
        except InfeasibleLengthError:  # an arrival time some vehicle cannot make: plan env by env
            paths = [self.plan(view, i) for view in views for i in range(n)]
        self.plans = [{i: paths[e * n + i] for i in range(n)} for e in range(len(views))]
        self._states = [self._start(view, plans) for view, plans in zip(views, self.plans)]

    def _reset_env(self, view) -> None:
        self._check(view)
        self.plans[view.e], closest = self._plan_fleet(view)
        if isinstance(self.min_separation, list):
            self.min_separation[view.e] = closest
        self._states[view.e] = self._start(view, self.plans[view.e])

    def _act_one(self, env, i: int) -> float:
        state = self._states[env.e] if isinstance(env, EnvView) else self._state
        durations = env.remaining_durations()
        if not len(durations):  # the episode is over (a vector env resets it at the next step)
            return 0.0
        v, r = float(env.speeds[i]), float(env.radii[i])
        commands, miss, path, began = state[i]
        commands = commands[1:] if len(commands) == len(durations) + 1 else np.resize(commands, len(durations))
        commands, now = shoot(env.poses[i], env.slots[i], v, r, durations, commands, iterations=3)
        if now > 10.0 * miss + 1e-9 * max(1.0, r):
            self.replans += 1
            path, began = self._replan(env, i, state), env.time
            commands, now = self._commands(env, i, durations, path)
        state[i] = (commands, now, path, began)
        return float(commands[0])


class ShortestPolicy(_PerEnv):
    """Flies the shortest Dubins path to the slot (re-planned every step), then holds a
    left circle of minimum radius: it arrives early, the way a planner that ignores the
    timing would."""

    name = "shortest"

    def _reset_one(self, env) -> None:
        _require_continuous(env, "shortest")
        self.arrived = np.zeros(len(env.possible_agents), dtype=bool)

    def _reset_many(self, views) -> None:
        _require_continuous(views[0], "shortest")
        self._arrived = np.zeros((len(views), len(views[0].possible_agents)), dtype=bool)

    def _reset_env(self, view) -> None:
        self._arrived[view.e] = False

    def _act_one(self, env, i: int) -> float:
        arrived = self._arrived[env.e] if isinstance(env, EnvView) else self.arrived
        if arrived[i]:
            return 1.0
        ds = _step_length(env, i)
        path = shortest_path(env.poses[i], env.slots[i], float(env.radii[i]))
        arrived[i] = path.length <= ds
        return turn_command(path, ds) if path.length > 0 else 1.0


class RandomPolicy(Policy):
    """Uniformly random actions from each agent's action space (seeded); on a vector env,
    from its batched action space."""

    name = "random"

    def __init__(self, seed: Optional[int] = None) -> None:
        self.seed = checks.seed(seed)
        self._episode = 0

    def reset(self, env: Any) -> None:
        if _is_vector(env):
            env.action_space.seed(None if self.seed is None else self.seed + 1000 * self._episode)
        else:
            for k, agent in enumerate(env.possible_agents):
                env.action_space(agent).seed(None if self.seed is None else self.seed + 1000 * self._episode + k)
        self._episode += 1

    def act(self, env: Any, observations: Dict[str, Any]) -> Dict[str, Any]:
        if _is_vector(env):
            return env.action_space.sample()
        return {agent: env.action_space(agent).sample() for agent in env.agents}


POLICIES = {"oracle": OraclePolicy, "shortest": ShortestPolicy, "random": RandomPolicy}


def make_policy(name: str, seed: Optional[int] = None) -> Policy:
    """A baseline by name: ``"oracle"``, ``"shortest"`` or ``"random"``."""
    if name not in POLICIES:
        raise ValueError(f"policy must be one of {sorted(POLICIES)}; got {name!r}")
    seed = checks.seed(seed)  # refused at the call, whichever policy it is for
    return RandomPolicy(seed) if name == "random" else POLICIES[name]()


__all__ = [
    "Policy",
    "EnvView",
    "OraclePolicy",
    "ShortestPolicy",
    "RandomPolicy",
    "make_policy",
    "turn_command",
    "shoot",
]
