"""Unions of closed intervals: the arithmetic that common arrival needs.

A set is a sorted tuple of disjoint closed ``(lo, hi)`` pairs; ``hi`` may be ``math.inf``.
"""

from __future__ import annotations

import math
from typing import Iterable, Sequence, Tuple

Intervals = Tuple[Tuple[float, float], ...]


def scale(intervals: Sequence[Tuple[float, float]], factor: float) -> Intervals:
    """Every bound multiplied by ``factor`` > 0 (lengths to times: ``factor = 1 / speed``)."""
    if not factor > 0.0:
        raise ValueError(f"factor must be > 0; got {factor!r}")
    return tuple((lo * factor, hi * factor) for lo, hi in intervals)


def intersect(a: Sequence[Tuple[float, float]], b: Sequence[Tuple[float, float]]) -> Intervals:
    """The intersection of two interval unions (a sweep over both sorted lists)."""
    out = []
    i = j = 0
    while i < len(a) and j < len(b):
        lo = max(a[i][0], b[j][0])
        hi = min(a[i][1], b[j][1])
        if lo <= hi:
            out.append((lo, hi))
        if a[i][1] < b[j][1]:
            i += 1
        else:
            j += 1
    return tuple(out)


def intersect_all(sets: Iterable[Sequence[Tuple[float, float]]]) -> Intervals:
    """The intersection of any number of interval unions (``((0, inf),)`` for none)."""
    common: Intervals = ((0.0, math.inf),)
    for s in sets:
        common = intersect(common, s)
        if not common:
            break
    return common


def earliest_common(sets: Iterable[Sequence[Tuple[float, float]]], lower: float = 0.0) -> float:
    """The smallest value ``>= lower`` that lies in every set.

    Every set of feasible lengths ends in ``[l, inf)``, so the answer exists; an empty
    intersection raises ``ValueError``.
    """
    for lo, hi in intersect_all(sets):
        if hi >= lower:
            return max(lo, lower)
    raise ValueError("the sets have no common value at or above the lower bound")
