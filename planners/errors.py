"""The error raised when a requested length or time cannot be flown."""

from __future__ import annotations

from typing import Any, Optional


class InfeasibleLengthError(ValueError):
    """No curvature-bounded path (or common arrival) has the requested length or time.

    Attributes: ``length`` (what was asked; a time for a schedule), ``below`` and
    ``above`` (the nearest feasible values under and over it; ``None`` where there is
    none) and ``feasible`` (the :class:`~planners.FeasibleLengths`, or the common
    feasible times of a schedule, as intervals).
    """

    def __init__(self, message: str, *, length: Optional[float] = None, below: Optional[float] = None,
                 above: Optional[float] = None, feasible: Any = None):
        super().__init__(message)
        self.length, self.below, self.above, self.feasible = length, below, above, feasible

    @classmethod
    def for_length(cls, length: float, feasible) -> "InfeasibleLengthError":
        """The error for one pose pair whose feasible set does not hold ``length``."""
        below = feasible.prev_feasible(length)
        above = feasible.next_feasible(length)
        spans = " U ".join(f"[{lo:.12g}, {hi:.12g}]" for lo, hi in feasible.intervals)
        below_txt = "none (it is shorter than the shortest path)" if below is None else f"{below:.12g}"
        return cls(
            f"no curvature-bounded path has length {length!r}: the feasible lengths are {spans}; "
            f"nearest feasible below: {below_txt}, above: {above:.12g}",
            length=length, below=below, above=above, feasible=feasible,
        )
