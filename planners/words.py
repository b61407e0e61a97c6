"""The six Dubins words in closed form, for one query (pure ``math``, no numpy).

Every formula works in the start's frame with unit turning radius: the start is
``(0, 0, 0)`` and the goal ``(X, Y, b)``. A word is returned as three non-negative
numbers ``(t, p, q)``: the first and last arc angles and, in the middle, the straight's
length (CSC) or the middle arc's angle (CCC). Its length is ``t + p + q`` radii.

Tolerances (``SNAP = 1e-10``, in radians and in radii): outer arc angles within SNAP of
0 or 2*pi are snapped to 0 (so no path is a full loop too long); circle-centre distances
within SNAP of 0 are coincident circles (goal on a turning circle: a pure arc), and within
SNAP of 2 (inner tangent: the straight is 0) or 4 (CCC) are tangent; :func:`relative` moves
the goal (by less than SNAP radii, or 3 SNAP where two pairs are near tangent at once) to
make them exactly so, so that every word sees the same geometry. A goal within
``STRAIGHT_SNAP = 1e-12`` (relative) of the start's heading
line, facing the same way, is straight ahead. A relative heading within SNAP of 0 or
2*pi is 0, and a goal within SNAP of the start's position is at it.
"""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence, Tuple

from .constants import TWO_PI

SNAP = 1e-10
STRAIGHT_SNAP = 1e-12
# Unsnapped (``snap=0``), a word still exists this far (in radii) past where it is born: a
# few ulps of 2 and 4, the rounding of a centre distance computed from moved poses. Along
# the elongation's arc family a word whose circles touch (the distance has a minimum of 2
# or a maximum of 4 there) would otherwise blink out at the touching point, where the
# family's length is continuous and its root can lie (pairs with centres exactly 4 apart).
BIRTH = 1e-14

CSC_LABELS = ("LSL", "RSR", "LSR", "RSL")
CCC_LABELS = ("LRL+", "LRL-", "RLR+", "RLR-")
LABELS = CSC_LABELS + CCC_LABELS


def mod2pi(a: float, snap: float = SNAP) -> float:
    """``a`` modulo 2*pi in ``[0, 2*pi)``, snapped to 0 within ``snap`` of 0 or 2*pi."""
    a = a % TWO_PI
    if a < snap or a > TWO_PI - snap:
        return 0.0
    return a


def _mod_middle(a: float, snap: float) -> float:
    # A CCC middle arc close to 2*pi is a real near-loop, so only snap at 0.
    a = a % TWO_PI
    return 0.0 if a < snap else a


def relative(
    start: Sequence[float], goal: Sequence[float], radius: float, snap: float = SNAP
) -> Tuple[float, float, float]:
    """The goal in the start's frame, scaled to unit radius: ``(X, Y, b)`` with b in [0, 2*pi).

    ``snap=0`` gives the raw geometry, for root finding that needs every length to vary
    continuously (see :func:`word_params`)."""
    return _canonical(*_frame(start, goal, radius), snap)


def _frame(start: Sequence[float], goal: Sequence[float], radius: float) -> Tuple[float, float, float]:
    """The goal in the start's frame at unit radius, the heading difference in [-pi, pi]."""
    dx = (goal[0] - start[0]) / radius
    dy = (goal[1] - start[1]) / radius
    c = math.cos(start[2])
    s = math.sin(start[2])
    # the heading difference is taken in [-pi, pi] first, where a small one keeps its
    # precision: canonical within SNAP, the same way for a pair and its mirror image
    return c * dx + s * dy, -s * dx + c * dy, math.remainder(goal[2] - start[2], TWO_PI)


def _canonical(X: float, Y: float, b: float, snap: float) -> Tuple[float, float, float]:
    b = 0.0 if abs(b) < snap else b % TWO_PI
    if snap == 0.0:
        return X, Y, b
    if math.hypot(X, Y) < snap:
        X = Y = 0.0
        return X, Y, b
    return (*snap_centres(X, Y, b), b)


