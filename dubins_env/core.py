"""The batched simulation core: ``E`` environments x ``N`` vehicles as numpy arrays.

Kinematics are integrated exactly: over a step of length ``dt`` a vehicle with speed
``v``, turning radius ``r`` and command ``u`` in ``[-1, 1]`` flies an arc of curvature
``u / r`` (a straight for ``u = 0``), evaluated in closed form with the chord
``v dt sinc(phi / 2)`` along the mean heading, so positions match the analytic arc to
rounding whatever ``dt`` is. Headings are kept wrapped to ``[-pi, pi)``.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap(theta: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[-pi, pi)``."""
    return np.remainder(theta + math.pi, TWO_PI) - math.pi


class Fleet:
    """State of ``num_envs`` x ``n_agents`` vehicles; every array's first axis is the env.

    Arrays: ``poses`` (E, N, 3), ``slots`` (E, N, 3), ``speeds`` and ``radii`` (E, N),
    ``time`` and ``arrival_time`` (E,), ``first_arrival`` (E, N; NaN until the vehicle is
    first within ``pos_tol`` and ``heading_tol`` of its slot).
    """

    def __init__(self, num_envs: int, n_agents: int, dt: float, pos_tol: float, heading_tol: float):
        self.num_envs, self.n_agents = int(num_envs), int(n_agents)
        shape = (self.num_envs, self.n_agents)
        self.dt = float(dt)
        self.pos_tol, self.heading_tol = float(pos_tol), float(heading_tol)
        self.poses = np.zeros(shape + (3,))
        self.slots = np.zeros(shape + (3,))
        self.speeds = np.ones(shape)
        self.radii = np.ones(shape)
        self.time = np.zeros(self.num_envs)
        self.arrival_time = np.ones(self.num_envs)
        self.first_arrival = np.full(shape, np.nan)

    def step_durations(self) -> tuple:
        """``(dt_eff, last)``: this step's duration per env and whether it ends at T.

        The last step is shortened so that it ends exactly at the arrival time; a remainder
        shorter than ``1e-9 * dt`` is folded into the previous step instead of making a step
        of its own.
        """
        remaining = self.arrival_time - self.time
        last = remaining <= self.dt * (1.0 + 1e-9)
        return np.where(last, np.maximum(remaining, 0.0), self.dt), last

    def integrate(self, commands: np.ndarray, durations: np.ndarray, envs=slice(None)) -> None:
        """Fly every vehicle of ``envs`` for ``durations`` (E,) with ``commands`` (E, N) in [-1, 1]."""
        poses = self.poses[envs]
        ds = self.speeds[envs] * durations[:, None]
        phi = ds * commands / self.radii[envs]
        theta = poses[..., 2]
        chord = ds * np.sinc(phi / TWO_PI)  # np.sinc(x) = sin(pi x) / (pi x): exact at phi = 0
        mid = theta + 0.5 * phi
        poses[..., 0] += chord * np.cos(mid)
        poses[..., 1] += chord * np.sin(mid)
        poses[..., 2] = wrap(theta + phi)
        self.poses[envs] = poses
        self.time[envs] += durations

    def errors(self, envs=slice(None)) -> tuple:
        """``(position_error, heading_error)``, each (E, N): distance to the slot and the
        absolute wrapped heading difference."""
        d = self.poses[envs] - self.slots[envs]
        return np.hypot(d[..., 0], d[..., 1]), np.abs(wrap(d[..., 2]))

    def record_arrivals(self, envs=slice(None)) -> None:
        """Stamp the current time on vehicles that are within tolerance for the first time."""
        pos, head = self.errors(envs)
        first = self.first_arrival[envs]
        new = (pos <= self.pos_tol) & (head <= self.heading_tol) & np.isnan(first)
        if new.any():
            first[new] = np.broadcast_to(self.time[envs][:, None], new.shape)[new]
            self.first_arrival[envs] = first

    def scores(self) -> dict:
        """Formation scores per env at the current time (meant for t = T).

        ``formation_error``: RMS over vehicles of the position error; ``heading_rmse``: RMS of
        the heading error; ``shape_error``: RMS position error after removing the mean
        translation; ``arrival_spread``: max - min of the first arrival times (NaN unless
        every vehicle arrived); ``success``: every vehicle within tolerance now.
        """
        pos, head = self.errors()
        d = self.poses[..., :2] - self.slots[..., :2]
        centred = d - d.mean(axis=1, keepdims=True)
        arrived = ~np.isnan(self.first_arrival)
        spread = np.where(
            arrived.all(axis=1),
            np.nanmax(np.where(arrived, self.first_arrival, -np.inf), axis=1)
            - np.nanmin(np.where(arrived, self.first_arrival, np.inf), axis=1),
            np.nan,
        )
        return {
            "formation_error": np.sqrt(np.mean(pos**2, axis=1)),
            "heading_rmse": np.sqrt(np.mean(head**2, axis=1)),
            "shape_error": np.sqrt(np.mean(np.sum(centred**2, axis=-1), axis=1)),
            "arrival_spread": spread,
            "success": np.all((pos <= self.pos_tol) & (head <= self.heading_tol), axis=1),
        }

    def frame_features(self, k: int) -> tuple:
        """Slots and the ``k`` nearest other vehicles in each vehicle's frame, in one pass.

        Returns ``(slots (E, N, 4), neighbours (E, N, k, 4))``; each row is x (ahead), y
        (left), sin and cos of the other's heading minus the vehicle's; neighbours nearest
        first. Positions and headings are complex numbers here: ``(z_j - z_i) conj(h_i)`` is
        j seen from i, ``h_j conj(h_i)`` the relative heading, with ``h = exp(i theta)``.
        """
        p, sl = self.poses, self.slots
        n = p.shape[1]
        z = p[..., 0] + 1j * p[..., 1]
        back = np.exp(-1j * p[..., 2])  # conj(h_i): rotates into vehicle i's frame
        where = ((sl[..., 0] + 1j * sl[..., 1]) - z) * back  # (E, N)
        facing = np.exp(1j * sl[..., 2]) * back
        if k:
            rel = (z[:, None, :] - z[:, :, None]) * back[..., None]  # [e, i, j]: j seen from i
            dist = rel.real ** 2 + rel.imag ** 2
            diag = np.arange(n)
            dist[:, diag, diag] = np.inf
            if 4 * k < n:  # partial selection, then order the chosen few
                part = np.argpartition(dist, k, axis=2)[:, :, :k]
                order = np.take_along_axis(part, np.argsort(np.take_along_axis(dist, part, axis=2), axis=2), axis=2)
            else:
                order = np.argsort(dist, axis=2, kind="stable")[:, :, :k]
            rows = np.arange(p.shape[0])[:, None, None], diag[None, :, None]
            where = np.concatenate([where[..., None], rel[rows[0], rows[1], order]], axis=2)
            heads = np.exp(1j * p[..., 2])
            facing = np.concatenate([facing[..., None], heads[rows[0], order] * back[..., None]], axis=2)
        else:
            where, facing = where[..., None], facing[..., None]
        feats = np.stack([where.real, where.imag, facing.imag, facing.real], axis=-1)
        return feats[:, :, 0], feats[:, :, 1:]
