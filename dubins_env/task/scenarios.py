"""Start configurations and arrival times.

The arrival time comes from the planner: vehicle ``i`` can arrive at time ``T`` exactly
when ``v_i * T`` is in its feasible set of lengths, so the earliest common time is the
smallest value in the intersection of the sets divided by the speeds.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from planners.batch import FeasibleBatch
from planners.feasible import FeasibleLengths
from planners.paper import CASES
from planners.pose import is_real
from planners.schedule import Schedule, earliest_arrival, schedule_apart

PAPER_SCENARIOS = {"paper-A": "A", "paper-B": "B", "paper-C": "C"}
SCENARIOS = ("random",) + tuple(PAPER_SCENARIOS)


def paper_starts(scenario: str) -> np.ndarray:
    """The paper's start poses of UAV 1..6 (its Tables 1-3) for ``"paper-A"``, ``"-B"``, ``"-C"``."""
    return np.array(CASES[PAPER_SCENARIOS[scenario]], dtype=float)


SMALL_FLEET = 32  # placed vehicles up to which random_starts compares in Python floats
JAMMING = 0.547  # the densest cover random sequential placement of discs reaches (Feder 1980)


def start_capacity(region: Sequence[float], min_separation: float) -> float:
    """About how many positions at least ``min_separation`` apart random placement fits in
    ``region``: the jamming density of random sequential adsorption over the region grown by
    half a separation on every side (positions may lie on its edge)."""
    xmin, xmax, ymin, ymax = (float(v) for v in region)
    if min_separation <= 0:
        return math.inf
    s = min_separation  # in ratios, so that no square overflows
    return JAMMING * 4.0 / math.pi * ((xmax - xmin) / s + 1.0) * ((ymax - ymin) / s + 1.0)


DEFAULT_START_REGION = (-5.0, 5.0, -5.0, 5.0)
START_FILL = 0.5  # the default region holds a fleet at most half as many as random placement fits


def default_start_region(n: int, min_separation: float) -> tuple:
    """The start region a fleet of ``n`` gets by default: ``DEFAULT_START_REGION``, or, when
    that holds fewer than ``n / START_FILL`` vehicles ``min_separation`` apart
    (:func:`start_capacity`), the square about the origin that holds that many, so that any
    fleet size is placed without jamming (with ``min_separation`` 1: 42 vehicles or fewer
    keep ``(-5, 5, -5, 5)``; 80 get about ``(-7.1, 7.1)`` squared)."""
    if min_separation <= 0 or n <= START_FILL * start_capacity(DEFAULT_START_REGION, min_separation):
        return DEFAULT_START_REGION
    # capacity = JAMMING 4 / pi (2 h / s + 1)^2 = n / START_FILL, solved for the half-width h
    side = math.sqrt(n / (START_FILL * JAMMING * 4.0 / math.pi))
    half = 0.5 * min_separation * (side - 1.0)
    return (-half, half, -half, half)


def random_starts(
    rng: np.random.Generator,
    n: int,
    region: Sequence[float],
    min_separation: float,
    max_tries: int = 200,
) -> np.ndarray:
    """``n`` poses uniform in ``region = (xmin, xmax, ymin, ymax)``, headings uniform in
    ``[0, 2*pi)``, every two positions at least ``min_separation`` apart (rejection sampling,
    at most ``max_tries * n + 1000`` draws). Raises ``ValueError`` at once when ``n`` is
    beyond :func:`start_capacity`, and after the draws when placement jams."""
    xmin, xmax, ymin, ymax = (float(v) for v in region)
    if not (xmin < xmax and ymin < ymax):
        raise ValueError(f"start_region must be (xmin, xmax, ymin, ymax) with min < max; got {tuple(region)}")
    capacity = start_capacity(region, min_separation)
    advice = "enlarge start_region or lower min_separation"
    if n > capacity:
        raise ValueError(
            f"start_region {tuple(region)} holds about {int(capacity)} vehicles {min_separation} apart "
            f"when they are placed at random; {n} were asked for: {advice}"
        )
    out = np.empty((n, 3))
    placed = 0
    sep2 = min_separation * min_separation
    uniform = _uniform(rng)
    points: list = []  # the first SMALL_FLEET positions again, as Python floats
    for _ in range(max_tries * n + 1000):
        x, y = uniform(xmin, xmax), uniform(ymin, ymax)
        if placed <= SMALL_FLEET:  # Python floats: faster than numpy calls on a handful
            close = False
            for px, py in points:
                if (px - x) * (px - x) + (py - y) * (py - y) < sep2:
                    close = True
                    break
            if close:
                continue
        else:
            dx, dy = out[:placed, 0] - x, out[:placed, 1] - y
            if np.min(dx * dx + dy * dy) < sep2:
                continue
        out[placed] = (x, y, uniform(0.0, 2 * math.pi))
        if placed < SMALL_FLEET:
            points.append((x, y))
        placed += 1
        if placed == n:
            return out
    raise ValueError(
        f"could not place {n} vehicles {min_separation} apart in start_region {tuple(region)} "
        f"(placed {placed}); {advice}"
    )