def canonical_goal(start: Sequence[float], goal: Sequence[float], radius: float) -> Sequence[float]:
    """The goal as :func:`relative` sees it, back in world coordinates: ``goal`` itself
    unless a snap moved it (by less than 3 SNAP radii, or SNAP rad in heading)."""
    frame = _frame(start, goal, radius)
    X, Y, b = _canonical(*frame, SNAP)
    if (X, Y, b) == _canonical(*frame, 0.0):
        return goal
    c = math.cos(start[2])
    s = math.sin(start[2])
    turn = math.remainder(b - (goal[2] - start[2]), TWO_PI)
    return (start[0] + radius * (c * X - s * Y), start[1] + radius * (s * X + c * Y), goal[2] + turn)


# (start circle, goal circle, distance of their centres where words are born or die):
# tangent circles (LSR, RSL: straight 0; an LR or RL path), coincident circles (the goal
# on a turning circle) and centres 4 apart (LRL, RLR: middle circle tangent to both).
CENTRE_WINDOW = (
    SNAP + 1e-14
)  # radii: centre distances this near 0, 2 or 4 are snapped (a few ulps of 4 wider than SNAP)
CENTRE_SNAPS = (("L", "R", 2.0), ("R", "L", 2.0), ("L", "L", 0.0), ("R", "R", 0.0), ("L", "L", 4.0), ("R", "R", 4.0))


def snap_centres(X: float, Y: float, b: float) -> Tuple[float, float]:
    """The goal position moved (by less than SNAP; 3 SNAP when two pairs are near tangent)
    so that a pair of turning circles whose centre distance is within SNAP of 0, 2 or 4 is
    exactly there.

    Each word snaps its own degenerate case, but the others would still see the circles
    overlap by a hair: a pair 1e-11 inside tangency had its LR path (LSR, straight
    snapped to 0) while RLR, a near-loop that the exact geometry makes a loop, set l1 and
    closed the gap of the feasible set. Moving the goal itself gives every word, and every
    region test, the same geometry.
    """
    sb = math.sin(b)
    cb = math.cos(b)
    X, Y = _project_each(X, Y, sb, cb)
    near = _near_tangencies(X, Y, sb, cb)
    if near:  # the projections undid each other
        joint = _snap_jointly(X, Y, sb, cb, near[:2])
        if joint is not None:
            X, Y = _project_each(*joint, sb, cb)
    return X, Y


def _project_each(X: float, Y: float, sb: float, cb: float) -> Tuple[float, float]:
    """The goal position projected onto each near pair's exact distance in turn."""
    for start_side, goal_side, distance in CENTRE_SNAPS:
        vx, vy = centre_offset(X, Y, sb, cb, start_side, goal_side)
        d = math.sqrt(vx * vx + vy * vy)  # as planners.batch does: the move is the same to the bit
        if (start_side, goal_side, distance) == ("L", "L", 0.0) and _right_is_nearer(X, Y, sb, cb, d):
            continue
        # a hair wider than the words' own windows, so no word snaps what was not moved
        if d != distance and abs(d - distance) <= CENTRE_WINDOW:
            k = -1.0 if distance == 0.0 else (distance - d) / d
            X += k * vx
            Y += k * vy
    return X, Y


def _right_is_nearer(X, Y, sb, cb, left):
    """Whether the goal is to go onto the start's right circle rather than its left one
    (``left``: the left centres' distance): the nearer one, on a tie the shorter arc. A goal
    ~SNAP from both (nearly at the start, heading ~SNAP off) went onto the left one first,
    so a pair and its mirror image had different sets (an arc of 1e-10, a loop)."""
    vx, vy = centre_offset(X, Y, sb, cb, "R", "R")
    right = math.sqrt(vx * vx + vy * vy)
    return right < left or (right == left and sb < 0.0)


def centre_offset(
    X: Any, Y: Any, sb: Any, cb: Any, start_side: str, goal_side: str
) -> Tuple[Any, Any]:  # numbers or arrays
    """The goal's ``goal_side`` turning centre minus the start's ``start_side`` one (``"L"``
    or ``"R"``): ``(vx, vy)`` in radii, for the goal ``(X, Y)`` (radii, the start's frame)
    with heading ``b`` given as ``sb = sin(b)``, ``cb = cos(b)``. Numbers or arrays
    (:mod:`planners.batch` rounds its offsets the same way)."""
    sy = 1.0 if start_side == "L" else -1.0
    return (X - sb, Y + cb - sy) if goal_side == "L" else (X + sb, Y - cb - sy)


