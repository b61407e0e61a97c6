"""A predictive safety filter: turn commands that keep every two vehicles apart over a short
horizon, overriding a policy's only where it would bring two of them near.

Each vehicle's flight over the next ``horizon`` time units is predicted as its current turn
command held (an arc, sampled every ``step`` time units). A vehicle whose predicted flight
comes within ``clearance`` (centre to centre, distance units) of another's takes, instead,
the command of ``candidates`` nearest its own among those whose flight keeps the clearance
from the others' (the others' as already filtered: the vehicles are taken one by one, in
index order or by their spare length, :func:`slack_order`), or, where none does, the one
that keeps farthest, and keeps its own where none keeps farther than it. It uses every
vehicle's pose, which a policy's observations do not hold: it is a shield around a
policy, not a policy (``FilteredPolicy``), and training can put it inside the env
(:func:`dubins_env.integrations.vector_ppo.train` with ``safety_filter``).

Cost: ``O(N^2 * horizon / step)`` per env and step, for the small fleets of the benchmark.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from planners.kinematics import arc_step

from .. import checks
from .policies import Policy

CLEARANCE = 0.55  # the separated arrival time's: a contact (0.5 at collision_radius 0.25) plus 0.05
HORIZON = 1.0  # time units: a turning radius of flight at speed 1
CANDIDATES = (-1.0, -0.5, 0.0, 0.5, 1.0)


class SafetyFilter:
    """See the module docstring. ``clearance`` and ``horizon`` in distance and time units,
    ``step`` the time between predicted positions, ``candidates`` turn commands in [-1, 1]."""

    def __init__(
        self,
        horizon: float = HORIZON,
        clearance: float = CLEARANCE,
        step: float = 0.1,
        candidates: Sequence[float] = CANDIDATES,
    ) -> None:
        self.horizon = checks.positive(horizon, "horizon")
        self.clearance = checks.positive(clearance, "clearance")
        self.step = checks.positive(step, "step")
        if self.step > self.horizon:
            raise ValueError(f"step must be at most the horizon {self.horizon:g}; got {step!r}")
        given = np.array(candidates, dtype=float)  # a copy: later changes to the sequence given do not reach it
        if given.ndim != 1 or given.size == 0 or not np.all(np.isfinite(given)) or np.any(np.abs(given) > 1):
            raise ValueError(f"candidates must be a non-empty sequence of turn commands in [-1, 1]; got {candidates!r}")
        self.candidates = given
        self.times = self.step * np.arange(1, int(np.floor(self.horizon / self.step + 1e-9)) + 1)

    def __repr__(self) -> str:
        return (
            f"SafetyFilter(horizon={self.horizon:g}, clearance={self.clearance:g}, step={self.step:g}, "
            f"candidates={tuple(self.candidates.tolist())})"
        )

    def predict(self, poses: np.ndarray, speeds: Any, radii: Any, commands: np.ndarray) -> np.ndarray:
        """Positions ``x + i y`` (..., S) of flying ``commands`` (...) held from ``poses`` (..., 3)
        at the sample times ``self.times`` (S,)."""
        ds = np.broadcast_to(np.asarray(speeds, dtype=float), np.shape(commands))[..., None] * self.times
        radii = np.broadcast_to(np.asarray(radii, dtype=float), np.shape(commands))
        half = 0.5 * ds * (np.asarray(commands, dtype=float) / radii)[..., None]
        x, y, _ = arc_step(poses[..., 0:1], poses[..., 1:2], poses[..., 2:3], ds, half)
        return x + 1j * y

    def filter(
        self,
        poses: np.ndarray,
        speeds: Any,
        radii: Any,
        commands: np.ndarray,
        order: Optional[np.ndarray] = None,
    ) -> Tuple[np.ndarray, np.ndarray]:
        """``(commands, overridden)``, both (E, N): the filtered turn commands and where they
        differ from ``commands`` (E, N) in [-1, 1], for vehicles at ``poses`` (E, N, 3) with
        ``speeds`` and ``radii`` broadcastable to (E, N). ``order`` (E, N): the order in which
        each env's vehicles are taken, a permutation of ``0..N-1`` per row (default: index
        order; :func:`slack_order` takes the vehicles with the most spare length first, so
        that a vehicle that has none keeps its course where another's turn clears the way)."""
        poses = np.asarray(poses, dtype=float)
        u = np.array(commands, dtype=float)
        if poses.ndim != 3 or poses.shape[-1] != 3 or u.shape != poses.shape[:2]:
            raise ValueError(f"poses must be (E, N, 3) and commands (E, N); got {poses.shape} and {u.shape}")
        e, n = u.shape
        if order is None:
            order = np.broadcast_to(np.arange(n), (e, n))
        else:
            order = np.asarray(order)
            every = np.broadcast_to(np.arange(n), (e, n))
            if order.shape != (e, n) or not np.array_equal(np.sort(order, axis=1), every):
                raise ValueError(f"order must be a permutation of 0..{n - 1} for each of the {e} envs; got {order!r}")
        speeds = np.broadcast_to(np.asarray(speeds, dtype=float), u.shape)
        radii = np.broadcast_to(np.asarray(radii, dtype=float), u.shape)
        overridden = np.zeros(u.shape, dtype=bool)
        if n < 2:
            return u, overridden
        z = self.predict(poses, speeds, radii, u)  # (E, N, S)
        envs = np.arange(e)
        for rank in range(n):
            col = order[:, rank]
            gaps = np.abs(z[envs, col][:, None, :] - z).min(axis=-1)  # (E, N): closest approach to each vehicle
            gaps[envs, col] = np.inf
            nearest = gaps.min(axis=1)
            danger = np.flatnonzero(nearest < self.clearance)
            if danger.size == 0:
                continue
            i = col[danger]
            tries = np.broadcast_to(self.candidates, (danger.size, self.candidates.size))
            zc = self.predict(
                np.repeat(poses[danger, i][:, None], tries.shape[1], axis=1),
                speeds[danger, i][:, None],
                radii[danger, i][:, None],
                tries,
            )  # (D, G, S)
            gaps_c = np.abs(zc[:, :, None, :] - z[danger][:, None, :, :]).min(axis=-1)  # (D, G, N)
            gaps_c[np.arange(danger.size), :, i] = np.inf
            reach = gaps_c.min(axis=-1)  # (D, G)
            # the candidate nearest the policy's command among those that keep the clearance (the
            # least change); where none does, the one that keeps farthest
            clear = reach >= self.clearance
            change = np.abs(tries - u[danger, i][:, None])
            best = np.where(clear.any(axis=1), np.where(clear, change, np.inf).argmin(axis=1), reach.argmax(axis=1))
            better = reach[np.arange(danger.size), best] > nearest[danger] + 1e-9
            rows, cols = danger[better], i[better]
            u[rows, cols] = self.candidates[best[better]]
            overridden[rows, cols] = True
            z[rows, cols] = zc[better, best[better]]
        return u, overridden