def _uniform(rng: np.random.Generator):
    """``rng.uniform`` for scalars: ``uniform(low, high)``, the same numbers from the same
    stream. Where this numpy computes ``uniform`` as ``low + (high - low) * random()`` (a
    multiply, then an add: :func:`_uniform_is_affine`), that is what it does, at a third of
    the cost of the call; elsewhere it is ``rng.uniform`` itself."""
    if not _uniform_is_affine():
        return rng.uniform
    random = rng.random
    return lambda low, high: low + (high - low) * random()


@functools.lru_cache(maxsize=1)
def _uniform_is_affine() -> bool:
    """Whether ``Generator.uniform(low, high)`` equals ``low + (high - low) * random()``
    computed in Python floats, on 1024 draws over four ranges: a build that fuses the
    multiply and the add (one rounding instead of two) differs in about a third of them."""
    drawn, raw = np.random.default_rng(20261215), np.random.default_rng(20261215)
    for low, high in ((-5.0, 5.0), (-3.7, 11.3), (0.0, 2.0 * math.pi), (1e-3, 7.5e5)):
        if [drawn.uniform(low, high) for _ in range(256)] != [low + (high - low) * u for u in raw.random(256).tolist()]:
            return False
    return True


FLEET_ARRIVAL_MODES = ("min", "separated")
SEPARATION_MARGIN = 0.05  # distance units kept beyond 2 collision radii by separated plans


def planned_separation(collision_radius: float, margin: float = SEPARATION_MARGIN) -> float:
    """The distance separated plans keep between vehicles of ``collision_radius``: two
    radii plus ``margin`` (for the flight's deviation from its path), 0 without collisions."""
    return 2.0 * float(collision_radius) + float(margin) if collision_radius > 0 else 0.0


def separated_plan(
    starts: np.ndarray,
    slots: np.ndarray,
    speeds: np.ndarray,
    radii: np.ndarray,
    separation: float,
    lower: Optional[float] = None,
) -> Schedule:
    """:func:`planners.schedule_arrival` kept ``separation`` apart from time ``lower`` on;
    when no plan up to its horizon keeps the fleet apart, the best one found (its
    ``min_separation`` then falls short of ``separation``)."""
    window = None if lower is None else (float(lower), math.inf)
    return schedule_apart(starts, slots, speeds, radii, window=window, separation=separation)


def check_arrival_time(spec: Any, modes: Sequence[str] = FLEET_ARRIVAL_MODES) -> Union[str, float]:
    """``spec`` checked once, for every env: one of ``modes`` (the fleets' ``"min"`` and
    ``"separated"``; Arrival-v0 has ``"min"``, ``"random"`` and ``"gap"``), or a positive
    finite number (returned as a float). Bools, strings of digits and everything else are
    refused."""
    allowed = " or ".join(repr(m) for m in modes) + " or a positive finite number"
    if isinstance(spec, str):
        if spec not in modes:
            raise ValueError(f"arrival_time must be {allowed}; got {spec!r}")
        return spec
    if not is_real(spec):
        raise ValueError(f"arrival_time must be {allowed}; got {spec!r}")
    t = float(spec)
    if not (math.isfinite(t) and t > 0):
        raise ValueError(f"arrival_time must be {allowed}; got {spec!r}")
    return t


