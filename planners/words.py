"""The six Dubins words in closed form, for one query (pure ``math``, no numpy).

Every formula works in the start's frame with unit turning radius: the start is
``(0, 0, 0)`` and the goal ``(X, Y, b)``. A word is returned as three non-negative
numbers ``(t, p, q)``: the first and last arc angles and, in the middle, the straight's
length (CSC) or the middle arc's angle (CCC). Its length is ``t + p + q`` radii.

Tolerances (``SNAP = 1e-10``, in radians and in radii): outer arc angles within SNAP of
0 or 2*pi are snapped to 0 (so no path is a full loop too long); circle-centre distances
within SNAP of 0 are coincident circles (goal on a turning circle: a pure arc), and within
SNAP of 2 (inner tangent: the straight is 0) or 4 (CCC) are tangent. A goal within
``STRAIGHT_SNAP = 1e-12`` (relative) of the start's heading
line, facing the same way, is straight ahead. A relative heading within SNAP of 0 or
2*pi is 0, and a goal within SNAP of the start's position is at it.
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi
SNAP = 1e-10
STRAIGHT_SNAP = 1e-12

CSC_LABELS = ("LSL", "RSR", "LSR", "RSL")
CCC_LABELS = ("LRL+", "LRL-", "RLR+", "RLR-")
LABELS = CSC_LABELS + CCC_LABELS


def mod2pi(a: float) -> float:
    """``a`` modulo 2*pi in ``[0, 2*pi)``, snapped to 0 within SNAP of 0 or 2*pi."""
    a = a % TWO_PI
    if a < SNAP or a > TWO_PI - SNAP:
        return 0.0
    return a


def _mod_middle(a: float) -> float:
    # A CCC middle arc close to 2*pi is a real near-loop, so only snap at 0.
    a = a % TWO_PI
    return 0.0 if a < SNAP else a


def relative(start, goal, radius: float):
    """The goal in the start's frame, scaled to unit radius: ``(X, Y, b)`` with b in [0, 2*pi)."""
    dx = (goal[0] - start[0]) / radius
    dy = (goal[1] - start[1]) / radius
    c = math.cos(start[2])
    s = math.sin(start[2])
    X, Y = c * dx + s * dy, -s * dx + c * dy
    # canonical within SNAP, the same way for a pair and its mirror image: the heading
    # difference is taken in [-pi, pi] first, where a small one keeps its precision
    b = math.remainder(goal[2] - start[2], TWO_PI)
    b = 0.0 if abs(b) < SNAP else b % TWO_PI
    if math.hypot(X, Y) < SNAP:
        X = Y = 0.0
    return X, Y, b


def _csc_same(vx: float, vy: float, b: float, left: bool):
    d = math.hypot(vx, vy)
    if d < SNAP:  # the goal lies on the start's turning circle
        return (mod2pi(b) if left else mod2pi(-b), 0.0, 0.0)
    psi = math.atan2(vy, vx)
    if left:
        return (mod2pi(psi), d, mod2pi(b - psi))
    return (mod2pi(-psi), d, mod2pi(psi - b))


def _csc_cross(vx: float, vy: float, b: float, left_first: bool):
    d = math.hypot(vx, vy)
    if d < 2.0 - SNAP:
        return None
    # within SNAP of tangency the straight is 0: sqrt would turn the rounding of d into a
    # straight of ~1e-8 and an arbitrary extra segment
    p = 0.0 if d < 2.0 + SNAP else math.sqrt(d * d - 4.0)
    if left_first:
        psi = math.atan2(vy, vx) + math.atan2(2.0, p)
        return (mod2pi(psi), p, mod2pi(psi - b))
    psi = math.atan2(vy, vx) - math.atan2(2.0, p)
    return (mod2pi(-psi), p, mod2pi(b - psi))


def _ccc(c1x, c1y, c2x, c2y, b: float, left_outer: bool):
    """Both CCC solutions (sign +1 and -1 of the middle circle's offset), or Nones."""
    vx = c2x - c1x
    vy = c2y - c1y
    d = math.hypot(vx, vy)
    if d > 4.0 + SNAP:
        return None, None
    if d < SNAP:  # coincident outer circles: pure arc, or arc plus a loop of the middle circle
        t = mod2pi(b) if left_outer else mod2pi(-b)
        return (t, 0.0, 0.0), (t, TWO_PI, 0.0)
    h = math.sqrt(max(4.0 - 0.25 * d * d, 0.0)) / d
    out = []
    for sign in (1.0, -1.0):
        mx = c1x + 0.5 * vx - sign * h * vy
        my = c1y + 0.5 * vy + sign * h * vx
        u1x, u1y = 0.5 * (mx - c1x), 0.5 * (my - c1y)
        u2x, u2y = 0.5 * (mx - c2x), 0.5 * (my - c2y)
        if left_outer:
            psi1 = math.atan2(u1x, -u1y)
            psi2 = math.atan2(u2x, -u2y)
            out.append((mod2pi(psi1), _mod_middle(psi1 - psi2), mod2pi(b - psi2)))
        else:
            psi1 = math.atan2(-u1x, u1y)
            psi2 = math.atan2(-u2x, u2y)
            out.append((mod2pi(-psi1), _mod_middle(psi2 - psi1), mod2pi(psi2 - b)))
    return out[0], out[1]


def word_params(X: float, Y: float, b: float) -> dict:
    """All eight candidates ``{label: (t, p, q) or None}`` for the normalised goal ``(X, Y, b)``.

    Labels: ``LSL RSR LSR RSL`` and the two solutions of each CCC word, ``LRL+ LRL- RLR+
    RLR-`` (the sign of the middle circle's offset; which one is shorter varies).
    """
    sb = math.sin(b)
    cb = math.cos(b)
    if X > 0.0 and abs(Y) <= STRAIGHT_SNAP * max(1.0, X) and (b < SNAP or b > TWO_PI - SNAP):
        # Goal straight ahead: at tiny distances the rounding of the input coordinates
        # would otherwise tilt the straight and turn S into a loop or an LR wiggle.
        sb, cb, b, Y = 0.0, 1.0, 0.0, 0.0
    # goal turning-circle centres; the start's are (0, 1) left and (0, -1) right
    glx, gly = X - sb, Y + cb
    grx, gry = X + sb, Y - cb
    lrl = _ccc(0.0, 1.0, glx, gly, b, True)
    rlr = _ccc(0.0, -1.0, grx, gry, b, False)
    return {
        "LSL": _csc_same(glx, gly - 1.0, b, True),
        "RSR": _csc_same(grx, gry + 1.0, b, False),
        "LSR": _csc_cross(grx, gry - 1.0, b, True),
        "RSL": _csc_cross(glx, gly + 1.0, b, False),
        "LRL+": lrl[0],
        "LRL-": lrl[1],
        "RLR+": rlr[0],
        "RLR-": rlr[1],
    }


def centre_distances(X: float, Y: float, b: float):
    """Distances (in radii) between the right centres and between the left centres of start and goal."""
    sb = math.sin(b)
    cb = math.cos(b)
    return math.hypot(X + sb, Y - cb + 1.0), math.hypot(X - sb, Y + cb - 1.0)
