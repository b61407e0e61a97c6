"""Curvature-bounded paths: a start pose, a turning radius and typed segments.

A path is evaluated exactly (closed-form arcs and straights); nothing is discretised until
``sample`` is asked for points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, NamedTuple, Sequence, Tuple, Union, overload

import numpy as np

from .kinematics import advance, arc_step, straight_step, wrap_angle, wrap_exact
from .pose import Pose, as_pose, check_radius, is_real, real_array

KINDS = ("L", "S", "R")
MAX_SAMPLES = 100_000_000  # poses one sample() call may return (24 bytes each)
_CHUNK = 1 << 16  # poses evaluated at once by pose_at and sample (their temporaries: a few MB)
_RADIUS_SLACK = 1e-12  # relative: an arc radius may fall this far below the turning radius


class _SegmentFields(NamedTuple):
    kind: str
    length: float
    radius: float


class Segment(_SegmentFields):
    """One piece of a path.

    ``kind`` is ``"L"`` (counter-clockwise arc), ``"R"`` (clockwise arc) or ``"S"``
    (straight). ``length`` is the arc length in distance units (a finite number >= 0).
    ``radius`` is the arc's radius (a positive finite number; a path needs it >= its
    turning radius), ``math.inf`` for ``"S"``. Anything else (a string, a bool, an int
    beyond the float range, a missing radius) raises ``ValueError`` naming the field; a
    number is kept as given if it is a float, else made one.
    """

    __slots__ = ()

    def __new__(cls, kind: str, length: float, radius: float) -> "Segment":
        # the common case, kept fast (this package builds many): floats, checked inline
        if type(length) in _FLOATS and type(radius) in _FLOATS and type(kind) is str and 0.0 <= length < math.inf:
            if (radius == math.inf) if kind == "S" else (kind in _ARCS and 0.0 < radius < math.inf):
                return tuple.__new__(cls, (kind, length, radius))
        return tuple.__new__(cls, _segment_fields(kind, length, radius, "segment"))


_FLOATS = (float, np.float64)
_ARCS = ("L", "R")


def trusted_segment(kind: str, length: float, radius: float) -> Segment:
    """A :class:`Segment` without the checks, for this package's own constructions, valid
    by design (as :meth:`Path._trusted` is for paths): it keeps building paths as cheap as
    before the checks."""
    return tuple.__new__(Segment, (kind, length, radius))


def _segment_fields(kind: Any, length: Any, radius: Any, name: str) -> Tuple[str, float, float]:
    """``(kind, length, radius)`` checked (see :class:`Segment`), the numbers as floats
    (a float, numpy's included, is kept as it is). ``ValueError`` names ``name``'s field."""
    if not (isinstance(kind, str) and kind in KINDS):
        raise ValueError(f"{name} kind must be 'L', 'R' or 'S'; got {kind!r}")
    if not is_real(length):
        raise ValueError(f"{name} length must be a finite number >= 0 (not a string or bool); got {length!r}")
    if not isinstance(length, float):
        length = float(length)
    if not (math.isfinite(length) and length >= 0.0):
        raise ValueError(f"{name} length must be finite and >= 0; got {length!r}")
    if radius is None:
        what = "math.inf" if kind == "S" else "the arc's radius, a positive finite number"
        raise ValueError(f"{name} radius is missing: a {kind!r} segment needs {what}")
    if not is_real(radius):
        raise ValueError(f"{name} radius must be a number (not a string or bool); got {radius!r}")
    if not isinstance(radius, float):
        radius = float(radius)
    if kind == "S":
        if radius != math.inf:
            raise ValueError(f"{name} is straight, its radius must be math.inf; got {radius!r}")
    elif not (math.isfinite(radius) and radius > 0.0):
        raise ValueError(f"{name} radius must be a positive finite number; got {radius!r}")
    return kind, length, radius


def _check_segment(seg: Any, radius: float, index: int) -> Segment:
    if type(seg) is Segment or (type(seg) is tuple and len(seg) == 3):  # the common case, kept fast
        kind, length, seg_radius = seg
        if type(kind) is str and type(length) in _FLOATS and type(seg_radius) in _FLOATS and 0.0 <= length < math.inf:
            if kind == "S":
                fits = seg_radius == math.inf
            else:
                fits = kind in _ARCS and radius * (1.0 - _RADIUS_SLACK) <= seg_radius < math.inf
            if fits:
                if type(seg) is Segment and type(length) is float and type(seg_radius) is float:
                    return seg
                return tuple.__new__(Segment, (kind, float(length), float(seg_radius)))
    try:
        kind, length, seg_radius = seg
    except (TypeError, ValueError):
        raise ValueError(f"segment {index} must be (kind, length, radius); got {seg!r}") from None
    kind, length, seg_radius = _segment_fields(kind, length, seg_radius, f"segment {index}")
    length, seg_radius = float(length), float(seg_radius)
    if kind != "S" and not seg_radius >= radius * (1.0 - _RADIUS_SLACK):
        raise ValueError(
            f"segment {index} radius must be finite and >= the turning radius {radius!r}; got {seg_radius!r}"
        )
    return tuple.__new__(Segment, (kind, length, seg_radius))


@dataclass(frozen=True)
class Path:
    """An immutable curvature-bounded path.

    Attributes: ``start`` (Pose), ``radius`` (the turning radius the path respects),
    ``segments`` (tuple of :class:`Segment`). Derived: ``length``, ``word``, ``end``.
    Lengths are in distance units, angles in radians counter-clockwise from +x.
    """

    start: Pose
    radius: float
    segments: tuple = ()
    _cache: dict = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        start = as_pose(self.start, "start")
        radius = check_radius(self.radius)
        items = self.segments
        if type(items) is not tuple:
            try:
                items = tuple(items)
            except TypeError:
                raise ValueError(f"segments must be a sequence of (kind, length, radius); got {items!r}") from None
        segments = tuple(_check_segment(s, radius, i) for i, s in enumerate(items))
        total = sum(seg.length for seg in segments)  # as the length property sums them
        if not math.isfinite(total):
            raise ValueError(
                f"the segments' total length must be finite; got {len(segments)} segments whose lengths add up "
                f"beyond the float range (the longest {max(seg.length for seg in segments):.6g})"
            )
        set_ = object.__setattr__
        set_(self, "start", start)
        set_(self, "radius", radius)
        set_(self, "segments", segments)
        set_(self, "_cache", {"length": total})

    @classmethod
    def _trusted(cls, start: Pose, radius: float, segments: tuple) -> "Path":
        # For this package's own constructions, whose segments are valid by design:
        # skips validation, which is most of the cost of a shortest-path query.
        path = object.__new__(cls)
        set_ = object.__setattr__
        set_(path, "start", start)
        set_(path, "radius", radius)
        set_(path, "segments", segments)
        set_(path, "_cache", {})
        return path

    def _knots(self) -> tuple:
        """Cumulative lengths and the pose at every segment boundary (computed once)."""
        cached = self._cache.get("knots")
        if cached is None:
            offsets = [0.0]
            knots = [self.start]
            x, y, th = self.start
            for seg in self.segments:
                offsets.append(offsets[-1] + seg.length)
                x, y, th = advance(x, y, th, *seg)
                knots.append(Pose(x, y, th))
            if self.segments:  # the end's heading is wrapped like every computed heading
                knots[-1] = Pose(x, y, wrap_angle(th))
            cached = self._cache["knots"] = (tuple(offsets), tuple(knots))
        return cached

    @property
    def length(self) -> float:
        """Total arc length in distance units."""
        total = self._cache.get("length")
        if total is None:
            total = self._cache["length"] = sum(seg.length for seg in self.segments)
        return total

    @property
    def word(self) -> str:
        """The segment kinds in order, e.g. ``"LSR"``; ``""`` for an empty path."""
        return "".join(seg.kind for seg in self.segments)

    @property
    def end(self) -> Pose:
        """The pose at the end of the path (heading wrapped to ``[-pi, pi)``, except for an
        empty path, whose end is its start as given)."""
        return self._knots()[1][-1]

    @overload
    def pose_at(self, s: float) -> Pose: ...

    @overload
    def pose_at(self, s: Union[Sequence[float], np.ndarray]) -> np.ndarray: ...

    def pose_at(self, s: Union[float, Sequence[float], np.ndarray]) -> Union[Pose, np.ndarray]:
        """Pose(s) at arc length ``s`` from the start.

        A scalar gives a :class:`Pose`; an array of shape ``(K,)`` gives an array of shape
        ``(K, 3)`` with columns ``x, y, theta``. ``s`` must lie in ``[0, length]``.
        """
        scalar = np.ndim(s) == 0
        arr = np.atleast_1d(real_array(s, "s"))
        if arr.ndim != 1:
            raise ValueError(f"s must be a scalar or a 1-D array; got shape {np.shape(s)}")
        total = self.length
        slack = 1e-12 * max(1.0, total)
        if not np.all(np.isfinite(arr)) or np.any(arr < -slack) or np.any(arr > total + slack):
            raise ValueError(f"s must lie in [0, {total!r}] (the path length); got {s!r}")
        arr = np.clip(arr, 0.0, total)
        out = np.empty((arr.size, 3))
        for k in range(0, arr.size, _CHUNK):
            self._fill(arr[k : k + _CHUNK], out[k : k + _CHUNK])
        if scalar:
            return Pose(float(out[0, 0]), float(out[0, 1]), float(out[0, 2]))
        return out

    def _fill(self, arr: np.ndarray, out: np.ndarray) -> None:
        """The poses at the arc lengths ``arr`` (in ``[0, length]``) into ``out`` (K, 3):
        one chunk of :meth:`pose_at` (every pose on its own, so chunks change no bit)."""
        if not self.segments:
            out[:] = self.start
        else:
            offsets_t, knots = self._knots()
            offsets = np.asarray(offsets_t)
            idx = np.clip(np.searchsorted(offsets, arr, side="right") - 1, 0, len(self.segments) - 1)
            for i, seg in enumerate(self.segments):
                mask = idx == i
                if not np.any(mask):
                    continue
                x0, y0, th0 = knots[i]
                u = arr[mask] - offsets[i]
                if seg.kind == "S":  # not arc_step at half 0: its chord is u only to rounding
                    out[mask, 0], out[mask, 1], out[mask, 2] = straight_step(x0, y0, th0, u)
                else:
                    half = (0.5 if seg.kind == "L" else -0.5) * u / seg.radius
                    out[mask, 0], out[mask, 1], out[mask, 2] = arc_step(x0, y0, th0, u, half)
        out[:, 2] = wrap_exact(out[:, 2])  # the same wrap as `end`, to the bit

    def tail(self, s: float) -> "Path":
        """The rest of the path from arc length ``s`` in ``[0, length]``: it starts at
        ``pose_at(s)`` and its segments are the remaining pieces (the one cut, shortened)."""
        if not is_real(s) or not math.isfinite(float(s)):
            raise ValueError(f"s must be a finite number; got {s!r}")
        s = float(s)
        start = self.pose_at(s)  # checks s against [0, length]
        s = min(max(s, 0.0), self.length)
        segs, acc = [], 0.0
        for seg in self.segments:
            if acc + seg.length > s:
                segs.append(trusted_segment(seg.kind, seg.length - max(0.0, s - acc), seg.radius))
            acc += seg.length
        return Path._trusted(start, self.radius, tuple(segs))

    def sample(self, step: float) -> np.ndarray:
        """Evenly spaced poses no more than ``step`` apart, both ends included: shape ``(K, 3)``."""
        if not is_real(step) or not (math.isfinite(float(step)) and float(step) > 0.0):
            raise ValueError(f"step must be a positive finite number; got {step!r}")
        step = float(step)
        if self.length / step > MAX_SAMPLES:
            raise ValueError(
                f"step {step!r} would sample this path of length {self.length:.6g} at more than "
                f"{MAX_SAMPLES:,} poses; use a step >= {self.length / MAX_SAMPLES:.3g}"
            )
        count = max(1, math.ceil(self.length / step)) + 1
        # np.linspace(0, length, count), a chunk at a time, its arithmetic to the bit (k * step,
        # or k / div * length for a step that underflows; the last is length), and the poses
        # of each chunk written into the result: the peak is the result and a few chunks
        total, div = self.length, count - 1
        delta = np.float64(total)
        spacing = delta / div
        out = np.empty((count, 3))
        for k in range(0, count, _CHUNK):
            at = np.arange(k, min(k + _CHUNK, count), dtype=float)
            if spacing == 0:
                at /= div
                at *= delta
            else:
                at *= spacing
            at += 0.0
            if k + len(at) == count:
                at[-1] = total
            self._fill(np.clip(at, 0.0, total), out[k : k + len(at)])
        return out

    def simplified(self) -> "Path":
        """The same curve with zero-length segments dropped and equal neighbours merged."""
        merged: list = []
        for seg in self.segments:
            if seg.length == 0.0:
                continue
            if merged and merged[-1].kind == seg.kind and merged[-1].radius == seg.radius:
                merged[-1] = trusted_segment(seg.kind, merged[-1].length + seg.length, seg.radius)
            else:
                merged.append(seg)
        return Path._trusted(self.start, self.radius, tuple(merged))

    def to_dict(self) -> dict:
        """A JSON-ready dict (a straight's radius is written as ``None``)."""
        return {
            "start": list(self.start),
            "radius": self.radius,
            "segments": [
                {"kind": s.kind, "length": s.length, "radius": None if s.kind == "S" else s.radius}
                for s in self.segments
            ],
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Path":
        """Inverse of :meth:`to_dict`."""
        try:
            segments: Iterable = [_segment_of_dict(s, i) for i, s in enumerate(data["segments"])]
            start, radius = data["start"], data["radius"]
        except (KeyError, TypeError, IndexError, AttributeError) as exc:
            raise ValueError(f"not a path dict (needs start, radius, segments): {exc!r}") from None
        return cls(start, radius, tuple(segments))


def _segment_of_dict(seg: Any, index: int) -> tuple:
    """``(kind, length, radius)`` of one of :meth:`Path.to_dict`'s segments: a straight's
    radius may be ``None`` or left out (``math.inf``), an arc's may not."""
    if not isinstance(seg, Mapping):
        raise ValueError(f"segment {index} must be a dict with kind, length and radius; got {seg!r}")
    for key in ("kind", "length"):
        if key not in seg:
            raise ValueError(f"segment {index} {key} is missing: {seg!r}")
    radius = seg.get("radius")
    if radius is None:
        if seg["kind"] != "S":
            raise ValueError(f"segment {index} radius is missing: a {seg['kind']!r} segment needs the arc's radius")
        radius = math.inf
    return seg["kind"], seg["length"], radius
