"""Baseline policies for ``formation_v0``, behind one small interface.

A policy is any object with

- ``reset(env)``: called once per episode right after ``env.reset``; ``env`` is the
  parallel env, whose read-only ``poses``, ``slots``, ``speeds``, ``radii``, ``dt``,
  ``time`` and ``arrival_time`` a planner may use;
- ``act(env, observations) -> {agent: action}``: one action per live agent.

:class:`OraclePolicy` flies the analytically elongated paths of :mod:`planners`;
:class:`ShortestPolicy` flies shortest paths and arrives early; :class:`RandomPolicy`
samples the action spaces. A learned policy only needs ``act`` (``reset`` may do nothing).
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np

from planners import InfeasibleLengthError, Path, elongate, shortest_path

from .control import shoot, turn_command


class Policy:
    """The interface (see the module docstring). Subclasses override :meth:`act`."""

    name = "policy"

    def reset(self, env) -> None:  # noqa: B027 - optional hook
        """Called once per episode after ``env.reset``."""

    def act(self, env, observations: Dict[str, Any]) -> Dict[str, Any]:
        raise NotImplementedError


def _require_continuous(env, who: str) -> None:
    if env.config.action_type != "continuous":
        raise ValueError(f"the {who} policy gives turn commands; use action_type='continuous'")


def _step_length(env, i: int) -> float:
    return float(env.speeds[i]) * min(env.dt, env.arrival_time - env.time)


MIN_STEPS = 3  # the oracle steers three residuals (x, y, heading) with one command a step


class OraclePolicy(Policy):
    """Flies the analytically elongated paths, as exactly as constant commands per step allow.

    At reset every vehicle gets a path of exactly ``v_i T`` to its slot (:func:`planners.elongate`).
    A path's switches fall inside steps, so its per-step commands (:func:`turn_command`)
    miss the slot by ``O(ds^2)`` per switch; the commands of the whole remaining flight are
    therefore corrected jointly (:func:`shoot`) to end on the slot at ``T``. Each step the
    vehicle takes the first command and keeps the rest for the next step (closed loop: the
    correction is re-solved from the current pose). If the miss grows, the path is
    re-elongated from the current pose with the remaining time, falling back to the nearest
    feasible length when drift has put that length outside the feasible set; ``fallbacks``
    counts those. ``plans`` holds the paths planned at reset (``env.set_planned_paths(plans)``
    draws them).
    """

    name = "oracle"

    def __init__(self) -> None:
        self.fallbacks = 0
        self.replans = 0
        self.plans: Dict[int, Path] = {}  # vehicle index -> the path planned at reset

    def plan(self, env, i: int) -> Path:
        """A path from vehicle ``i``'s pose to its slot of (the nearest feasible to) the remaining length."""
        pose, slot, r = env.poses[i], env.slots[i], float(env.radii[i])
        budget = float(env.speeds[i]) * (env.arrival_time - env.time)
        try:
            return elongate(pose, slot, budget, r)
        except InfeasibleLengthError as err:  # it names the nearest feasible lengths
            self.fallbacks += 1
            below, above = err.below, err.above
            nearest = above if below is None or above - budget < budget - below else below
            return elongate(pose, slot, nearest, r)

    @staticmethod
    def _durations(env) -> np.ndarray:
        return env.remaining_durations()  # the env's own step schedule

    def _commands(self, env, i: int, durations: np.ndarray, path: Path) -> tuple:
        v, r = float(env.speeds[i]), float(env.radii[i])
        ends = np.concatenate([[0.0], np.cumsum(v * durations)])
        ends = np.minimum(ends, path.length)
        guess = np.array([turn_command(path.tail(a), b - a) for a, b in zip(ends[:-1], ends[1:])])
        return shoot(env.poses[i], env.slots[i], v, r, durations, guess)

    def reset(self, env) -> None:
        _require_continuous(env, "oracle")
        self.fallbacks = self.replans = 0
        durations = self._durations(env)
        if len(durations) < MIN_STEPS:
            raise ValueError(f"dt = {env.dt} is too coarse for the oracle: this episode (T = {env.arrival_time:.6g}) has "
                             f"{len(durations)} step(s), and one turn command a step needs at least {MIN_STEPS} to "
                             f"steer x, y and heading onto the slot; use dt <= {env.arrival_time / MIN_STEPS:.6g}")
        self.plans = {i: self.plan(env, i) for i in range(len(env.possible_agents))}
        self._state = {i: self._commands(env, i, durations, p) for i, p in self.plans.items()}

    def act(self, env, observations):
        out = {}
        durations = self._durations(env)
        for agent in env.agents:
            i = env.possible_agents.index(agent)
            v, r = float(env.speeds[i]), float(env.radii[i])
            commands, miss = self._state[i]
            commands = commands[1:] if len(commands) == len(durations) + 1 else np.resize(commands, len(durations))
            commands, now = shoot(env.poses[i], env.slots[i], v, r, durations, commands, iterations=3)
            if now > 10.0 * miss + 1e-9 * max(1.0, r):
                self.replans += 1
                commands, now = self._commands(env, i, durations, self.plan(env, i))
            self._state[i] = (commands, now)
            out[agent] = np.array([commands[0]], dtype=np.float32)
        return out


class ShortestPolicy(Policy):
    """Flies the shortest Dubins path to the slot (re-planned every step), then holds a
    left circle of minimum radius: it arrives early, the way a planner that ignores the
    timing would."""

    name = "shortest"

    def reset(self, env) -> None:
        _require_continuous(env, "shortest")
        self.arrived = np.zeros(len(env.possible_agents), dtype=bool)

    def act(self, env, observations):
        out = {}
        for agent in env.agents:
            i = env.possible_agents.index(agent)
            ds = _step_length(env, i)
            if not self.arrived[i]:
                path = shortest_path(env.poses[i], env.slots[i], float(env.radii[i]))
                self.arrived[i] = path.length <= ds
                u = turn_command(path, ds) if path.length > 0 else 1.0
            else:
                u = 1.0
            out[agent] = np.array([u], dtype=np.float32)
        return out


class RandomPolicy(Policy):
    """Uniformly random actions from each agent's action space (seeded)."""

    name = "random"

    def __init__(self, seed: Optional[int] = None) -> None:
        self.seed = seed
        self._episode = 0

    def reset(self, env) -> None:
        for k, agent in enumerate(env.possible_agents):
            env.action_space(agent).seed(None if self.seed is None else self.seed + 1000 * self._episode + k)
        self._episode += 1

    def act(self, env, observations):
        return {agent: env.action_space(agent).sample() for agent in env.agents}


POLICIES = {"oracle": OraclePolicy, "shortest": ShortestPolicy, "random": RandomPolicy}


def make_policy(name: str, seed: Optional[int] = None) -> Policy:
    """A baseline by name: ``"oracle"``, ``"shortest"`` or ``"random"``."""
    if name not in POLICIES:
        raise ValueError(f"policy must be one of {sorted(POLICIES)}; got {name!r}")
    return RandomPolicy(seed) if name == "random" else POLICIES[name]()


__all__ = ["Policy", "OraclePolicy", "ShortestPolicy", "RandomPolicy", "make_policy", "turn_command"]