def slack_order(observations: np.ndarray, config: Any) -> Optional[np.ndarray]:
    """The order (E, N) that takes each env's vehicles by their spare length, the most first:
    ``v (T - t) - lm`` from the feasibility features of raw ``observations`` (E, N, D) of an
    env made with ``config``; None when the observations hold no features."""
    if not config.feasibility_features:
        return None
    short = np.asarray(observations)[..., config.layout.feasibility.start]  # (lm - b) / r: the spare length negated
    return np.argsort(short, axis=1, kind="stable")


class FilteredPolicy(Policy):
    """A policy flown through a :class:`SafetyFilter` (on ``formation_v0``'s parallel env):
    the policy's turn commands, overridden where the filter says. ``order``: ``"spare"``
    takes each step's vehicles by their spare length, the most first (:func:`slack_order`;
    in index order when the observations hold no feasibility features), ``"index"`` in
    index order. ``overrides`` counts the commands it changed, ``commands`` the commands it saw."""

    ORDERS = ("spare", "index")

    def __init__(self, policy: Any, safety_filter: SafetyFilter, order: str = "spare", name: str = "") -> None:
        if not isinstance(safety_filter, SafetyFilter):
            raise ValueError(f"safety_filter must be a SafetyFilter; got {safety_filter!r}")
        checks.choice(order, self.ORDERS, "order")
        self.policy, self.safety_filter, self.order = policy, safety_filter, order
        self.name = name or f"{getattr(policy, 'name', type(policy).__name__)}+filter"
        self.overrides = self.commands = 0

    def reset(self, env: Any) -> None:
        if hasattr(self.policy, "reset"):
            self.policy.reset(env)

    def act(self, env: Any, observations: Dict[str, Any]) -> Dict[str, Any]:
        if env.config.action_type != "continuous":
            raise ValueError(
                f"FilteredPolicy flies turn commands: action_type={env.config.action_type!r} is not allowed; "
                "allowed: 'continuous'"
            )
        actions = self.policy.act(env, observations)
        index = {a: k for k, a in enumerate(env.possible_agents)}
        poses = np.asarray(env.poses, dtype=float)
        u = np.zeros(len(index))
        for agent, action in actions.items():
            u[index[agent]] = float(np.clip(np.ravel(action)[0], -1.0, 1.0))
        order = None  # slack_order gives None too when the observations hold no features
        if self.order == "spare" and len(observations) == len(index):
            raw = np.stack([np.asarray(observations[a]) for a in env.possible_agents])[None]
            order = slack_order(raw, env.config)
        filtered, overridden = self.safety_filter.filter(poses[None], env.speeds, env.radii, u[None], order)
        live = [index[a] for a in actions]
        self.overrides += int(overridden[0, live].sum())
        self.commands += len(live)
        return {agent: np.array([filtered[0, index[agent]]], dtype=np.float32) for agent in actions}