def _near_tangencies(X, Y, sb, cb):
    """The centre pairs 2 or 4 apart to within the window (exactly or not), when there are
    two or more, one of them is not exact and no pair is near coincident (that fixes the
    goal position by itself); else ``[]``."""
    near, exact = [], True
    for start_side, goal_side, distance in CENTRE_SNAPS:
        vx, vy = centre_offset(X, Y, sb, cb, start_side, goal_side)
        d = math.sqrt(vx * vx + vy * vy)
        if abs(d - distance) <= CENTRE_WINDOW:
            if distance == 0.0:
                return []
            near.append((start_side, goal_side, distance))
            exact = exact and d == distance
    return [] if exact or len(near) < 2 else near


def _snap_jointly(X: float, Y: float, sb: float, cb: float, pairs: Sequence) -> Optional[Tuple[float, float]]:
    """The goal position moved so that two near tangencies ``pairs`` are both exact.

    Projecting onto one and then the other undoes the first when their centre lines are
    close to parallel (both cross pairs near tangent: a goal ~1e-11 off one tangency was
    left there, the words disagreed, and a first interval of 1e-10 could not be flown):
    two Newton steps on both distance equations at once (the error, ~1e-10, squares to
    nothing). ``None`` when the centre lines are within 1e-3 rad of parallel or the move
    would be longer than 2 SNAP: the projections are then left as they are.
    """
    X0, Y0 = X, Y
    for _ in range(2):
        rows = []
        for start_side, goal_side, distance in pairs:
            vx, vy = centre_offset(X, Y, sb, cb, start_side, goal_side)
            d = math.sqrt(vx * vx + vy * vy)
            rows.append((vx / d, vy / d, distance - d))
        (ax, ay, fa), (bx, by, fb) = rows
        det = ax * by - ay * bx
        if abs(det) < 1e-3:
            return None
        X += (fa * by - fb * ay) / det
        Y += (ax * fb - bx * fa) / det
    return (X, Y) if math.hypot(X - X0, Y - Y0) <= 2.0 * SNAP else None


def _csc_same(vx: float, vy: float, b: float, left: bool, snap: float):
    d = math.hypot(vx, vy)
    if d < snap or d == 0.0:  # the goal lies on the start's turning circle
        return (mod2pi(b, snap) if left else mod2pi(-b, snap), 0.0, 0.0)
    psi = math.atan2(vy, vx)
    if left:
        return (mod2pi(psi, snap), d, mod2pi(b - psi, snap))
    return (mod2pi(-psi, snap), d, mod2pi(psi - b, snap))


def _csc_cross(vx: float, vy: float, b: float, left_first: bool, snap: float):
    d = math.hypot(vx, vy)
    if d < 2.0 - max(snap, BIRTH):
        return None
    # within SNAP of tangency the straight is 0: sqrt would turn the rounding of d into a
    # straight of ~1e-8 and an arbitrary extra segment
    p = 0.0 if d < 2.0 + snap else math.sqrt(max(d * d - 4.0, 0.0))
    if left_first:
        psi = math.atan2(vy, vx) + math.atan2(2.0, p)
        return (mod2pi(psi, snap), p, mod2pi(psi - b, snap))
    psi = math.atan2(vy, vx) - math.atan2(2.0, p)
    return (mod2pi(-psi, snap), p, mod2pi(b - psi, snap))


def _ccc(c1x, c1y, c2x, c2y, b: float, left_outer: bool, snap: float):
    """Both CCC solutions (sign +1 and -1 of the middle circle's offset), or Nones."""
    vx = c2x - c1x
    vy = c2y - c1y
    d = math.hypot(vx, vy)
    if d > 4.0 + max(snap, BIRTH):
        return None, None
    if d < snap or d == 0.0:  # coincident outer circles: pure arc, or arc plus a loop of the middle circle
        t = mod2pi(b, snap) if left_outer else mod2pi(-b, snap)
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
            out.append((mod2pi(psi1, snap), _mod_middle(psi1 - psi2, snap), mod2pi(b - psi2, snap)))
        else:
            psi1 = math.atan2(-u1x, u1y)
            psi2 = math.atan2(-u2x, u2y)
            out.append((mod2pi(-psi1, snap), _mod_middle(psi2 - psi1, snap), mod2pi(psi2 - b, snap)))
    return out[0], out[1]


