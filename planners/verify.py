"""An independent check of a path: integrates its segments with complex exponentials.

This shares no code with :class:`planners.Path`'s own evaluation, so a wrong closed form
in either shows up as a disagreement.
"""

from __future__ import annotations

import cmath
import math
from typing import Optional, Sequence

from .path import Path
from .pose import Pose, as_pose, check_length, check_radius, problem_scale

TOL = 1e-9  # relative to the problem's scale (positions, headings) or to the length


def verify_path(
    path: Path,
    start: Sequence[float],
    goal: Sequence[float],
    radius: float,
    length: Optional[float] = None,
) -> Pose:
    """Check that ``path`` is a curvature-bounded path from ``start`` to ``goal``.

    Checks: the path starts at ``start``; every arc radius is >= ``radius``; the
    integrated end lies on ``goal`` to ``1e-9 * scale`` in position (scale: the problem's,
    :func:`~planners.pose.problem_scale`, the largest of ``radius`` and the coordinates of
    ``start`` and ``goal``; not the path's length, so a long path is held to the same
    accuracy) and ``1e-9`` rad in heading; and, if
    ``length`` is given, the path length equals it to ``1e-9`` relative. Raises
    ``ValueError`` naming what is wrong; returns the integrated end pose.
    """
    if not isinstance(path, Path):
        raise ValueError(f"path must be a planners.Path; got {type(path).__name__}")
    s = as_pose(start, "start")
    g = as_pose(goal, "goal")
    r = check_radius(radius)
    scale = problem_scale(s, g, r)  # not the path's length: a long path must end as close
    tol = TOL * scale

    p0 = complex(path.start.x, path.start.y)
    if abs(p0 - complex(s.x, s.y)) > tol or abs(math.remainder(path.start.theta - s.theta, 2 * math.pi)) > TOL:
        raise ValueError(f"path starts at {tuple(path.start)}, not at start {tuple(s)}")

    z = p0
    heading = path.start.theta
    total = 0.0
    for i, seg in enumerate(path.segments):
        if seg.length < 0 or not math.isfinite(seg.length):
            raise ValueError(f"segment {i} has invalid length {seg.length!r}")
        total += seg.length
        if seg.kind == "S":
            z += seg.length * cmath.exp(1j * heading)
            continue
        if seg.kind not in ("L", "R"):
            raise ValueError(f"segment {i} has unknown kind {seg.kind!r}")
        if not seg.radius >= r * (1 - 1e-12):
            raise ValueError(f"segment {i} ({seg.kind}) has radius {seg.radius!r} below the turning radius {r!r}")
        kappa = (1.0 if seg.kind == "L" else -1.0) / seg.radius
        # position along a circle: z + (exp(i(h + k s)) - exp(i h)) / (i k)
        z += (cmath.exp(1j * (heading + kappa * seg.length)) - cmath.exp(1j * heading)) / (1j * kappa)
        heading += kappa * seg.length

    end = Pose(z.real, z.imag, math.remainder(heading, 2 * math.pi))
    miss = abs(z - complex(g.x, g.y))
    if miss > tol:
        raise ValueError(
            f"path ends at ({end.x!r}, {end.y!r}), {miss:.3g} from goal ({g.x!r}, {g.y!r}); allowed {tol:.3g}"
        )
    turn = abs(math.remainder(heading - g.theta, 2 * math.pi))
    if turn > TOL * max(1.0, abs(heading)):
        raise ValueError(f"path ends with heading {end.theta!r}, goal heading is {g.theta!r}")
    if length is not None:
        want = check_length(length)
        if abs(total - want) > TOL * max(want, r):
            raise ValueError(f"path length is {total!r}, expected {want!r}")
        if abs(path.length - want) > TOL * max(want, r):
            raise ValueError(f"path.length is {path.length!r}, expected {want!r}")
    return end
