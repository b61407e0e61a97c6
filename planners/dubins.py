"""Shortest curvature-bounded paths between oriented points (Dubins 1957)."""

from __future__ import annotations

import math
from typing import Dict, List, Sequence, Tuple

from .constants import SHORTEST_TIE as _TIE
from .path import Path, Segment, trusted_segment
from .pose import Pose, as_pose, check_radius, check_reach
from .words import CSC_LABELS, LABELS, relative, word_params

Candidate = Tuple[str, Tuple[float, float, float]]

_ORDER = {label: i for i, label in enumerate(LABELS)}  # CSC before CCC on ties
_CSC = frozenset(CSC_LABELS)


def candidates(X: float, Y: float, b: float) -> List[Candidate]:
    """The existing candidates ``(label, (t, p, q))`` for a normalised goal."""
    return [(label, tpq) for label, tpq in word_params(X, Y, b).items() if tpq is not None]


def can_be_shortest(label: str, tpq: Sequence[float]) -> bool:
    """A CCC word is shortest only with a major middle arc (Bui et al. 1994, Lemma 3); a CCC
    with a minor middle arc that looks shorter is an artifact of snapping a near-loop."""
    return label in _CSC or tpq[1] > math.pi


def best(cands: Sequence[Candidate]) -> Candidate:
    """The shortest candidate; ties go to fewer non-zero segments, then CSC before CCC."""
    # plain loops: this runs on every shortest-path query
    lengths = []
    lmin = math.inf
    for label, tpq in cands:
        total = tpq[0] + tpq[1] + tpq[2] if can_be_shortest(label, tpq) else math.inf
        lengths.append(total)
        if total < lmin:
            lmin = total
    limit = lmin + _TIE * (1.0 + lmin)
    chosen, chosen_key = None, None
    for (label, tpq), total in zip(cands, lengths):
        if total <= limit:
            key = ((tpq[0] > 0.0) + (tpq[1] > 0.0) + (tpq[2] > 0.0), _ORDER[label])
            if chosen_key is None or key < chosen_key:
                chosen, chosen_key = (label, tpq), key
    assert chosen is not None  # the shortest candidate is within the limit
    return chosen


def build_path(start: Pose, radius: float, label: str, tpq: Sequence[float], simplify: bool = True) -> Path:
    """The path of a normalised candidate, scaled back to ``radius``; with ``simplify``,
    zero-length segments are left out."""
    t, p, q = tpq
    middle = (
        trusted_segment("S", p * radius, math.inf) if label[1] == "S" else trusted_segment(label[1], p * radius, radius)
    )
    segs: Tuple[Segment, ...] = (
        trusted_segment(label[0], t * radius, radius),
        middle,
        trusted_segment(label[2], q * radius, radius),
    )
    if simplify:
        segs = tuple(seg for seg in segs if seg.length > 0.0)
    return Path._trusted(start, radius, segs)


def shortest_path(start: Sequence[float], goal: Sequence[float], radius: float = 1.0) -> Path:
    """The shortest curvature-bounded path from ``start`` to ``goal``.

    Poses are ``(x, y, theta)`` (distance units; radians counter-clockwise from +x);
    ``radius`` is the minimum turning radius. Zero-length segments are dropped, so a goal
    on a turning circle gives a pure arc (word ``"L"`` or ``"R"``), a goal straight ahead
    gives ``"S"`` and coincident poses give the empty path of length 0. Ties between
    equally short words go to the one with fewer segments.
    """
    s = as_pose(start, "start")
    g = as_pose(goal, "goal")
    r = check_radius(radius)
    check_reach(s, g, r)
    label, tpq = best(candidates(*relative(s, g, r)))
    return build_path(s, r, label, tpq)  # coincident poses: every segment is 0, none is kept


def shortest_length(start: Sequence[float], goal: Sequence[float], radius: float = 1.0) -> float:
    """Length of :func:`shortest_path` without building the path (distance units)."""
    s = as_pose(start, "start")
    g = as_pose(goal, "goal")
    r = check_radius(radius)
    check_reach(s, g, r)
    X, Y, b = relative(s, g, r)
    return r * min(
        sum(tpq) for label, tpq in word_params(X, Y, b).items() if tpq is not None and can_be_shortest(label, tpq)
    )


def dubins_paths(start: Sequence[float], goal: Sequence[float], radius: float = 1.0) -> Dict[str, Path]:
    """Every Dubins candidate from ``start`` to ``goal``, shortest first.

    Keys are ``"LSL" "RSR" "LSR" "RSL"`` and, for the two solutions of each CCC word, the
    paper's ``"RLR_s"``/``"RLR_l"`` and ``"LRL_s"``/``"LRL_l"`` (shorter and longer; when
    only one solution exists, at centre distance 4r, both keys hold it). Words that do not
    exist are absent. Each path keeps its three segments, zero-length ones included, so
    ``path.word`` is the key's word.
    """
    s = as_pose(start, "start")
    g = as_pose(goal, "goal")
    r = check_radius(radius)
    check_reach(s, g, r)
    params = word_params(*relative(s, g, r))
    out: Dict[str, Path] = {}
    for label in CSC_LABELS:
        if params[label] is not None:
            out[label] = build_path(s, r, label, params[label], simplify=False)
    for word in ("RLR", "LRL"):
        pair = [params[word + "+"], params[word + "-"]]
        if pair[0] is None:
            continue
        pair.sort(key=sum)
        out[word + "_s"] = build_path(s, r, word, pair[0], simplify=False)
        out[word + "_l"] = build_path(s, r, word, pair[1], simplify=False)
    return dict(sorted(out.items(), key=lambda kv: kv[1].length))
