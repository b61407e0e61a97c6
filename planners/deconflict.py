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

Cost: the samples are compared only in the blocks of ``_SPAN`` (16) samples in which the
boxes around the two options come closer than ``separation * (1 + BAND)`` (first the boxes
around each vehicle's options, then the two options'): a sampled distance elsewhere is at
least that, so no distance the search reads and no exact one changes. Vehicles far apart
at every moment cost a few box tests.

A backtracking search with forward checking (the vehicle with the fewest options left
first, each vehicle's options in order, :func:`~planners.elongate`'s own first) then
picks one option per vehicle with every pair apart. A fleet whose first options are all
apart keeps them. The options left are bits of Python ints (the same search, in the same
order, as on boolean arrays).
"""

from __future__ import annotations

import math
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .separation import flights, pair_minima, positions

BAND = 0.2  # sampled distances within this fraction of the separation above it are computed exactly
NODES = 20_000  # choices the search may try at one arrival time before it gives up
MAX_SAMPLES = 20_000  # samples of a flight: T * 2 v_max / (BAND * separation) at most (memory)
_BLOCK = 1 << 21  # differences held at once when two vehicles' options are compared (32 MiB)
_CLOCK = 256  # tries of the search between two looks at a budget's clock
_SPAN = 16  # samples per block of time over which two vehicles' boxes are compared first
_MARGIN = 1e-9  # relative: boxes this much farther apart than needed, against the rounding of distances


class Compatibility:
    """For options ``options[i]`` (lists of paths) flown at ``speeds`` over ``[0, horizon]``:
    ``distance[i, j]``, an ``(n_i, n_j)`` array of the closest approach of option ``a`` of
    ``i`` and option ``b`` of ``j``: exact from ``separation`` to ``separation * (1 +
    BAND)``; below ``separation`` the smallest sampled distance, at most ``BAND *
    separation`` above the exact one; at or above ``separation * (1 + BAND)`` a sampled
    distance they reach (or ``inf`` where their reaches are never that close at the same
    time), which proves them apart. ``apart[i, j] = distance[i, j] >= separation``, exact;
    both keyed by every ordered pair.

    Two vehicles are compared sample by sample only over the ``_SPAN`` samples long blocks
    of time in which the boxes around all their options come closer than ``separation *
    (1 + BAND)``: elsewhere every sampled distance is at least that, so the others cannot
    change a distance below it (nor whether it is exact)."""

    def __init__(
        self,
        options: Sequence[Sequence],
        speeds: Union[Sequence[float], np.ndarray],
        horizon: float,
        separation: float,
        parting: np.ndarray,
        budget: Optional[Callable[[], None]] = None,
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
        # per vehicle and block of _SPAN samples, the box around all its options (n, blocks, 2)
        heads = np.arange(0, len(times), _SPAN)
        box_lo = [np.minimum.reduceat(w, heads, axis=1) for w in where]  # per option (n_i, blocks, 2)
        box_hi = [np.maximum.reduceat(w, heads, axis=1) for w in where]
        low = np.stack([b.min(axis=0) for b in box_lo])  # per vehicle, around all its options
        high = np.stack([b.max(axis=0) for b in box_hi])
        # blocks whose boxes are at least this far apart hold no sampled distance below separation + band
        reach = (separation + band) * (1.0 + _MARGIN)
        flat = [m for vehicle in moves for m in vehicle]
        first = np.cumsum([0] + self.sizes)
        self.distance: Dict[Tuple[int, int], np.ndarray] = {}
        exact_pairs: List[Tuple[int, int]] = []
        exact_at: List[Tuple[int, int, int, int]] = []
        leave: List[float] = []
        for i in range(n):
            if budget is not None:
                budget()
            gap = np.maximum(np.maximum(low[i + 1 :] - high[i], low[i] - high[i + 1 :]), 0.0)
            near = np.hypot(gap[..., 0], gap[..., 1]) < reach  # (n - i - 1, blocks)
            for j in range(i + 1, n):
                blocks = np.flatnonzero(near[j - i - 1])
                if parting[i, j]:  # every option pair is computed exactly: no sample is needed
                    d = np.full((self.sizes[i], self.sizes[j]), math.inf)
                    unsure = np.ones(d.shape, dtype=bool)
                elif not blocks.size:
                    d = np.full((self.sizes[i], self.sizes[j]), math.inf)
                    unsure = None
                else:
                    boxes = (box_lo[i][:, blocks], box_hi[i][:, blocks], box_lo[j][:, blocks], box_hi[j][:, blocks])
                    d = np.sqrt(_closest_samples(where[i], where[j], blocks, boxes, reach))
                    unsure = (d >= separation) & (d < separation + band)
                if unsure is not None:
                    for a, b in zip(*np.nonzero(unsure)):
                        exact_pairs.append((first[i] + a, first[j] + b))
                        exact_at.append((i, j, a, b))
                        leave.append(float(parting[i, j]))
                self.distance[i, j] = d
        if exact_pairs:
            exact, _ = pair_minima(flat, exact_pairs, horizon, leave, budget)
            for (i, j, a, b), value in zip(exact_at, exact):
                self.distance[i, j][a, b] = value
        for i, j in list(self.distance):
            self.distance[j, i] = self.distance[i, j].T
        self.apart = {key: d >= separation for key, d in self.distance.items()}


def _closest_samples(a: np.ndarray, b: np.ndarray, blocks: np.ndarray, boxes: tuple, reach: float) -> np.ndarray:
    """The smallest squared distance over the samples of every option of ``a`` (na, K, 2)
    and every option of ``b`` (nb, K, 2), (na, nb), looked for in the blocks of ``_SPAN``
    samples ``blocks`` where the two options' boxes (``boxes``: the lows and highs of
    ``a``'s and of ``b``'s options over those blocks, (n, len(blocks), 2) each) come closer
    than ``reach``; ``inf`` where they never do (every sample there is at least that far).
    A few blocks of option pairs at a time (``_BLOCK`` differences)."""
    lo_a, hi_a, lo_b, hi_b = boxes
    out = np.full((len(a), len(b)), np.inf)
    opt_a, opt_b, block = np.nonzero(_near(lo_a[:, None], hi_a[:, None], lo_b[None], hi_b[None], reach))
    if not block.size:
        return out
    # the samples of each near block of each option pair; a short last block repeats its last sample
    at = np.minimum(blocks[block][:, None] * _SPAN + np.arange(_SPAN), a.shape[1] - 1)
    step = max(1, _BLOCK // (2 * _SPAN))
    for k in range(0, len(block), step):
        part = slice(k, k + step)
        diff = a[opt_a[part, None], at[part]] - b[opt_b[part, None], at[part]]
        np.minimum.at(out, (opt_a[part], opt_b[part]), np.einsum("tkc,tkc->tk", diff, diff).min(axis=1))
    return out


def _near(lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray, reach: float) -> np.ndarray:
    """Whether the boxes ``[lo_a, hi_a]`` and ``[lo_b, hi_b]`` (``(..., 2)``, broadcasting)
    come closer than ``reach``."""
    gap = np.maximum(np.maximum(lo_b - hi_a, lo_a - hi_b), 0.0)
    return np.hypot(gap[..., 0], gap[..., 1]) < reach


def choose(
    fit: Compatibility,
    nodes: int = NODES,
    apart: Optional[dict] = None,
    budget: Optional[Callable[[], None]] = None,
) -> Optional[List[int]]:
    """One option per vehicle with every pair apart (see the module docstring; ``apart``
    replaces ``fit.apart``), or None when the search finds none within ``nodes`` tries
    (``budget``, if given, is called every ``_CLOCK`` tries: it raises to stop)."""
    apart = fit.apart if apart is None else apart
    n = len(fit.sizes)
    # the options as bits of Python ints (bit b: option b): the same search as on boolean
    # arrays, options in increasing order, at a fraction of the cost per node
    bits = {key: _row_bits(a) for key, a in apart.items()}
    chosen: Dict[int, int] = {}
    tried = 0

    def search(domains: List[int]) -> bool:
        nonlocal tried
        open_ = [i for i in range(n) if i not in chosen]
        if not open_:
            return True
        i = min(open_, key=lambda k: (domains[k].bit_count(), k))
        left = domains[i]
        while left:
            a = (left & -left).bit_length() - 1  # the lowest option left
            left &= left - 1
            tried += 1
            if tried > nodes:
                return False
            if budget is not None and not tried % _CLOCK:
                budget()
            narrowed = list(domains)
            for j in open_:
                if j != i:
                    narrowed[j] = domains[j] & bits[i, j][a]
                    if not narrowed[j]:
                        break
            else:
                chosen[i] = a
                if search(narrowed):
                    return True
                del chosen[i]
        return False

    if search([(1 << k) - 1 for k in fit.sizes]):
        return [chosen[i] for i in range(n)]
    return None


def _row_bits(apart: np.ndarray) -> List[int]:
    """Each row of a boolean ``(n_a, n_b)`` array as an int whose bit ``b`` is its entry ``b``."""
    if apart.shape[1] <= 62:  # sums of distinct powers of two below 2**62: exact in int64
        return (apart @ (1 << np.arange(apart.shape[1], dtype=np.int64))).tolist()
    return [int.from_bytes(row.tobytes(), "little") for row in np.packbits(apart, axis=1, bitorder="little")]


def widest(fit: Compatibility, separation: float, budget: Optional[Callable[[], None]] = None) -> List[int]:
    """A choice when none keeps every pair ``separation`` apart: the one that keeps them
    farthest apart, by bisection over the distances of ``fit`` below ``separation`` (these
    are sampled, within ``BAND * separation`` of exact). For the plan a failure reports."""
    levels = np.unique(np.concatenate([d[d < separation] for d in fit.distance.values()] + [[0.0]]))
    best = [0] * len(fit.sizes)
    lo, hi = 0, len(levels) - 1
    while lo <= hi:
        mid = (lo + hi) // 2
        if budget is not None:
            budget()
        apart = {key: d >= levels[mid] for key, d in fit.distance.items()}
        found = choose(fit, nodes=NODES // 100, apart=apart, budget=budget)
        if found is None:
            hi = mid - 1
        else:
            best, lo = found, mid + 1
    return best
