"""Choosing, among paths of exact lengths, one per vehicle that keeps a fleet apart.

Every vehicle has several paths of its exact length (:func:`~planners.elongation.elongations`).
Which two of them, flown at the same time, stay ``separation`` apart is decided pair of
vehicles by pair of vehicles and option by option:

- positions are sampled every ``h`` in time, with ``h`` such that two vehicles move
  relative to each other by at most ``BAND * separation`` between samples: a sampled
  distance at or above ``separation + BAND * separation`` proves the pair apart, one below
  ``separation`` proves the conflict (it is a distance they reach);
- the option pairs in between, and pairs that start closer than ``separation`` (counted
  from the moment they part), get the exact closest approach of
  :func:`~planners.separation.pair_minima`.

Memory is bounded: a flight is sampled at most ``MAX_SAMPLES`` times (a longer one is
refused with ``ValueError``) and two vehicles' options are compared a block of samples at
a time.

A backtracking search with forward checking (the vehicle with the fewest options left
first, each vehicle's options in order, :func:`~planners.elongate`'s own first) then
picks one option per vehicle with every pair apart. A fleet whose first options are all
apart keeps them.
"""

from __future__ import annotations

import math
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .separation import flights, pair_minima, positions

BAND = 0.2  # sampled distances within this fraction of the separation above it are computed exactly
NODES = 20_000  # choices the search may try at one arrival time before it gives up
MAX_SAMPLES = 20_000  # samples of a flight: T * 2 v_max / (BAND * separation) at most (memory)
_BLOCK = 1 << 21  # differences held at once when two vehicles' options are compared (32 MiB)


class Compatibility:
    """For options ``options[i]`` (lists of paths) flown at ``speeds`` over ``[0, horizon]``:
    ``distance[i, j]``, an ``(n_i, n_j)`` array of the closest approach of option ``a`` of
    ``i`` and option ``b`` of ``j`` (exact from ``separation`` to ``separation * (1 +
    BAND)``, elsewhere the smallest sampled distance, at most ``BAND * separation`` above
    the exact one; ``inf`` for vehicles whose whole reach is that far apart), and
    ``apart[i, j] = distance[i, j] >= separation``, exact; both keyed by every ordered pair."""

    def __init__(
        self,
        options: Sequence[Sequence],
        speeds: Union[Sequence[float], np.ndarray],
        horizon: float,
        separation: float,
        parting: np.ndarray,
    ):
        n = len(options)
        self.sizes = [len(o) for o in options]
        moves = [flights(o, [float(v)] * len(o)) for o, v in zip(options, speeds)]
        band = BAND * separation
        h = band / (2.0 * float(np.max(speeds)))
        # Python floats: a step that underflows to 0 (a separation of 5e-324) or a count beyond
        # the float range is inf samples, refused below, not a numpy warning first
        samples = float(horizon) / h if h > 0.0 else math.inf
        if not samples <= MAX_SAMPLES:
            raise ValueError(
                f"a flight of T = {horizon:.6g} kept {separation:.6g} apart would be sampled {samples:.3g} "
                f"times (every {h:.3g}); at most {MAX_SAMPLES:,} are supported: shorten the flight or "
                f"raise the separation"
            )
        times = np.linspace(0.0, horizon, max(2, int(math.ceil(samples)) + 1))
        where = [positions(m, times) for m in moves]
        low = [w.reshape(-1, 2).min(axis=0) for w in where]
        high = [w.reshape(-1, 2).max(axis=0) for w in where]
        flat = [m for vehicle in moves for m in vehicle]
        first = np.cumsum([0] + self.sizes)
        self.distance: Dict[Tuple[int, int], np.ndarray] = {}
        exact_pairs: List[Tuple[int, int]] = []
        exact_at: List[Tuple[int, int, int, int]] = []
        leave: List[float] = []
        for i in range(n):
            for j in range(i + 1, n):
                gap = np.maximum(np.maximum(low[j] - high[i], low[i] - high[j]), 0.0)
                if math.hypot(*gap) >= separation + band and not parting[i, j]:
                    d = np.full((self.sizes[i], self.sizes[j]), math.inf)
                else:
                    d = np.sqrt(_closest_samples(where[i], where[j]))
                    unsure = ((d >= separation) & (d < separation + band)) | bool(parting[i, j])
                    for a, b in zip(*np.nonzero(unsure)):
                        exact_pairs.append((first[i] + a, first[j] + b))
                        exact_at.append((i, j, a, b))
                        leave.append(float(parting[i, j]))
                self.distance[i, j] = d
        if exact_pairs:
            exact, _ = pair_minima(flat, exact_pairs, horizon, leave)
            for (i, j, a, b), value in zip(exact_at, exact):
                self.distance[i, j][a, b] = value
        for i, j in list(self.distance):
            self.distance[j, i] = self.distance[i, j].T
        self.apart = {key: d >= separation for key, d in self.distance.items()}


def _closest_samples(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest squared distance over the samples of every option of ``a`` (na, K, 2)
    and every option of ``b`` (nb, K, 2), a block of samples at a time: (na, nb)."""
    step = max(1, _BLOCK // (2 * len(a) * len(b)))
    out = np.full((len(a), len(b)), np.inf)
    for k in range(0, a.shape[1], step):
        diff = a[:, None, k : k + step, :] - b[None, :, k : k + step, :]
        np.minimum(out, np.einsum("abkc,abkc->abk", diff, diff).min(axis=2), out=out)
    return out


def choose(fit: Compatibility, nodes: int = NODES, apart: Optional[dict] = None) -> Optional[List[int]]:
    """One option per vehicle with every pair apart (see the module docstring; ``apart``
    replaces ``fit.apart``), or None when the search finds none within ``nodes`` tries."""
    apart = fit.apart if apart is None else apart
    n = len(fit.sizes)
    chosen: Dict[int, int] = {}
    tried = 0

    def search(domains: List[np.ndarray]) -> bool:
        nonlocal tried
        open_ = [i for i in range(n) if i not in chosen]
        if not open_:
            return True
        i = min(open_, key=lambda k: (int(domains[k].sum()), k))
        for a in np.flatnonzero(domains[i]):
            tried += 1
            if tried > nodes:
                return False
            narrowed = list(domains)
            for j in open_:
                if j != i:
                    narrowed[j] = domains[j] & apart[i, j][a]
                    if not narrowed[j].any():
                        break
            else:
                chosen[i] = int(a)
                if search(narrowed):
                    return True
                del chosen[i]
        return False

    if search([np.ones(k, dtype=bool) for k in fit.sizes]):
        return [chosen[i] for i in range(n)]
    return None


def widest(fit: Compatibility, separation: float) -> List[int]:
    """A choice when none keeps every pair ``separation`` apart: the one that keeps them
    farthest apart, by bisection over the distances of ``fit`` below ``separation`` (these
    are sampled, within ``BAND * separation`` of exact). For the plan a failure reports."""
    levels = np.unique(np.concatenate([d[d < separation] for d in fit.distance.values()] + [[0.0]]))
    best = [0] * len(fit.sizes)
    lo, hi = 0, len(levels) - 1
    while lo <= hi:
        mid = (lo + hi) // 2
        found = choose(fit, nodes=NODES // 100, apart={key: d >= levels[mid] for key, d in fit.distance.items()})
        if found is None:
            hi = mid - 1
        else:
            best, lo = found, mid + 1
    return best
