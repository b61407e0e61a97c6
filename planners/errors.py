"""The error raised when a requested length or time cannot be flown."""

from __future__ import annotations

from typing import Any, Optional


class InfeasibleLengthError(ValueError):
    """No curvature-bounded path (or common arrival) has the requested length or time.

    Attributes: ``quantity`` (``"length"``, or ``"time"`` for a schedule's arrival time),
    ``value`` (what was asked, in that quantity; ``length`` and ``time`` name it too, the
    other one is ``None``), ``below`` and ``above`` (the nearest feasible values under and
    over it, same quantity; ``None`` where there is none) and ``feasible`` (the
    :class:`~planners.FeasibleLengths`, or the common feasible times of a schedule, as
    intervals); ``plan``, for a separated schedule that was not found, the best
    :class:`~planners.Schedule` that was (its ``closest_approach`` short of the separation),
    else ``None``.
    """

    def __init__(
        self,
        message: str,
        *,
        length: Optional[float] = None,
        below: Optional[float] = None,
        above: Optional[float] = None,
        feasible: Any = None,
        time: Optional[float] = None,
        plan: Any = None,
    ):
        super().__init__(message)
        if length is not None and time is not None:
            raise ValueError("an InfeasibleLengthError is about a length or a time, not both")
        self.quantity = "time" if time is not None else "length"
        self.value = time if time is not None else length
        self.length, self.time = length, time
        self.below, self.above, self.feasible = below, above, feasible
        self.plan = plan

    @classmethod
    def for_length(cls, length: float, feasible: Any) -> "InfeasibleLengthError":
        """The error for one pose pair whose feasible set does not hold ``length``."""
        below = feasible.prev_feasible(length)
        above = feasible.next_feasible(length)
        spans = " U ".join(f"[{lo:.12g}, {hi:.12g}]" for lo, hi in feasible.intervals)
        below_txt = "none (it is shorter than the shortest path)" if below is None else f"{below:.12g}"
        return cls(
            f"no curvature-bounded path has length {length!r}: the feasible lengths are {spans}; "
            f"nearest feasible below: {below_txt}, above: {above:.12g}",
            length=length,
            below=below,
            above=above,
            feasible=feasible,
        )


class BudgetExceededError(InfeasibleLengthError):
    """A search ran out of the time it was given (``schedule_arrival(max_seconds=...)``)
    before it found a plan that keeps the fleet apart: an :class:`InfeasibleLengthError`
    whose ``plan`` is the best plan it had found (``None`` if it had finished none),
    ``budget`` the seconds it was given and ``attempts`` the arrival times it planned."""

    def __init__(self, message: str, *, budget: float, attempts: int, **kwargs: Any):
        super().__init__(message, **kwargs)
        self.budget, self.attempts = budget, attempts
