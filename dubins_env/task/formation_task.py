"""The formation task on top of the simulation: episodes, actions, rewards, episode ends.

One :class:`FormationTask` serves every front end (PettingZoo, Gymnasium single- and
multi-vehicle, vector and TorchRL envs); all of its state lives in arrays over
environments x vehicles, in :attr:`FormationTask.fleet`.
"""

from __future__ import annotations

from typing import Any, Dict, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from planners import assign_slots, batch
from planners.batch import FeasibleBatch
from planners.kinematics import step_count
from planners.pose import pose_array

from .. import checks
from ..checks import MAX_MAGNITUDE
from ..sim.collisions import Collisions
from ..sim.fleet import NOT_YET, Fleet
from .config import MAX_VEHICLES, PER_VEHICLE, RESULTS, TaskConfig
from .observations import FEATURE_CAP, SLOT
from .scenarios import (
    check_arrival_time,
    paper_starts,
    planned_separation,
    random_starts,
    resolve_arrival_time,
    resolve_arrival_times,
    separated_plan,
)


def _check_scale(starts: np.ndarray, slots: np.ndarray, flight: float) -> None:
    """Refuse episodes whose poses (any shape (..., 3)) or longest flight exceed ``MAX_MAGNITUDE``."""
    reach = max(float(np.abs(starts[..., :2]).max()), float(np.abs(slots[..., :2]).max()))
    if not (reach <= MAX_MAGNITUDE and flight <= MAX_MAGNITUDE):
        raise ValueError(
            f"the episode reaches beyond the supported scale ({MAX_MAGNITUDE:.0e}): poses up to "
            f"{reach:.3g} from the origin, flights of {flight:.3g}"
        )


class _Episode(NamedTuple):
    """What :meth:`FormationTask.reset` starts in an env."""

    starts: np.ndarray
    slots: np.ndarray
    arrival_time: float
    min_common_time: float
    total_steps: int
    plan: Any
    feasible: Optional[FeasibleBatch]  # None where the task keeps no feasible sets


