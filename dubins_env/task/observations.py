"""The observation layout, written once: where each quantity sits in a vehicle's
observation (``7 + 4 k`` numbers, ``+ 3`` with the feasibility features, ``+ 2 k`` with the
neighbours' intent), and the table the env docstrings show. Everything else reads the
named slices of :class:`ObservationLayout`."""

from __future__ import annotations

from typing import NamedTuple

FEATURE_CAP = 100.0  # feasibility features are clipped to +-100 turning radii (+100 stands for +inf)
SLOT = 4  # the slot's x, y in the vehicle's frame, sin and cos of its heading offset
NEIGHBOUR = 4  # a neighbour's x, y in the vehicle's frame, sin and cos of its relative heading
FEATURES = 3  # (lm - b) / r, (l1 - b) / r, (l2 - b) / r
INTENT = 2  # a neighbour's last turn command, and its (lm - b) / r (its spare length negated)


class ObservationLayout(NamedTuple):
    """Where each quantity sits in a vehicle's observation (``k`` neighbours, features on
    or off); the env docstrings' table is :func:`observation_table`, made from this."""

    slot: slice  # slot x, y in the vehicle's frame, sin and cos of its heading offset
    time_to_go: int
    speed: int
    radius: int
    neighbours: slice  # 4 numbers a neighbour, nearest first
    feasibility: slice  # (lm - b) / r, (l1 - b) / r, (l2 - b) / r; empty when off
    intent: slice  # 2 numbers a neighbour, in the order of ``neighbours``; empty when off
    size: int

    @classmethod
    def make(cls, k: int, feasibility_features: bool, neighbour_intent: bool = False) -> "ObservationLayout":
        """The layout of ``k`` neighbours, with or without the feasibility features and the
        neighbours' intent: ``SLOT + 3 + NEIGHBOUR k (+ FEATURES) (+ INTENT k)`` numbers,
        ``7 + 4 k (+ 3) (+ 2 k)``. The intent comes last, so that turning it on moves nothing else."""
        time_to_go = SLOT  # then the speed and the radius
        own = time_to_go + 3
        end = own + NEIGHBOUR * k
        features = end + FEATURES * bool(feasibility_features)
        size = features + INTENT * k * bool(neighbour_intent)
        return cls(
            slice(0, SLOT),
            time_to_go,
            time_to_go + 1,
            time_to_go + 2,
            slice(own, end),
            slice(end, features),
            slice(features, size),
            size,
        )


def observation_table() -> str:
    """The observation table of the env docstrings, from :class:`ObservationLayout`."""
    base = ObservationLayout.make(0, False)
    rows = [
        (
            f"{base.slot.start}, {base.slot.start + 1}",
            "slot position in the vehicle's frame (x forward, y left)",
            "distance",
        ),
        (f"{base.slot.start + 2}, {base.slot.stop - 1}", "sin, cos of slot heading minus own heading", "-"),
        (f"{base.time_to_go}", "time to go, ``T - t``", "time"),
        (f"{base.speed}, {base.radius}", "own speed ``v_i``, own turning radius ``r_i``", "distance/time, distance"),
        (
            f"{base.neighbours.start} + 4j ... {base.neighbours.start + 3} + 4j",
            "neighbour ``j`` (nearest first): x, y in own frame, sin, cos of relative heading",
            "distance, -",
        ),
        (
            "last 3 (``feasibility_features=True``)",
            "``(lm - b) / r_i``, ``(l1 - b) / r_i``, ``(l2 - b) / r_i`` of the remaining problem (own pose to slot), "
            f"``b = v_i (T - t)``; clipped to ``[-{FEATURE_CAP:g}, {FEATURE_CAP:g}]``, "
            f"``+{FEATURE_CAP:g}`` for ``+inf``",
            "turning radii",
        ),
        (
            "last 2k (``neighbour_intent=True``)",
            "neighbour ``j`` (in the order above): its turn command of the last step (0 before the first), and "
            "its own first feasibility feature ``(lm_j - b_j) / r_j`` (its spare length negated), clipped as above",
            "-, turning radii",
        ),
    ]
    return "\n".join(
        ["| index | observation | unit |", "| --- | --- | --- |"] + [f"| {a} | {b} | {c} |" for a, b, c in rows]
    )
