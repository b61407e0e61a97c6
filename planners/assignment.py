"""Which vehicle takes which slot so that the common arrival time is smallest.

A bottleneck assignment over feasible sets: vehicle ``i`` can take slot ``j`` at time ``T``
when ``v_i T`` lies in ``F_ij``, the feasible lengths from start ``i`` to slot ``j``. The set
of times at which an edge exists is a union of closed intervals, so the smallest ``T`` with
a perfect matching is the left end of one of them: the candidates are scanned in
increasing order, each tested by a bipartite matching (Hopcroft-Karp, warm-started from the
previous candidate's matching). The paper fixes the assignment; this goes beyond it.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import batch
from .batch import FeasibleBatch
from .feasible import feasible_lengths
from .pose import is_real
from .schedule import (
    as_fleet,
    check_separation,
    crowded_pairs,
    earliest_arrival,
    schedule_apart,
)

_TOL = 1e-12  # relative, on times: membership of a candidate time in a pair's set


@dataclass(frozen=True)
class Assignment:
    """``slot_of[i]`` is the slot of vehicle ``i``; ``arrival_time`` the common time it allows;
    ``feasible`` the feasible sets of lengths of the chosen pairs (vehicle ``i`` to slot
    ``slot_of[i]``, in vehicle order), batched, for a caller that needs them again;
    ``min_separation``, for an assignment chosen with ``separation``, the closest approach of
    its plan (below ``separation`` when no assignment tried keeps the fleet apart), else None."""

    slot_of: Tuple[int, ...]
    arrival_time: float
    feasible: Optional[batch.FeasibleBatch] = field(default=None, compare=False, repr=False)
    min_separation: Optional[float] = field(default=None, compare=False)


def _hopcroft_karp(adj: List[List[int]], n: int, match_l: List[int], match_r: List[int]) -> int:
    """Maximum matching, improving the given one in place; returns its size."""
    inf = float("inf")

    def bfs(dist):
        q = deque()
        found = False
        for u in range(n):
            if match_l[u] < 0:
                dist[u] = 0
                q.append(u)
            else:
                dist[u] = inf
        while q:
            u = q.popleft()
            for w in adj[u]:
                m = match_r[w]
                if m < 0:
                    found = True
                elif dist[m] == inf:
                    dist[m] = dist[u] + 1
                    q.append(m)
        return found

    def dfs(u, dist, visited):
        # iterative augmenting-path search along the BFS layers
        stack = [(u, iter(adj[u]))]
        path = []
        while stack:
            node, it = stack[-1]
            for w in it:
                m = match_r[w]
                if m < 0 or (dist[m] == dist[node] + 1 and m not in visited):
                    path.append((node, w))
                    if m < 0:
                        for a, b in path:
                            match_l[a], match_r[b] = b, a
                        return True
                    visited.add(m)
                    stack.append((m, iter(adj[m])))
                    break
            else:
                stack.pop()
                if path:
                    path.pop()
                dist[node] = inf
        return False

    size = sum(1 for x in match_l if x >= 0)
    dist = [0.0] * n
    while bfs(dist):
        for u in range(n):
            if match_l[u] < 0:
                if dfs(u, dist, set()):
                    size += 1
    return size


def assign_slots(
    starts: ArrayLike,
    slots: ArrayLike,
    speeds: ArrayLike = 1.0,
    radii: ArrayLike = 1.0,
    lower: float = 0.0,
    separation: float = 0.0,
) -> Assignment:
    """The assignment of vehicles to slots with the smallest common arrival time.

    ``starts`` and ``slots`` are N poses each; ``speeds`` and ``radii`` a number or one
    per vehicle. ``lower`` makes the search start at that time (for a time window). Costs
    ``N**2`` feasible sets (batched, :mod:`planners.batch`) plus one matching per candidate
    time tried.

    With ``separation > 0`` the assignment is chosen for the arrival time of a plan kept
    that far apart (:func:`~planners.schedule_arrival` with ``separation``, from ``lower``
    on): from the collision-blind optimum, the slots of two vehicles that conflict in its
    plan are swapped while a swap gives an earlier separated time (a separated plan
    before none; at most ``SWAP_ROUNDS`` rounds). ``arrival_time`` is then that plan's
    ``T`` (its best attempt's when no assignment tried keeps the fleet apart).
    """
    starts, slots, v, r = as_fleet(starts, slots, speeds, radii)
    if not is_real(lower) or not (math.isfinite(float(lower)) and float(lower) >= 0):
        raise ValueError(f"lower must be a finite time >= 0; got {lower!r}")
    lower = float(lower)
    separation = check_separation(separation)
    blind = _blind(starts, slots, v, r, lower)
    if separation == 0.0 or len(starts) < 2:
        return blind
    return _separated(starts, slots, v, r, lower, separation, blind)


SWAP_ROUNDS = 3  # rounds of swaps a separated assignment tries


def _separated(starts, slots, v, r, lower: float, separation: float, blind: Assignment) -> Assignment:
    refused = []

    def judge(slot_of):
        goals = [slots[j] for j in slot_of]
        window = None if lower == 0.0 else (lower, math.inf)
        try:
            plan = schedule_apart(starts, goals, v, r, window=window, separation=separation)
        except ValueError as err:  # a flight too long to plan apart (see planners.deconflict): never this one
            refused.append(err)
            return (True, math.inf, 0.0), None
        apart = plan.min_separation >= separation
        return (not apart, plan.arrival_time, -plan.min_separation), plan

    best_of, (best_key, plan) = blind.slot_of, judge(blind.slot_of)
    if plan is None:
        raise ValueError(
            f"the fleet's flights are too long to plan separation={separation:.6g} apart (see planners.deconflict): "
            f"{refused[-1]}"
        ) from refused[-1]
    for _ in range(
        0 if crowded_pairs(slots, separation) else SWAP_ROUNDS
    ):  # slots closer than that: no assignment helps
        if best_key[1] <= blind.arrival_time * (1.0 + 1e-9) and not best_key[0]:
            break  # kept apart at the blind optimum (the same time, computed twice): nothing to gain
        improved = False
        for i, j in plan.conflicts or [plan.closest_approach.pair]:  # none: the closest pair made T later
            slot_of = list(best_of)
            slot_of[i], slot_of[j] = slot_of[j], slot_of[i]
            key, candidate = judge(slot_of)
            if key < best_key:
                best_of, best_key, plan, improved = tuple(slot_of), key, candidate, True
        if not improved:
            break
    return Assignment(tuple(best_of), plan.arrival_time, FeasibleBatch.of(plan.feasible), plan.min_separation)


def _blind(starts, slots, v, r, lower: float) -> Assignment:
    n = len(starts)
    # every pair's feasible set at once, in time units: [lo, hi] U [lo2, inf) per (vehicle, slot)
    s_arr, g_arr = np.asarray(starts, dtype=float), np.asarray(slots, dtype=float)
    fb = batch.feasible_lengths(np.repeat(s_arr, n, axis=0), np.tile(g_arr, (n, 1)), np.repeat(r, n))
    speed = np.repeat(v, n)
    lo, hi, lo2 = (np.asarray(a / speed).reshape(n, n) for a in (fb.lm, fb.first_hi, fb.second_lo))
    # no vehicle arrives before its own earliest slot, no slot is reached before its earliest vehicle
    bound = max(lower, lo.min(axis=1).max(), lo.min(axis=0).max())
    ends = np.concatenate([lo.ravel(), lo2[np.isfinite(lo2)].ravel()])
    candidates = np.unique(np.concatenate([ends[ends >= bound], [bound]]))
    match_l = [-1] * n
    match_r = [-1] * n
    for t in candidates:
        tol = _TOL * max(1.0, t)
        ok = ((lo - tol <= t) & (t <= hi + tol)) | (t >= lo2 - tol)
        if not ok.any(axis=1).all() or not ok.any(axis=0).all():
            continue  # some vehicle or slot has no edge yet
        adj = [np.flatnonzero(row).tolist() for row in ok]
        for i in range(n):  # keep the part of the last matching that is still valid
            j = match_l[i]
            if j >= 0 and not ok[i, j]:
                match_l[i] = match_r[j] = -1
        if _hopcroft_karp(adj, n, match_l, match_r) == n:
            chosen = np.arange(n) * n + np.array(match_l)
            return Assignment(tuple(match_l), float(t), batch.FeasibleBatch(*(f[chosen] for f in fb)))
    raise AssertionError("unreachable: every feasible set ends in [l, inf)")  # pragma: no cover


def assignment_time(
    starts: ArrayLike, slots: ArrayLike, slot_of: Sequence[int], speeds: ArrayLike = 1.0, radii: ArrayLike = 1.0
) -> float:
    """The earliest common arrival time of a given assignment (vehicle ``i`` to ``slots[slot_of[i]]``)."""
    starts, slots, v, r = as_fleet(starts, slots, speeds, radii)
    if sorted(slot_of) != list(range(len(slots))):
        raise ValueError(f"slot_of must be a permutation of 0..{len(slots) - 1}; got {list(slot_of)!r}")
    return earliest_arrival([feasible_lengths(starts[i], slots[j], r[i]) for i, j in enumerate(slot_of)], v)