def resolve_arrival_time(
    spec: Union[str, float], slack: float, sets: Sequence, speeds: np.ndarray
) -> Tuple[float, float]:
    """``(T, T_min)``: the episode's arrival time and the minimum common time of vehicles
    whose feasible sets of lengths are ``sets`` (one :class:`planners.FeasibleLengths` per
    vehicle, computed once by the caller) at ``speeds``.

    ``spec`` (checked by :func:`check_arrival_time`) ``"min"`` gives the earliest common
    feasible time at or after ``(1 + slack) * T_min`` (``slack = 0``: ``T = T_min``); a
    number gives exactly that time, solvable or not. (``"separated"`` is planned by the
    caller with :func:`separated_plan`; here it reads as ``"min"``.)
    """
    t_min = earliest_arrival(sets, speeds)
    if isinstance(spec, str):
        t = earliest_arrival(sets, speeds, lower=(1.0 + slack) * t_min) if slack else t_min
    else:
        t = spec
    if not t > 0:
        raise ValueError("every vehicle already sits on its slot: the arrival time would be 0")
    return t, t_min


def _earliest_in_all(low: np.ndarray, high: np.ndarray, second: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """Per fleet (rows), the smallest time ``>= lower`` in every vehicle's set of times
    ``[low, high] U [second, inf)`` (arrays (E, N); ``high = inf`` for one interval): the
    smallest of ``lower`` and the vehicles' lower bounds above it that lies in every set,
    which is what :func:`planners.schedule.earliest_arrival` finds by intersecting."""
    cands = np.concatenate([lower[:, None], low, second], axis=1)  # (E, 2 N + 1)
    c = cands[:, :, None]
    inside = (((c >= low[:, None, :]) & (c <= high[:, None, :])) | (c >= second[:, None, :])).all(axis=2)
    return np.where(inside & (cands >= lower[:, None]), cands, np.inf).min(axis=1)


def resolve_arrival_times(
    spec: Union[str, float], slack: float, feasible: FeasibleBatch, speeds: np.ndarray
) -> Tuple[np.ndarray, np.ndarray]:
    """:func:`resolve_arrival_time` for E fleets at once, the same times to the bit:
    ``feasible`` is a :class:`planners.batch.FeasibleBatch` of E * N sets (fleet by fleet),
    ``speeds`` (E, N). Returns ``(T, T_min)``, each (E,)."""
    e, n = speeds.shape
    factor = 1.0 / speeds  # lengths to times, as planners.intervals.scale() does it
    low, high, second = (np.reshape(x, (e, n)) * factor for x in (feasible.lm, feasible.first_hi, feasible.second_lo))
    t_min = _earliest_in_all(low, high, second, np.zeros(e))
    if isinstance(spec, str):
        t = _earliest_in_all(low, high, second, (1.0 + slack) * t_min) if slack else t_min
    else:
        t = np.full(e, float(spec))
    if not np.all(t > 0):
        raise ValueError("every vehicle already sits on its slot: the arrival time would be 0")
    return t, t_min


def draw_length(mode: str, fs: FeasibleLengths, rng: np.random.Generator, max_extra: float) -> Optional[float]:
    """The length Arrival-v0 flies for ``mode`` and the pair's feasible set ``fs``: ``"min"``
    its ``lm``; ``"random"`` uniform over the feasible lengths in ``[lm, lm + max_extra]``;
    ``"gap"`` uniform in the gap ``(l1, l2)``, or None when the pair has none."""
    if mode == "min":
        return fs.lm
    if mode == "gap":
        return float(rng.uniform(fs.l1, fs.l2)) if fs.has_gap and fs.l2 > fs.l1 else None
    top = fs.lm + max_extra
    pieces = [(lo, min(hi, top)) for lo, hi in fs.intervals if lo <= top]
    u = rng.uniform(0.0, sum(hi - lo for lo, hi in pieces))
    for lo, hi in pieces:
        if u <= hi - lo:
            return lo + u
        u -= hi - lo
    return pieces[-1][1]
