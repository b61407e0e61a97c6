"""Turning paths into per-step turn commands, as the environments fly them.

A vehicle takes one constant turn command ``u`` in [-1, 1] a step (``u = 1``: full left,
curvature ``1 / r``), so step ``k`` of duration ``dt_k`` flies an arc of length
``ds_k = v dt_k`` turning by ``phi_k = ds_k u_k / r`` (:mod:`planners.kinematics`). A
path's switches fall inside steps, so the commands of a path (:func:`turn_command`) miss
its end by ``O(ds^2)`` per switch; :func:`shoot` corrects the commands of a whole flight
jointly so that it ends on a target pose.
"""

from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np

from planners import Path
from planners.kinematics import arc_rollout, wrap_angles

SERIES_BELOW = 0.1  # |half turn| below which the chord's derivative is taken from its series
_SERIES = (-1.0 / 6.0, 1.0 / 60.0, -1.0 / 1680.0, 1.0 / 90720.0)  # d(sin h / h)/dh / 2, in h, h^3, h^5, h^7


def turn_command(path: Path, ds: float) -> float:
    """The constant turn command in [-1, 1] whose arc of length ``ds`` turns as much as the
    first ``ds`` of ``path`` does (so the heading after the step is the path's)."""
    if ds <= 0.0:
        return 0.0
    left = ds
    turn = 0.0
    for seg in path.segments:
        if left <= 0.0:
            break
        part = min(seg.length, left)
        if seg.kind != "S":
            turn += (part if seg.kind == "L" else -part) / seg.radius
        left -= part
    return float(np.clip(turn * path.radius / ds, -1.0, 1.0))


def rollout(pose: Sequence[float], speed: float, radius: float, commands: np.ndarray, durations: np.ndarray) -> tuple:
    """Fly ``commands`` (m,) for ``durations`` (m,) from ``pose``, as the env does.

    Returns ``(z, theta, ds, phi, chords, mid)``: positions ``x + i y`` and headings (not
    wrapped) before every step and at the end (m + 1,), and per step the arc length, the
    turn, the chord length and the mean heading (m,). Step k moves by
    ``chords[k] exp(i mid[k])``; the sum is a ``cumsum``.
    """
    ds = speed * np.asarray(durations, dtype=float)
    phi = ds * np.asarray(commands, dtype=float) / radius
    z, theta, chords, mid = arc_rollout(float(pose[0]), float(pose[1]), float(pose[2]), ds, phi)
    return z, theta, ds, phi, chords, mid


def chord_derivative(ds: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """d chord / d phi of a step's chord ``ds sin(h) / h`` (``h = phi / 2``).

    That is ``ds (h cos h - sin h) / (2 h^2)``, which cancels catastrophically for small
    ``h`` (both terms ~h, their difference ~h^3); below ``SERIES_BELOW`` the series
    ``ds (-h/6 + h^3/60 - h^5/1680 + h^7/90720)`` is used instead (truncation < 1e-16 ds).
    """
    h = 0.5 * np.asarray(phi, dtype=float)
    small = np.abs(h) < SERIES_BELOW
    h2 = h * h
    series = h * (_SERIES[0] + h2 * (_SERIES[1] + h2 * (_SERIES[2] + h2 * _SERIES[3])))
    safe = np.where(small, 1.0, h)
    exact = (safe * np.cos(safe) - np.sin(safe)) / (2.0 * safe * safe)
    return ds * np.where(small, series, exact)


def end_jacobian(z: np.ndarray, ds: np.ndarray, phi: np.ndarray, chords: np.ndarray, mid: np.ndarray) -> np.ndarray:
    """d(end position)/d(phi_k) as complex numbers (m,), for a rollout's arrays.

    Turning step k by d phi changes its own chord (length and direction: it runs along the
    mean heading, which turns by d phi / 2) and turns the whole rest of the flight, from
    the end of step k, about that point: ``i (z_end - z_{k+1})``.
    """
    own = (chord_derivative(ds, phi) + 0.5j * chords) * np.exp(1j * mid)
    return own + 1j * (z[-1] - z[1:])


def shoot(
    pose: Sequence[float],
    target: Sequence[float],
    v: float,
    r: float,
    durations: np.ndarray,
    guess: np.ndarray,
    iterations: int = 20,
) -> Tuple[np.ndarray, float]:
    """Commands (m,) in [-1, 1] for the next m steps that end as close as possible to ``target``.

    Projected Gauss-Newton with minimum-norm steps on three residuals (x, y, and ``r``
    times the wrapped heading error): the Jacobian is analytic (:func:`end_jacobian`; the
    heading moves by ``ds_k / r`` per unit of ``u_k``), commands at a bound that the
    gradient pushes outward are frozen, and a step is halved (down to 0.1) until the
    residual drops. Returns ``(commands, residual norm)``.
    """
    u = np.clip(np.asarray(guess, dtype=float), -1.0, 1.0)
    tz = complex(target[0], target[1])

    def residual(z, theta):
        dth = wrap_angles(theta[-1] - target[2])
        return np.array([(z[-1] - tz).real, (z[-1] - tz).imag, r * dth])

    z, theta, ds, phi, chords, mid = rollout(pose, v, r, u, durations)
    res = residual(z, theta)
    best_u, best = u, float(np.linalg.norm(res))
    for _ in range(iterations):
        if best < 1e-12 * max(1.0, r):
            break
        dz = end_jacobian(z, ds, phi, chords, mid)
        dphi_du = ds / r
        jac = np.vstack([dz.real * dphi_du, dz.imag * dphi_du, r * dphi_du])  # (3, m)
        grad = jac.T @ res
        free = ~(((u >= 1.0) & (grad < 0)) | ((u <= -1.0) & (grad > 0)))
        jf = jac[:, free]
        if jf.shape[1] == 0:
            break
        try:
            step = -jf.T @ np.linalg.solve(jf @ jf.T + 1e-14 * np.eye(3), res)
        except np.linalg.LinAlgError:  # fewer than three free commands and large steps: rank deficient
            step = -np.linalg.lstsq(jf, res, rcond=None)[0]
        for scale in (1.0, 0.5, 0.25, 0.1):
            cand = u.copy()
            cand[free] = np.clip(u[free] + scale * step, -1.0, 1.0)
            z2, th2, ds, phi2, chords2, mid2 = rollout(pose, v, r, cand, durations)
            res2 = residual(z2, th2)
            err = float(np.linalg.norm(res2))
            if err < best:
                best_u, best, u = cand, err, cand
                z, theta, phi, chords, mid, res = z2, th2, phi2, chords2, mid2, res2
                break
        else:
            break
    return best_u, best
