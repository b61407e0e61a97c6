"""Path surgery: lengthening a path without moving its ends.

Three operations, each adding an exact amount of length to a path and keeping its start
and end poses (lengths in distance units, angles in radians):

- :func:`stretch`: a semicircle of a major arc (at least pi) is pulled out along two
  anti-parallel straights of ``extra / 2`` each (paper, Lemma 1 and Fig. 8);
- :func:`bump`: a straight takes an ``L_phi R_2phi L_phi`` detour (paper, Lemma 2);
- :func:`with_loop`: a full loop of the turning circle, ``2 pi r``, at the start or end.

:mod:`planners.elongation` (one path) and :mod:`planners.batch_elongation` (arrays of
queries) decide which one a requested length needs.
"""

from __future__ import annotations

import math

from .constants import TWO_PI
from .path import Path, Segment, trusted_segment
from .pose import Pose
from .words import SNAP


def _arc_angle(seg: Segment) -> float:
    return seg.length / seg.radius if seg.kind != "S" else 0.0


def stretchable(path: Path) -> bool:
    """True when the path has an arc of at least pi (to SNAP), so it can be stretched by any amount."""
    return any(_arc_angle(seg) >= math.pi - SNAP for seg in path.segments)


def stretches_exactly(path: Path, extra: float) -> bool:
    """Whether :func:`stretch` keeps ``path``'s end where it is (to rounding) when it adds
    ``extra``: its semicircle (in the first arc of at least pi - SNAP) is a whole one, so
    its two straights are anti-parallel; or ``extra < 2 pi r``. On an arc short of pi by a
    hair ``d`` (up to SNAP = 1e-10 rad) the straights are ``d`` off anti-parallel and the end
    moves by ``d * extra / 2``: at most ``pi r SNAP`` (3.2e-10 r) below ``2 pi r``, beyond
    it without bound (a path plus a loop, whose semicircle is whole, is stretched instead)."""
    for seg in path.segments:
        if _arc_angle(seg) >= math.pi - SNAP:
            return seg.length >= math.pi * seg.radius or extra < TWO_PI * path.radius
    return False


def stretch(path: Path, extra: float, where: float = 0.5) -> Path:
    """``path`` lengthened by ``extra`` >= 0 by pulling a semicircle of its first major arc
    out along two anti-parallel straights of length ``extra / 2`` each (an arc short of pi
    by less than SNAP serves as the semicircle). ``where`` in [0, 1] places the semicircle
    in the arc: at its start (0), in its middle (0.5, the default) or at its end (1)."""
    for i, seg in enumerate(path.segments):
        angle = _arc_angle(seg)
        if angle >= math.pi - SNAP:
            half_turn = min(math.pi * seg.radius, seg.length)  # an arc short of pi by < SNAP is the semicircle
            side = where * (seg.length - half_turn)
            half = 0.5 * extra
            middle = (
                trusted_segment(seg.kind, side, seg.radius),
                trusted_segment("S", half, math.inf),
                trusted_segment(seg.kind, half_turn, seg.radius),
                trusted_segment("S", half, math.inf),
                trusted_segment(seg.kind, max(seg.length - side - half_turn, 0.0), seg.radius),  # not -1 ulp
            )
            segs = path.segments[:i] + middle + path.segments[i + 1 :]
            return Path(path.start, path.radius, segs).simplified()
    raise ValueError("the path has no arc of at least pi to stretch")


def _phi_for_bump(extra: float, r: float) -> float:
    """phi in [0, pi/2] with 4 r (phi - sin phi) = extra (monotone; bisection to full precision)."""
    target = extra / (4.0 * r)
    lo, hi = 0.0, 0.5 * math.pi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        g = mid**3 / 6.0 - mid**5 / 120.0 + mid**7 / 5040.0 if mid < 1e-2 else mid - math.sin(mid)
        if g < target:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-17:
            break
    return 0.5 * (lo + hi)


def bump_fits(path: Path, extra: float) -> bool:
    """True when :func:`bump` can add ``extra``: a straight of >= 4r, or one long enough for
    the detour's chord ``4 r sin(phi)``."""
    r = path.radius
    longest = max((seg.length for seg in path.segments if seg.kind == "S"), default=0.0)
    if longest >= (4.0 - SNAP) * r:
        return True
    return longest > 0.0 and extra < (TWO_PI - 4.0) * r and 4.0 * r * math.sin(_phi_for_bump(extra, r)) <= longest


def bump(path: Path, extra: float, where: float = 0.5, first: str = "L") -> Path:
    """``path`` lengthened by ``extra`` >= 0 by an ``L_phi R_2phi L_phi`` detour on its longest
    straight (chord ``4 r sin(phi)``, added length ``4 r (phi - sin(phi))``); past
    ``phi = pi/2`` the detour's semicircle is stretched, which needs a straight of >= 4r.
    ``where`` in [0, 1] places the detour along the straight (0.5, the default: in its
    middle); ``first="R"`` gives the mirror detour ``R L R`` (to the other side)."""
    if not bump_fits(path, extra):
        raise ValueError(f"no straight of the path is long enough for a detour adding {extra!r}")
    r = path.radius
    full = (TWO_PI - 4.0) * r  # what the detour adds at phi = pi/2, where its R arc is a semicircle
    i = max((k for k, seg in enumerate(path.segments) if seg.kind == "S"), key=lambda k: path.segments[k].length)
    seg = path.segments[i]
    phi = 0.5 * math.pi if extra >= full else _phi_for_bump(extra, r)
    if 4.0 * r * math.sin(phi) > seg.length:
        # a straight a hair short of 4r (O3 to SNAP): the detour replaces all of it, so it
        # adds 4 r phi - length; phi is chosen for that (the end moves by the hair, not the length)
        phi = min((extra + seg.length) / (4.0 * r), 0.5 * math.pi)
        before = after = 0.0
    else:
        free = seg.length - 4.0 * r * math.sin(phi)
        before = where * free
        after = free - before if where != 0.5 else before  # the default keeps the two sides equal to the bit
    other = "R" if first == "L" else "L"
    detour = (
        trusted_segment("S", before, math.inf),
        trusted_segment(first, phi * r, r),
        trusted_segment(other, 2.0 * phi * r, r),
        trusted_segment(first, phi * r, r),
        trusted_segment("S", after, math.inf),
    )
    bumped = Path(path.start, r, path.segments[:i] + detour + path.segments[i + 1 :])
    if phi == 0.5 * math.pi:  # the R arc is a semicircle: stretch it by what is still missing
        return stretch(bumped, max(extra - (bumped.length - path.length), 0.0))
    return bumped.simplified()


def with_loop(start: Pose, r: float, path: Path, kind: str = "L", at_end: bool = False) -> Path:
    """``path`` (from ``start``, turning radius ``r``) with a full loop of radius ``r``
    (length ``2 pi r``, turning ``kind``: ``"L"`` or ``"R"``) inserted at its start, or with
    ``at_end`` at its end; the ends are those of ``path``, the length ``2 pi r`` more."""
    loop = (trusted_segment(kind, TWO_PI * r, r),)
    return Path(start, r, path.segments + loop if at_end else loop + path.segments).simplified()
