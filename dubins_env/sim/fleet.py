"""The fleet: poses, slots, integration and arrivals of ``E`` environments x ``N`` vehicles as numpy arrays.

Kinematics are integrated exactly: over a step of length ``dt`` a vehicle with speed
``v``, turning radius ``r`` and command ``u`` in ``[-1, 1]`` flies an arc of curvature
``u / r`` (a straight for ``u = 0``), evaluated in closed form with the chord
``v dt sinc(phi / 2)`` along the mean heading, so positions match the analytic arc to
rounding whatever ``dt`` is. Headings are kept wrapped to ``[-pi, pi)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from planners.kinematics import arc_step, last_duration, step_durations, wrap_angles

from .neighbours import nearest_by_rank

NOT_YET = -1.0  # arrival times and spreads that are not defined (yet): a time no episode has
SMALL = 256  # arrays up to which one costly call beats a few cheap passes that avoid it


class Fleet:
    """State of ``num_envs`` x ``n_agents`` vehicles; every array's first axis is the env.

    Arrays: ``poses`` (E, N, 3), ``slots`` (E, N, 3), ``speeds`` and ``radii`` (E, N;
    fixed for the fleet's life, from the per-vehicle ``speeds`` and ``radii`` given),
    ``time`` and ``arrival_time`` (E,), ``arrived`` (E, N; whether the vehicle has been
    within ``pos_tol`` and ``heading_tol`` of its slot at a step end) and ``first_arrival``
    (E, N; the first such time, ``NOT_YET`` = -1.0 while ``arrived`` is False).
    """

    def __init__(
        self,
        num_envs: int,
        n_agents: int,
        dt: float,
        pos_tol: float,
        heading_tol: float,
        speeds: Any = 1.0,
        radii: Any = 1.0,
    ):
        self.num_envs, self.n_agents = int(num_envs), int(n_agents)
        shape = (self.num_envs, self.n_agents)
        self.dt = float(dt)
        self.pos_tol, self.heading_tol = float(pos_tol), float(heading_tol)
        self.poses = np.zeros(shape + (3,))
        self.slots = np.zeros(shape + (3,))
        self.speeds = np.array(np.broadcast_to(np.asarray(speeds, dtype=float), shape))
        self.radii = np.array(np.broadcast_to(np.asarray(radii, dtype=float), shape))
        self.time = np.zeros(self.num_envs)
        self.arrival_time = np.ones(self.num_envs)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)  # steps taken in the episode
        self.total_steps = np.ones(self.num_envs, dtype=np.int64)  # step_count(T, dt)
        self.arrived = np.zeros(shape, dtype=bool)
        self.first_arrival = np.full(shape, NOT_YET)
        self._arrived_count = np.zeros(self.num_envs, dtype=np.int64)  # arrived.sum(axis=1), kept in step
        self._full_steps = np.full(self.num_envs, self.dt)
        self._half_rate = 0.5 * self.speeds / self.radii  # half the top turn rate
        self._env_offsets = (np.arange(self.num_envs) * self.n_agents).reshape(-1, 1)
        # the slots as complex numbers, for frame_features (kept in step by place_slots)
        self._slot_z = np.zeros(shape, dtype=complex)
        self._slot_ih = np.full(shape, 1j)

    def place_slots(self, env: Any, slots: np.ndarray) -> None:
        """Give env ``env`` its slots (N, 3) for the episode (or envs ``env``, an index
        array, theirs, (len(env), N, 3))."""
        self.slots[env] = slots
        s = self.slots[env]
        self._slot_z[env] = s[..., 0] + 1j * s[..., 1]
        self._slot_ih[env] = 1j * np.exp(-1j * s[..., 2])

    def start_episode(self, env: Any, arrival_time: Any, total_steps: Any) -> None:
        """Time 0 of an episode of ``total_steps`` (``step_count(arrival_time, dt)``) steps
        (``env`` an index, or an index array with arrays of the other two)."""
        self.arrival_time[env] = arrival_time
        self.total_steps[env] = total_steps
        self.steps[env] = 0
        self.time[env] = 0.0

    def next_step(self) -> tuple:
        """``(durations, last)`` (E,) of the step each env takes next: how long it lasts and
        whether it is the episode's last (the one that ends at T).

        Every step but the last lasts ``dt``; the last one what is left to ``T`` (see
        :func:`step_count`).
        """
        last = self.steps + 1 >= self.total_steps
        durations = self._full_steps.copy()
        if np.count_nonzero(last):
            durations[last] = last_duration(self.arrival_time[last], self.dt, self.total_steps[last])
        return durations, last

    def remaining_durations(self, env: int) -> np.ndarray:
        """The durations of every step left in env ``env``'s episode (what the env will fly)."""
        return step_durations(float(self.arrival_time[env]), self.dt, int(self.steps[env]))

    def integrate(self, commands: np.ndarray, durations: np.ndarray, envs: Any = slice(None)) -> None:
        """Fly every vehicle of ``envs`` for ``durations`` (E,) with ``commands`` (E, N) in [-1, 1]."""
        poses = self.poses[envs]  # a view when envs is a slice
        dur = durations[:, None]
        ds = self.speeds[envs] * dur
        half = (self._half_rate[envs] * dur) * commands  # half the turn angle
        x, y, theta = arc_step(poses[..., 0], poses[..., 1], poses[..., 2], ds, half)
        poses[..., 0], poses[..., 1], poses[..., 2] = x, y, wrap_angles(theta)
        if not isinstance(envs, slice):
            self.poses[envs] = poses
        self.steps[envs] += 1
        self.time[envs] = self.steps[envs] * self.dt  # counted, not summed: no drift, no sliver steps

    def slot_errors(self, envs: Any = slice(None)) -> tuple:
        """``(position_error, heading_error)``, each (E, N): distance to the slot and the
        absolute wrapped heading difference."""
        d = self.poses[envs] - self.slots[envs]
        return np.hypot(d[..., 0], d[..., 1]), np.abs(wrap_angles(d[..., 2]))

    def record_arrivals(self, envs: Any = slice(None)) -> None:
        """Stamp the current time on vehicles that are within tolerance for the first time."""
        poses, slots = self.poses[envs], self.slots[envs]
        if poses.size < SMALL:
            d = poses - slots
            dx, dy = d[..., 0], d[..., 1]
            maybe = np.hypot(dx, dy) <= self.pos_tol
        else:  # a box around each slot holds every vehicle within pos_tol of it (hypot >= |dx|,
            # |dy|; the margin covers any rounding of hypot): the distance is taken only inside it
            box = self.pos_tol * (1.0 + 1e-9)
            dx, dy = poses[..., 0] - slots[..., 0], poses[..., 1] - slots[..., 1]
            maybe = (np.abs(dx) <= box) & (np.abs(dy) <= box)
        if not np.count_nonzero(maybe):  # the common case: nobody is at a slot
            return
        e, i = np.nonzero(maybe)
        new = (
            (np.hypot(dx[e, i], dy[e, i]) <= self.pos_tol)
            & (np.abs(wrap_angles(poses[e, i, 2] - slots[e, i, 2])) <= self.heading_tol)
            & ~self.arrived[envs][e, i]
        )
        if np.count_nonzero(new):
            rows = np.arange(self.num_envs)[envs][e[new]]  # env indices
            self.first_arrival[rows, i[new]] = self.time[rows]
            self.arrived[rows, i[new]] = True
            np.add.at(self._arrived_count, rows, 1)

    def reset_arrivals(self, env: Any) -> None:
        self.arrived[env] = False
        self.first_arrival[env] = NOT_YET
        self._arrived_count[env] = 0

    def scores(self, envs: Any = slice(None)) -> dict:
        """Formation scores of ``envs`` at the current time (meant for t = T), arrays over envs.

        (E,): ``formation_error``, the RMS over vehicles of the distance to the slot;
        ``heading_rmse``, the RMS of the wrapped heading error; ``shape_error``, the RMS
        position error after removing the mean translation; ``success``, every vehicle within
        ``pos_tol`` and ``heading_tol``. (E, N): ``position_errors``, ``heading_errors``.
        """
        d = self.poses[envs] - self.slots[envs]
        pos = np.hypot(d[..., 0], d[..., 1])
        head = np.abs(wrap_angles(d[..., 2]))
        n = self.n_agents  # means as np.mean takes them (the sum over the axis, then / n), without its overhead
        centred = d[..., :2] - np.add.reduce(d[..., :2], axis=1, keepdims=True) / n
        return {
            "formation_error": np.sqrt(np.add.reduce(pos**2, axis=1) / n),
            "heading_rmse": np.sqrt(np.add.reduce(head**2, axis=1) / n),
            "shape_error": np.sqrt(np.add.reduce(np.add.reduce(centred**2, axis=-1), axis=1) / n),
            "success": np.logical_and.reduce((pos <= self.pos_tol) & (head <= self.heading_tol), axis=1),
            "position_errors": pos,
            "heading_errors": head,
        }

    def arrivals(self, envs: Any = slice(None)) -> dict:
        """The arrival record so far, new arrays: ``arrived`` and ``arrival_times`` (E, N; the
        first step-end time within tolerance, ``NOT_YET`` where not arrived), ``all_arrived``
        (E,) and ``arrival_spread`` (E,; max - min of the arrival times once every vehicle has
        arrived, else ``NOT_YET``)."""
        arrived = self.arrived[envs].copy()
        first = self.first_arrival[envs].copy()
        everyone = self._arrived_count[envs] == self.n_agents
        spread = np.full(len(everyone), NOT_YET)
        if np.count_nonzero(everyone):
            spread[everyone] = first[everyone].max(axis=1) - first[everyone].min(axis=1)
        return {"arrived": arrived, "arrival_times": first, "all_arrived": everyone, "arrival_spread": spread}

    def frame_features(self, k: int, with_order: bool = False) -> Any:
        """The slot and the ``k`` nearest other vehicles in each vehicle's frame, in one pass.

        Returns (E, N, 4 (k + 1)): four numbers for the slot, then four for each neighbour,
        nearest first (ties by index): x (ahead), y (left), sin and cos of its heading minus
        the vehicle's. Positions and headings are complex numbers here: ``(z_j - z_i) conj(h_i)``
        is j seen from i and ``h_j conj(h_i)`` the relative heading, ``h = exp(i theta)``; a
        pair of complex numbers ``(z, i conj(h))`` is the four floats ``x, y, sin, cos`` in
        memory. Only the distances are computed for every pair; the rest for the chosen.
        With ``with_order``, also which vehicles were chosen: ``(features, order)``, ``order``
        (k, E, N) the chosen vehicles' indices in the flattened fleet (``e * N + j``).
        """
        p = self.poses
        e, n = p.shape[:2]
        z = np.empty((e, n), dtype=complex)  # x + i y
        z.real, z.imag = p[..., 0], p[..., 1]
        heads = np.exp(1j * p[..., 2])
        back = heads.conj()  # rotates into vehicle i's frame
        out = np.empty((e, n, k + 1, 2), dtype=complex)
        order = np.empty((0, e, n), dtype=np.intp)
        np.multiply(self._slot_z - z, back, out=out[:, :, 0, 0])
        np.multiply(self._slot_ih, heads, out=out[:, :, 0, 1])
        if k:
            order = nearest_by_rank(z, k)  # (k, E, N)
            if e > 1:
                order += self._env_offsets  # [:, e, i] indexes vehicle e * n + j of the flattened fleet
            seen = out[:, :, 1:].transpose(2, 0, 1, 3)  # (k, E, N, 2), a view
            gathered = z.reshape(-1)[order]
            gathered -= z  # in place: a second temporary this size costs more than the subtraction
            np.multiply(gathered, back, out=seen[..., 0])
            turned = 1j * back  # i conj(h_j): taken before the gather, the same numbers
            np.multiply(turned.reshape(-1)[order], heads, out=seen[..., 1])  # i conj(h_j conj(h_i))
        features = out.view(np.float64).reshape(e, n, 4 * (k + 1))
        return (features, order) if with_order else features
