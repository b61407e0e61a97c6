"""Constant-speed, constant-curvature motion: the arc step, the heading wrap and the step schedule.

Every pose update of the package is this step: a vehicle that flies an arc length ``ds``
while its heading turns by ``2 h`` moves along the chord ``ds sin(h) / h`` in the mean
heading ``theta + h`` (:func:`arc_step`). The chord form stays exact for tiny and for
huge coordinates alike and needs no special case at zero curvature. Paths
(:mod:`planners.path`), the environments' integrator (``dubins_env.sim.fleet``) and the
oracle's rollout (``dubins_env.baselines.control``, through :func:`arc_rollout`) all call
it, so the env flies exactly what a planner computes. A path's straight segments are :func:`straight_step`, ``x + ds cos
theta``: the chord form at ``h = 0`` is that to rounding only (``(ds sin t) / t`` rounds
twice, and differs from ``ds`` in the last bit for about a quarter of all ``ds``).

Headings (radians) are wrapped to ``[-pi, pi)``, one range for the whole package:

- :func:`wrap_angle` (a number) and :func:`wrap_exact` (an array, the same doubles) are
  exact: the IEEE remainder by 2 pi, ``+pi`` sent to ``-pi``; an angle already in
  ``(-pi, pi)`` is returned unchanged, to the bit;
- :func:`wrap_angles` (arrays) is the environments' wrap, ``remainder(theta + pi, 2 pi) -
  pi``: cheaper, and it rounds: an angle in ``(-pi, pi)`` loses the bits below those of
  ``theta + pi``, and one less than half an ulp of 2 pi below ``-pi`` (or below ``-pi``
  plus a multiple of 2 pi) comes out as ``+pi``. The environments' results are defined by
  this arithmetic, so it is kept exactly as the env has always computed it.

An episode of duration ``T`` flown in steps of ``dt`` has :func:`step_count` steps; step
``k < K`` ends at ``k dt`` and the last one at ``T`` exactly (:func:`step_durations`).
"""

from __future__ import annotations

import math
import struct
from typing import Any, Tuple, Union

import numpy as np

from .constants import TWO_PI

Real = Union[float, np.ndarray]  # a number, or an array of them (broadcasting)

FOLD = 1e-9  # a last step shorter than FOLD * dt is folded into the one before
MAX_STEPS = 10**9  # steps an episode may take; step times are k * dt, exact far beyond this
_ULPS = 8.0 * 2.0**-52  # 8 ulp, relative
_TINY = 1e-300  # stands in for a zero half-turn: sin(x) / x is then exactly 1
SMALL = 256  # arrays up to which one costly call beats a few cheap passes that avoid it (wrap_angles)


def wrap_angle(theta: float) -> float:
    """``theta`` (radians) wrapped to ``[-pi, pi)``, exactly: the IEEE remainder by 2 pi
    (``math.remainder``, no rounding), with ``+pi`` sent to ``-pi``."""
    wrapped = math.remainder(theta, TWO_PI)
    return -math.pi if wrapped == math.pi else wrapped


def _split(x: float):
    """``x = hi + lo`` exactly, ``hi`` with the top 26 of the 53 significant bits of ``x``
    (the low 27 cleared), ``lo`` with at most 27."""
    bits = struct.unpack("<q", struct.pack("<d", x))[0] & ~((1 << 27) - 1)
    hi = struct.unpack("<d", struct.pack("<q", bits))[0]
    return hi, x - hi


# n * _TWO_PI_HI (26 bits) and n * _TWO_PI_LO (27 bits) are exact for integers |n| < 2**26,
# so theta - n * 2 pi is computed without rounding (see wrap_exact)
_TWO_PI_HI, _TWO_PI_LO = _split(TWO_PI)
_EXACT_BELOW = 2.0**25 * TWO_PI  # |theta| (radians) up to which wrap_exact's n stays below 2**26


def wrap_exact(theta: np.ndarray) -> np.ndarray:
    """:func:`wrap_angle` of every entry of ``theta`` (radians; a new float array of its
    shape), the same doubles, computed in array passes.

    ``theta - n 2 pi`` with ``n`` the nearest integer to ``theta / 2 pi``, computed exactly:
    ``n 2 pi`` is split into two exact products, and ``theta - n hi`` is exact because
    both are within a factor 2 of each other (Sterbenz); the rounded ``n`` of a ``theta``
    a hair from a half turn can be one off, which leaves the result a hair past ``+-pi``,
    and one exact subtraction of 2 pi brings it back. A zero takes the sign of ``theta``,
    as the IEEE remainder's does. Beyond ``|theta| = 2**25 * 2 pi`` (and for inf and NaN)
    the entries go through :func:`wrap_angle` one by one."""
    theta = np.array(theta, dtype=float)
    flat = theta.reshape(-1)
    with np.errstate(invalid="ignore"):  # inf - inf: those entries are done one by one below
        n = np.rint(flat / TWO_PI)
        wrapped = flat - n * _TWO_PI_HI
        wrapped -= n * _TWO_PI_LO
    # masked, not by adding a multiple of 2 pi that may be 0: that would turn -0.0 into 0.0
    over = wrapped > math.pi  # the rounded n was one off
    wrapped[over] -= TWO_PI
    under = wrapped < -math.pi
    wrapped[under] += TWO_PI
    zero = wrapped == 0.0
    wrapped[zero] = np.copysign(0.0, flat[zero])
    wrapped[wrapped == math.pi] = -math.pi
    far = ~(np.abs(flat) <= _EXACT_BELOW)  # and inf, NaN
    if far.any():
        wrapped[far] = [wrap_angle(v) for v in flat[far].tolist()]
    return wrapped.reshape(theta.shape)