def word_params(X: float, Y: float, b: float, snap: float = SNAP) -> dict:
    """All eight candidates ``{label: (t, p, q) or None}`` for the normalised goal ``(X, Y, b)``.

    Labels: ``LSL RSR LSR RSL`` and the two solutions of each CCC word, ``LRL+ LRL- RLR+
    RLR-`` (the sign of the middle circle's offset; which one is shorter varies).
    With ``snap=0`` nothing is snapped: arcs of 1e-11 stay 1e-11 instead of 0, so along a
    family of goals every length changes continuously up to where a word is born or dies
    (the elongation's root finding needs that to reach a length to 1e-12).
    """
    sb = math.sin(b)
    cb = math.cos(b)
    if snap and X > 0.0 and abs(Y) <= STRAIGHT_SNAP * max(1.0, X) and (b < snap or b > TWO_PI - snap):
        # Goal straight ahead: at tiny distances the rounding of the input coordinates
        # would otherwise tilt the straight and turn S into a loop or an LR wiggle.
        sb, cb, b, Y = 0.0, 1.0, 0.0, 0.0
    # goal turning-circle centres; the start's are (0, 1) left and (0, -1) right
    glx, gly = X - sb, Y + cb
    grx, gry = X + sb, Y - cb
    lrl = _ccc(0.0, 1.0, glx, gly, b, True, snap)
    rlr = _ccc(0.0, -1.0, grx, gry, b, False, snap)
    return {
        "LSL": _csc_same(glx, gly - 1.0, b, True, snap),
        "RSR": _csc_same(grx, gry + 1.0, b, False, snap),
        "LSR": _csc_cross(grx, gry - 1.0, b, True, snap),
        "RSL": _csc_cross(glx, gly + 1.0, b, False, snap),
        "LRL+": lrl[0],
        "LRL-": lrl[1],
        "RLR+": rlr[0],
        "RLR-": rlr[1],
    }


def word_param(label: str, X: float, Y: float, b: float, snap: float = SNAP) -> Optional[Tuple[float, float, float]]:
    """``word_params(X, Y, b, snap)[label]``, computing only that word (to the bit the same):
    the elongation's bisections ask for one word at many goals."""
    sb = math.sin(b)
    cb = math.cos(b)
    if snap and X > 0.0 and abs(Y) <= STRAIGHT_SNAP * max(1.0, X) and (b < snap or b > TWO_PI - snap):
        sb, cb, b, Y = 0.0, 1.0, 0.0, 0.0  # as word_params: the goal straight ahead
    glx, gly = X - sb, Y + cb
    grx, gry = X + sb, Y - cb
    if label == "LSL":
        return _csc_same(glx, gly - 1.0, b, True, snap)
    if label == "RSR":
        return _csc_same(grx, gry + 1.0, b, False, snap)
    if label == "LSR":
        return _csc_cross(grx, gry - 1.0, b, True, snap)
    if label == "RSL":
        return _csc_cross(glx, gly + 1.0, b, False, snap)
    if label in ("LRL+", "LRL-"):
        pair = _ccc(0.0, 1.0, glx, gly, b, True, snap)
    elif label in ("RLR+", "RLR-"):
        pair = _ccc(0.0, -1.0, grx, gry, b, False, snap)
    else:
        raise ValueError(f"label must be one of {LABELS}; got {label!r}")
    return pair[0] if label.endswith("+") else pair[1]


def centre_distances(X: float, Y: float, b: float) -> Tuple[float, float]:
    """Distances (in radii) between the right centres and between the left centres of start and goal."""
    sb = math.sin(b)
    cb = math.cos(b)
    return math.hypot(X + sb, Y - cb + 1.0), math.hypot(X - sb, Y + cb - 1.0)
