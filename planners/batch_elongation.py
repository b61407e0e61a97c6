"""Paths of exactly prescribed lengths for arrays of queries: :func:`planners.elongate` batched.

The feasibility test and the choice of strategy run in arrays over the ``M`` queries
(:mod:`planners.batch`); the paths of the three closed forms (the shortest path itself,
a stretched major arc of it, or the shortest path plus a stretched loop, see
:mod:`planners.surgery`) are then assembled query by query, and only the remaining
queries go through the scalar :func:`planners.elongation.elongate`. Lengths are in
distance units; ``starts`` and ``goals`` are ``(M, 3)`` arrays of poses ``(x, y,
theta)``, ``radius`` a number or an ``(M,)`` array.
"""

from __future__ import annotations

from typing import List

import numpy as np
from numpy.typing import ArrayLike

from . import batch
from .constants import LENGTH_TOL, MAX_LENGTH_RATIO, TWO_PI
from .dubins import build_path
from .elongation import elongate as elongate_one
from .elongation import length_bound_message
from .errors import InfeasibleLengthError
from .feasible import feasible_lengths as feasible_one
from .path import Path
from .pose import Pose, real_array
from .surgery import stretch, stretches_exactly, with_loop
from .words import LABELS, SNAP


def elongate(starts: ArrayLike, goals: ArrayLike, lengths: ArrayLike, radius: ArrayLike = 1.0) -> List[Path]:
    """Paths of exactly ``lengths[i]`` from ``starts[i]`` to ``goals[i]`` (a list of M
    :class:`~planners.Path`), as :func:`planners.elongate` builds them.

    The feasibility test and the choice of strategy are vectorised; the closed forms (the
    shortest path itself, a stretched major arc of it, or the shortest path plus a stretched
    loop) are then assembled directly, and only the remaining queries go through the scalar
    :func:`planners.elongate` one by one. An infeasible length raises
    :class:`~planners.InfeasibleLengthError` for the first such query, naming its index;
    ``lengths`` that are not M finite numbers >= 0, or beyond ``MAX_LENGTH_RATIO`` times a
    query's problem scale (as :func:`planners.elongate`), raise ``ValueError``.
    """
    s, g, r = batch.as_queries(starts, goals, radius)
    want = real_array(lengths, "lengths")
    if want.shape != (s.shape[0],) or not np.all(np.isfinite(want)) or np.any(want < 0):
        raise ValueError(f"lengths must be {s.shape[0]} finite numbers >= 0")
    # the scalar elongate's bound (MAX_LENGTH_RATIO times each query's problem scale), the same doubles
    scale = np.maximum(np.maximum(r, np.abs(s[:, :2]).max(axis=1)), np.abs(g[:, :2]).max(axis=1))
    long_ = np.flatnonzero(want > MAX_LENGTH_RATIO * scale)
    if long_.size:
        i = int(long_[0])
        raise ValueError(f"query {i}: {length_bound_message(float(want[i]), float(scale[i]))}")
    fb = batch.feasible_lengths(s, g, r)
    bad = np.flatnonzero(~fb.contains(want))
    if bad.size:
        i = int(bad[0])
        err = InfeasibleLengthError.for_length(float(want[i]), feasible_one(s[i], g[i], r[i]))
        raise InfeasibleLengthError(
            f"query {i}: {err}", length=err.length, below=err.below, above=err.above, feasible=err.feasible
        )
    idx, lm, t, p, q = batch.shortest_words(s, g, r)
    tol = LENGTH_TOL * np.maximum(want, r)
    exact = np.abs(want - r * lm) <= tol
    # a major arc (to SNAP) stretches by any amount: the outer arcs of a CSC, any arc of a CCC
    major = np.where(idx < 4, np.maximum(t, q), np.maximum(np.maximum(t, q), p)) >= np.pi - SNAP
    looped = want >= r * (lm + TWO_PI) - tol
    labels = np.asarray(LABELS)[idx]
    out = []
    for i in range(len(want)):
        if exact[i] or major[i] or looped[i]:
            start = Pose(float(s[i, 0]), float(s[i, 1]), float(s[i, 2]))
            base = build_path(start, float(r[i]), labels[i][:3], (t[i], p[i], q[i]))
            if exact[i]:
                out.append(base)
            elif major[i] and not stretches_exactly(base, max(float(want[i]) - base.length, 0.0)):
                out.append(elongate_one(s[i], g[i], float(want[i]), float(r[i])))  # a hair-short semicircle
            elif major[i]:
                out.append(stretch(base, max(float(want[i]) - base.length, 0.0)))
            else:
                loop = with_loop(start, float(r[i]), base)
                out.append(stretch(loop, max(float(want[i]) - loop.length, 0.0)))
        else:
            out.append(elongate_one(s[i], g[i], float(want[i]), float(r[i])))
    return out