def wrap_angles(theta: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[-pi, pi)``: ``remainder(theta + pi, 2 pi) - pi``, the remainder
    taken only where ``theta + pi`` is outside ``[0, 2 pi)`` (inside, it is the identity,
    and it costs ten simple passes).

    The environments' wrap, to the bit (see the module docstring for how it rounds: it
    is not :func:`wrap_exact`)."""
    if np.size(theta) < SMALL:  # on a few angles, the passes cost more than the remainder
        return np.remainder(theta + math.pi, TWO_PI) - math.pi
    shifted = np.add(theta, math.pi)
    outside = (shifted < 0.0) | (shifted >= TWO_PI)
    if np.count_nonzero(outside):
        shifted[outside] = np.remainder(shifted[outside], TWO_PI)
    shifted -= math.pi
    return shifted


def straight_step(x: Real, y: Real, theta: float, ds: Real) -> Tuple[Any, Any, Any]:
    """The step along a straight: ``ds`` (distance, a number or an array) from ``(x, y)``
    in the heading ``theta`` (radians, a number). Returns ``(x, y, theta)``."""
    return x + ds * math.cos(theta), y + ds * math.sin(theta), theta


def advance(x: float, y: float, theta: float, kind: str, length: float, radius: float) -> Tuple[float, float, float]:
    """Move the pose ``(x, y, theta)`` along one segment ``(kind, length, radius)``: ``"L"``,
    ``"R"`` (arcs of ``radius``) or ``"S"`` (:func:`straight_step`). Returns ``(x, y,
    theta)``, an arc's heading wrapped to ``[-pi, pi)`` (a straight's is left as given).
    The scalar form of :func:`arc_step`."""
    if kind == "S":
        return straight_step(x, y, theta, length)
    half = 0.5 * length / radius
    if kind == "R":
        half = -half
    chord = length * math.sin(half) / half if half != 0.0 else length
    mid = theta + half
    return x + chord * math.cos(mid), y + chord * math.sin(mid), wrap_angle(mid + half)


def chord(ds: Real, half: Real) -> np.ndarray:
    """Length of the chord of an arc of length ``ds`` whose heading turns by ``2 half``:
    ``ds sin(half) / half`` (arrays, broadcasting); for a straight (``half = 0``) that is
    ``ds`` to rounding (``(ds sin t) / t`` with ``t = 1e-300``, not always ``ds`` to the
    bit)."""
    safe = np.where(half == 0.0, _TINY, half)
    return ds * np.sin(safe) / safe


def arc_step(x: Real, y: Real, theta: Real, ds: Real, half: Real) -> Tuple[Any, Any, Any]:
    """The arc step on arrays (broadcasting): arc length ``ds``, half the heading change
    ``half`` (radians, positive to the left). Returns ``(x, y, theta)``; the heading is not
    wrapped."""
    chord_ = chord(ds, half)
    mid = theta + half
    return x + chord_ * np.cos(mid), y + chord_ * np.sin(mid), mid + half


def arc_rollout(
    x: float, y: float, theta: float, ds: np.ndarray, phi: np.ndarray
) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A flight of ``m`` arc steps from ``(x, y, theta)`` at once: step ``k`` flies arc
    length ``ds[k]`` (distance) turning by ``phi[k]`` (radians, positive to the left).

    Returns ``(z, heading, chords, mid)``: positions ``x + i y`` and headings (not wrapped)
    before every step and at the end (m + 1,), and per step the chord length and the mean
    heading (m,). Step ``k`` moves by ``chords[k] exp(i mid[k])``, as :func:`arc_step`; the
    positions are its running sum, so they agree with stepping one at a time to rounding."""
    heading = float(theta) + np.concatenate([[0.0], np.cumsum(phi)])
    chords = chord(ds, 0.5 * phi)
    mid = heading[:-1] + 0.5 * phi
    z = complex(x, y) + np.concatenate([[0.0], np.cumsum(chords * np.exp(1j * mid))])
    return z, heading, chords, mid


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
        raise ValueError(
            f"an episode of T = {arrival_time:.6g} at dt = {dt:.6g} would take {ratio:.3g} steps; "
            f"at most {MAX_STEPS:.0e} are supported: raise dt or lower T"
        )
    # T / dt of T = k dt is k to a few ulps of k: beyond 2**24 steps those exceed FOLD
    return max(1, math.ceil(ratio - max(FOLD, _ULPS * ratio)))


def last_duration(arrival_time: Real, dt: Real, total_steps: Real) -> Any:
    """How long the last of ``total_steps`` steps lasts: what is left to ``T`` (arrays or scalars)."""
    return np.maximum(arrival_time - (total_steps - 1) * dt, 0.0)


def step_durations(arrival_time: float, dt: float, done: int = 0) -> np.ndarray:
    """The durations of the steps of an episode of ``T = arrival_time`` from step ``done`` on."""
    total = step_count(arrival_time, dt)
    durations = np.full(max(total - int(done), 0), float(dt))
    if len(durations):
        durations[-1] = last_duration(float(arrival_time), float(dt), total)
    return durations
