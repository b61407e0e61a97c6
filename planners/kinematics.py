"""Constant-speed, constant-curvature motion: the one arc step and the step schedule.

Every pose update of the package is this step: a vehicle that flies an arc length ``ds``
while its heading turns by ``2 h`` moves along the chord ``ds sin(h) / h`` in the mean
heading ``theta + h`` (a straight when ``h = 0``). The chord form stays exact for tiny and
for huge coordinates alike and needs no special case at zero curvature. Paths
(:mod:`planners.path`), the environments' integrator (``dubins_env.core``) and the
oracle's rollout (``dubins_env.control``) all call it, so the env flies exactly what a
planner computes.

An episode of duration ``T`` flown in steps of ``dt`` has :func:`step_count` steps; step
``k < K`` ends at ``k dt`` and the last one at ``T`` exactly (:func:`step_durations`).
"""

from __future__ import annotations

import math

import numpy as np

from .pose import wrap_angle

FOLD = 1e-9  # a last step shorter than FOLD * dt is folded into the one before
MAX_STEPS = 10**9  # steps an episode may take; step times are k * dt, exact far beyond this
_ULPS = 8.0 * 2.0**-52  # 8 ulp, relative
_TINY = 1e-300  # stands in for a zero half-turn: sin(x) / x is then exactly 1


def advance(x: float, y: float, theta: float, kind: str, length: float, radius: float):
    """Move the pose ``(x, y, theta)`` along one segment ``(kind, length, radius)``: ``"L"``,
    ``"R"`` (arcs of ``radius``) or ``"S"``. Returns ``(x, y, theta)``, heading wrapped to
    ``[-pi, pi]``. The scalar form of :func:`arc_step`."""
    if kind == "S":
        return x + length * math.cos(theta), y + length * math.sin(theta), theta
    half = 0.5 * length / radius
    if kind == "R":
        half = -half
    chord = length * math.sin(half) / half if half != 0.0 else length
    mid = theta + half
    return x + chord * math.cos(mid), y + chord * math.sin(mid), wrap_angle(mid + half)


def chord(ds, half):
    """Length of the chord of an arc of length ``ds`` whose heading turns by ``2 half``:
    ``ds sin(half) / half``, exactly ``ds`` for a straight (arrays, broadcasting)."""
    safe = np.where(half == 0.0, _TINY, half)
    return ds * np.sin(safe) / safe


def arc_step(x, y, theta, ds, half):
    """The arc step on arrays (broadcasting): arc length ``ds``, half the heading change
    ``half`` (radians, positive to the left). Returns ``(x, y, theta)``; the heading is not
    wrapped."""
    chord_ = chord(ds, half)
    mid = theta + half
    return x + chord_ * np.cos(mid), y + chord_ * np.sin(mid), mid + half


def step_count(arrival_time: float, dt: float) -> int:
    """Steps of an episode that ends at ``arrival_time``: ``ceil(T / dt - fold)``, at least
    1, with ``fold = max(FOLD, 8 ulp(T / dt))`` (the rounding of ``T / dt`` when ``T`` is a
    multiple of ``dt``: it outgrows ``FOLD`` beyond 2**24 steps).

    Step ``k < K`` ends at ``k * dt``, the last at ``T`` exactly (it is shortened, or, when
    what is left after ``K - 1`` steps would exceed ``dt`` by at most ``fold * dt``, slightly
    lengthened). Raises ``ValueError`` beyond ``MAX_STEPS`` steps."""
    arrival_time, dt = float(arrival_time), float(dt)
    try:
        ratio = arrival_time / dt
    except OverflowError:  # a dt far below the float range of T
        ratio = math.inf
    if not ratio <= MAX_STEPS:
        raise ValueError(f"an episode of T = {arrival_time:.6g} at dt = {dt:.6g} would take {ratio:.3g} steps; "
                         f"at most {MAX_STEPS:.0e} are supported: raise dt or lower T")
    # T / dt of T = k dt is k to a few ulps of k: beyond 2**24 steps those exceed FOLD
    return max(1, math.ceil(ratio - max(FOLD, _ULPS * ratio)))


def last_duration(arrival_time, dt, total_steps):
    """How long the last of ``total_steps`` steps lasts: what is left to ``T`` (arrays or scalars)."""
    return np.maximum(arrival_time - (total_steps - 1) * dt, 0.0)


def step_durations(arrival_time: float, dt: float, done: int = 0) -> np.ndarray:
    """The durations of the steps of an episode of ``T = arrival_time`` from step ``done`` on."""
    total = step_count(arrival_time, dt)
    durations = np.full(max(total - int(done), 0), float(dt))
    if len(durations):
        durations[-1] = last_duration(float(arrival_time), float(dt), total)
    return durations