class FormationTask:
    """``num_envs`` formation episodes stepped as one array program."""

    def __init__(self, config: TaskConfig, num_envs: int = 1):
        self.config = config
        self.num_envs = int(num_envs)
        if self.num_envs * config.n_agents > MAX_VEHICLES:
            raise ValueError(
                f"num_envs * n_agents = {self.num_envs * config.n_agents:,} vehicles; one core holds at "
                f"most {MAX_VEHICLES:,}"
            )
        n = config.n_agents
        self.fleet = Fleet(self.num_envs, n, config.dt, config.pos_tol, config.heading_tol, config.speeds, config.radii)
        self._k = config.k
        self.collisions = Collisions(
            self.num_envs,
            n,
            config.collision_radius,
            config.obstacles,
            self.fleet.speeds.max(axis=1),
            track_hits=bool(config.collision_penalty),
        )
        self.cycles = np.zeros(self.num_envs, dtype=np.int64)
        self.min_common_time = np.zeros(self.num_envs)
        self.plans: list = [None] * self.num_envs  # per env, the separated plan its T came from
        # the one record of which episodes have ended: True until an env's first reset, then
        # whether its episode ended (terminated or truncated) in its last step; front ends ask it
        self.done = np.ones(self.num_envs, dtype=bool)
        self._potential = np.zeros((self.num_envs, n))
        self._feasible = np.zeros((self.num_envs, n, 3))
        self._layout = config.layout
        self._obs = np.zeros((self.num_envs, n, config.obs_dim), dtype=np.float32)
        self._obs[..., self._layout.speed] = self.fleet.speeds
        self._obs[..., self._layout.radius] = self.fleet.radii
        # each vehicle's turn command of the last step, for the neighbours' intent only
        self._last_command = np.zeros((self.num_envs, n)) if config.neighbour_intent else None
        self._placeholders = {k: v for k, v in RESULTS.items() if k not in PER_VEHICLE}
        self._result_placeholders = {
            k: np.full((self.num_envs, n) if k in PER_VEHICLE else self.num_envs, v) for k, v in RESULTS.items()
        }  # copied into every infos()
        self._minus_ones = np.full(n, NOT_YET)

    # -- episodes ---------------------------------------------------------------------------

    def reset(
        self,
        env: int,
        rng: np.random.Generator,
        starts: Any = None,
        slots: Any = None,
        arrival_time: Any = None,
        sets: Optional[list] = None,
    ) -> None:
        """Start a new episode in ``env``; ``starts``, ``slots`` (N, 3), ``arrival_time``
        override the config; ``sets`` are the vehicles' feasible sets of lengths when the
        caller has them (Arrival-v0 draws its problem from them), not computed again.
        Everything is checked before anything changes: a call that raises leaves the env,
        and ``rng``, as they were."""
        cfg = self.config
        n = cfg.n_agents
        starts = None if starts is None else pose_array(starts, n, "starts")
        slots = cfg.slots if slots is None else pose_array(slots, n, "slots")
        spec = cfg.arrival_time if arrival_time is None else check_arrival_time(arrival_time)
        self.begin([env], [self._episode(env, rng, starts, slots, spec, sets)])

    def reset_many(self, envs: Sequence[int], rngs: Sequence[np.random.Generator]) -> None:
        """``reset(e, rng)`` for every ``e`` of ``envs`` with its ``rng`` of ``rngs``, batched:
        the same episodes to the bit (:meth:`prepare`, then :meth:`begin`). A call that
        raises leaves every env and generator as they were."""
        self.begin(envs, self.prepare(envs, rngs))

    @property
    def _tracks_sets(self) -> bool:
        """Whether the feasible sets of the remaining problems are kept (for the features or the shaping)."""
        cfg = self.config
        return cfg.feasibility_features or cfg.neighbour_intent or cfg.reward == "shaped"

    @property
    def prepares_in_batches(self) -> bool:
        """Whether :meth:`prepare` computes many episodes at once (``assignment="fixed"`` and
        no separated planning): then preparing episodes ahead saves time."""
        return self.config.assignment == "fixed" and self.config.arrival_time != "separated"

    def prepare(self, envs: Union[np.ndarray, Sequence[int]], rngs: Sequence[np.random.Generator]) -> list:
        """The episodes ``reset(e, rng)`` would start for each ``e`` of ``envs``, drawn from
        its ``rng`` of ``rngs`` (the generators advance; nothing else changes): with
        :attr:`prepares_in_batches`, every fleet's feasible sets from one call and their times
        from :func:`~dubins_env.task.scenarios.resolve_arrival_times`. Start them with
        :meth:`begin`. A call that raises leaves every generator as it was."""
        cfg = self.config
        idx = np.asarray(envs, dtype=np.intp)
        saved = [rng.bit_generator.state for rng in rngs]
        try:
            if self.prepares_in_batches and len(idx) > 1:
                return self._fixed_episodes(idx, rngs)
            return [
                self._episode(e, rng, None, cfg.slots, cfg.arrival_time, None) for e, rng in zip(idx.tolist(), rngs)
            ]
        except BaseException:
            for rng, state in zip(rngs, saved):
                rng.bit_generator.state = state
            raise

    def _fixed_episodes(self, envs: np.ndarray, rngs: Sequence[np.random.Generator]) -> list:
        cfg, f = self.config, self.fleet
        m, n = len(envs), cfg.n_agents
        starts = np.array([self._starts(rng) for rng in rngs])  # (m, N, 3)
        fb = batch.feasible_lengths(starts.reshape(-1, 3), np.tile(cfg.slots, (m, 1)), f.radii[envs].reshape(-1))
        speeds = f.speeds[envs]
        t, t_min = resolve_arrival_times(cfg.arrival_time, cfg.arrival_slack, fb, speeds)
        _check_scale(starts, cfg.slots, float((t * speeds.max(axis=1)).max()))
        return [
            _Episode(
                starts[k],
                cfg.slots,
                tk,
                tm,
                step_count(tk, cfg.dt),
                None,
                FeasibleBatch(*(x[k * n : (k + 1) * n] for x in fb)) if self._tracks_sets else None,
            )
            for k, (tk, tm) in enumerate(zip(t.tolist(), t_min.tolist()))
        ]

    def _starts(self, rng: np.random.Generator) -> np.ndarray:
        cfg = self.config
        if cfg.scenario == "random":
            assert cfg.start_region is not None  # TaskConfig fills in the default
            return random_starts(rng, cfg.n_agents, cfg.start_region, cfg.min_separation)
        return paper_starts(cfg.scenario)

    def _episode(self, env: int, rng: np.random.Generator, starts, slots, spec, sets) -> "_Episode":
        """The episode ``env`` would start (checked arguments); nothing changes but ``rng``,
        which is restored when this raises."""
        cfg, f = self.config, self.fleet
        saved = rng.bit_generator.state
        try:
            if starts is None:
                starts = self._starts(rng)
            speeds, radii = f.speeds[env], f.radii[env]
            separation = planned_separation(cfg.collision_radius) if spec == "separated" else 0.0
            # one feasible set per vehicle, computed once: for T and for the features
            if cfg.assignment == "optimal":  # vehicle i takes the slot that minimises the common time
                chosen = assign_slots(starts, slots, speeds, radii, separation=separation)
                slots, feasible, sets = slots[list(chosen.slot_of)], chosen.feasible, None
            else:
                feasible = batch.feasible_lengths(starts, slots, radii) if sets is None else FeasibleBatch.of(sets)
            if sets is None:
                assert feasible is not None  # assign_slots and batch.feasible_lengths give the sets
                sets = feasible.sets()
            t, t_min = resolve_arrival_time(spec, cfg.arrival_slack, sets, speeds)
            plan = None
            if separation > 0.0:  # the earliest T of a plan that keeps the fleet apart
                plan = separated_plan(starts, slots, speeds, radii, separation, t if cfg.arrival_slack else None)
                t = plan.arrival_time
            _check_scale(starts, slots, t * speeds.max())
            total = step_count(t, cfg.dt)
        except BaseException:
            rng.bit_generator.state = saved
            raise
        return _Episode(starts, slots, t, t_min, total, plan, feasible)

    def begin(self, envs_given: Union[np.ndarray, Sequence[int]], episodes: list) -> None:
        """Start ``episodes`` (from :meth:`prepare`) in ``envs``."""
        envs = np.asarray(envs_given, dtype=np.intp)
        f = self.fleet
        f.poses[envs] = [ep.starts for ep in episodes]
        f.place_slots(envs, np.array([ep.slots for ep in episodes]))
        f.start_episode(
            envs, np.array([ep.arrival_time for ep in episodes]), np.array([ep.total_steps for ep in episodes])
        )
        f.reset_arrivals(envs)
        self.min_common_time[envs] = [ep.min_common_time for ep in episodes]
        for e, ep in zip(envs.tolist(), episodes):
            self.plans[e] = ep.plan
        self.collisions.reset(envs)
        self.cycles[envs] = 0
        if self._last_command is not None:
            self._last_command[envs] = 0.0
        self.done[envs] = False
        self.collisions.began(self.fleet.poses[..., :2], envs, count=False)  # contacts at the start do not count
        f.record_arrivals(envs)
        if self._tracks_sets:
            self._refresh(envs, FeasibleBatch(*(np.concatenate(x) for x in zip(*(ep.feasible for ep in episodes)))))

    def _refresh(self, envs: np.ndarray, fb: Optional[FeasibleBatch] = None) -> None:
        """Recompute the feasible sets of the remaining problems (batched; ``fb`` when the
        caller has them for the current poses of ``envs``) and the shaping potential."""
        cfg, f = self.config, self.fleet
        if not self._tracks_sets or len(envs) == 0:
            return
        n = cfg.n_agents
        if fb is None:
            fb = batch.feasible_lengths(
                f.poses[envs].reshape(-1, 3), f.slots[envs].reshape(-1, 3), f.radii[envs].reshape(-1)
            )
        budget = (f.speeds[envs] * (f.arrival_time[envs] - f.time[envs])[:, None]).reshape(-1)
        self._feasible[envs] = np.stack([fb.lm, fb.l1, fb.l2], axis=-1).reshape(len(envs), n, 3)
        in_gap = (budget > fb.first_hi) & (budget < fb.second_lo)
        dist = np.where(
            budget < fb.lm,
            fb.lm - budget,
            np.where(in_gap, np.minimum(budget - fb.first_hi, fb.second_lo - budget), 0.0),
        )
        self._potential[envs] = (-dist / f.radii[envs].reshape(-1)).reshape(len(envs), n)

    @property
    def potential(self) -> np.ndarray:
        """The shaping potential ``Phi = -dist(v_i (T - t), F_i) / r_i`` of every vehicle (E, N),
        a copy; 0 when neither shaping nor feasibility features are on."""
        return self._potential.copy()

    def commands(self, actions: np.ndarray) -> np.ndarray:
        """Turn commands in [-1, 1] from raw actions (E, N): clipped, or mapped from Discrete(3).
        Anything but real numbers (bools, strings, complex numbers, objects) is refused."""
        a = checks.numbers(actions, "actions")
        if self.config.action_type == "discrete":
            if not np.issubdtype(a.dtype, np.integer):
                if not np.all(np.isfinite(a.astype(float))) or np.any(a != np.round(a)):
                    raise ValueError(
                        f"discrete actions must be integers 0, 1, 2 (right, straight, left); got {actions!r}"
                    )
            if np.any((a < 0) | (a > 2)):
                raise ValueError(f"discrete actions must be 0, 1 or 2 (right, straight, left); got {actions!r}")
            return a.astype(float) - 1.0
        a = a.astype(float)
        if np.count_nonzero(~np.isfinite(a)):
            raise ValueError(f"actions must be finite turn commands in [-1, 1]; got {actions!r}")
        return np.minimum(np.maximum(a, -1.0, out=a), 1.0, out=a)

    def step(
        self, actions: np.ndarray, envs: Optional[np.ndarray] = None, commands: Optional[np.ndarray] = None
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Step ``envs`` (default: all not done) with raw ``actions`` (len(envs), N), or with
        ``commands``, what :meth:`commands` made of them, when the caller has it.

        Returns ``(rewards (len, N), terminated (len,), truncated (len,))``.
        """
        cfg, f = self.config, self.fleet
        envs = np.flatnonzero(~self.done) if envs is None else np.asarray(envs)
        # every env at once (indices 0..E-1): work on views instead of gathered copies
        sel = slice(None) if len(envs) == self.num_envs else envs
        u = self.commands(actions) if commands is None else commands
        durations, last = f.next_step()
        durations, last = durations[sel], last[sel]
        shaped = cfg.reward == "shaped"
        before = self._potential[sel].copy() if shaped else None
        f.integrate(u, durations, sel)
        if self._last_command is not None:
            self._last_command[sel] = u
        if np.count_nonzero(last):
            f.time[envs[last]] = f.arrival_time[envs[last]]  # land exactly on T, no rounding residue
        self.cycles[sel] += 1
        f.record_arrivals(sel)
        began = self.collisions.began(f.poses[..., :2], envs, durations)
        terminated = last | (began > 0) if cfg.on_collision == "terminate" else last
        if cfg.max_cycles is None:
            truncated = np.zeros(len(envs), dtype=bool)
        else:
            truncated = ~terminated & (self.cycles[sel] >= cfg.max_cycles)
        self._refresh(envs)
        if shaped:
            after = np.where(terminated[:, None], 0.0, self._potential[sel])  # terminal potential is 0
            assert before is not None
            rewards = cfg.shaping_gamma * after - before
        else:
            rewards = np.zeros((len(envs), cfg.n_agents))
        if np.count_nonzero(terminated):
            # the slot is a pose: miss it in position (in turning radii) or in heading (radians)
            ended = envs[terminated]
            pos, head = f.slot_errors(ended)
            rewards[terminated] -= pos / f.radii[ended] + cfg.heading_weight * head
        if self.collisions.hits is not None:
            rewards -= cfg.collision_penalty * self.collisions.hits[sel]
        self.done[sel] = terminated | truncated
        return rewards, terminated, truncated

    # -- observations and info --------------------------------------------------------------

    def observe(self, envs: Any = slice(None)) -> np.ndarray:
        """Observations (E, N, obs_dim) float32, a new array; the layout is documented in the env modules."""
        cfg, f = self.config, self.fleet
        out = self._obs  # speed and radius columns were filled once; the rest is written here
        k = self._k
        at = self._layout
        frames, order = f.frame_features(k, with_order=True)  # the slot's 4 numbers, then 4 per neighbour
        out[..., at.slot] = frames[..., :SLOT]
        out[..., at.time_to_go] = (f.arrival_time - f.time)[:, None]
        if k:
            out[..., at.neighbours] = frames[..., SLOT:]
        if cfg.feasibility_features or cfg.neighbour_intent:
            budget = f.speeds * (f.arrival_time - f.time)[:, None]
            rel = (self._feasible - budget[..., None]) / f.radii[..., None]
            rel = np.clip(np.nan_to_num(rel, posinf=FEATURE_CAP), -FEATURE_CAP, FEATURE_CAP)
            if cfg.feasibility_features:
                out[..., at.feasibility] = rel
            if cfg.neighbour_intent and k:
                assert self._last_command is not None
                # each neighbour's command and (lm - b) / r, gathered as the neighbours were: (k, E, N) each
                seen = (self._last_command.reshape(-1)[order], rel[..., 0].reshape(-1)[order])
                out[..., at.intent] = np.stack(seen, axis=-1).transpose(1, 2, 0, 3).reshape(*out.shape[:2], 2 * k)
        return out[envs].copy()

    def state(self, envs: Any = slice(None)) -> np.ndarray:
        """The global state of ``envs``, (E, state_dim) float32, a new array: per vehicle (in
        index order) its world-frame ``x, y, sin theta, cos theta``, its slot's ``x, y, sin,
        cos``, its speed and radius; then the time to go ``T - t``."""
        f = self.fleet
        p, s = f.poses[envs], f.slots[envs]
        per = np.concatenate(
            [
                p[..., :2],
                np.sin(p[..., 2:]),
                np.cos(p[..., 2:]),
                s[..., :2],
                np.sin(s[..., 2:]),
                np.cos(s[..., 2:]),
                f.speeds[envs][..., None],
                f.radii[envs][..., None],
            ],
            axis=-1,
        )
        ttg = (f.arrival_time[envs] - f.time[envs])[:, None]
        return np.concatenate([per.reshape(len(ttg), -1), ttg], axis=1).astype(np.float32)

    def infos(self, final: np.ndarray) -> Dict[str, np.ndarray]:
        """The info of every env as arrays over envs (and vehicles), the same keys at every step.

        ``final`` (E,) marks the envs whose episode ended in this step: they get their
        :meth:`Fleet.scores`; the others the placeholders of ``RESULTS``. The running keys
        (``time``, ``time_to_go``, ``collisions``, ``arrival_time``, ``min_common_time`` and
        :meth:`Fleet.arrivals`) hold the current values everywhere.
        """
        f = self.fleet
        info = {
            "time": f.time.copy(),
            "time_to_go": f.arrival_time - f.time,
            "collisions": self.collisions.counts.copy(),
            "episode_end": final.copy(),
            "arrival_time": f.arrival_time.copy(),
            "min_common_time": self.min_common_time.copy(),
        }
        for key, value in self._result_placeholders.items():
            info[key] = value.copy()
        ended = np.flatnonzero(final)
        if ended.size:
            for key, value in f.scores(ended).items():
                info[key][ended] = value
        info.update(f.arrivals())
        return info

    def info(self, env: int) -> Dict[str, Any]:
        """The info of one env (shared by its agents): Python scalars per env, arrays (N,) per
        vehicle, all finite and new; the same keys and types at every step (see :meth:`infos`)."""
        f = self.fleet
        final = bool(self.done[env])
        info: Dict[str, Any] = {
            "time": float(f.time[env]),
            "time_to_go": float(f.arrival_time[env] - f.time[env]),
            "collisions": int(self.collisions.counts[env]),
            "episode_end": final,
            "arrival_time": float(f.arrival_time[env]),
            "min_common_time": float(self.min_common_time[env]),
        }
        if final:
            for key, value in f.scores(slice(env, env + 1)).items():
                info[key] = value[0] if key in PER_VEHICLE else value[0].item()
        else:
            info.update(self._placeholders)
            info["position_errors"] = self._minus_ones.copy()
            info["heading_errors"] = self._minus_ones.copy()
        arrived = f.arrived[env]
        everyone = int(f._arrived_count[env]) == self.config.n_agents
        first = f.first_arrival[env]
        info["arrived"] = arrived.copy()
        info["arrival_times"] = first.copy()
        info["all_arrived"] = everyone
        info["arrival_spread"] = float(first.max() - first.min()) if everyone else NOT_YET
        return info
