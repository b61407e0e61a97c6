"""Oriented points in the plane and the checks every public function applies to them."""

from __future__ import annotations

import math
import numbers
import reprlib
from typing import TYPE_CHECKING, Any, NamedTuple, Sequence

if TYPE_CHECKING:  # numpy is imported where it is used: a pose needs none
    import numpy as np

MAX_COORD = 1e100  # |x|, |y| of a pose: their squares stay far from overflow
MAX_HEADING = 1e4  # |theta| in radians: beyond it float64 resolves the heading to worse than 2e-12
RADIUS_RANGE = (1e-100, 1e100)  # turning radii the closed forms evaluate without under- or overflow
# speeds (distance per time unit) of the fleet planners and min_separation: lengths (<= ~1e106)
# over speeds, and speeds times distances, stay far inside the float range
SPEED_RANGE = (1e-100, 1e100)


class Pose(NamedTuple):
    """An oriented point: position ``(x, y)`` in distance units and heading ``theta``.

    ``theta`` is in radians, counter-clockwise from the +x axis. Any function of this
    package that takes a pose also accepts any sequence of three finite numbers.
    """

    x: float
    y: float
    theta: float


NOT_A_POSE = (str, bytes, bytearray, dict, set, frozenset)


def is_real(value: object) -> bool:
    """True for a real number: int, float, a numpy integer or float (or a 0-d array of one);
    False for bools, strings, complex numbers and everything else."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return False
    if isinstance(value, numbers.Real):
        try:
            float(value)  # an int beyond the float range (10**400) is not a number we can use
        except OverflowError:
            return False
        return True
    dtype = getattr(value, "dtype", None)
    return getattr(value, "ndim", None) == 0 and dtype is not None and dtype.kind in "iuf"


def real(value: object, name: str) -> float:
    """``value`` as a float if :func:`is_real`, else ``ValueError`` naming ``name``."""
    if not is_real(value):
        raise ValueError(f"{name} must be a real number; got {value!r}")
    return float(value)  # type: ignore[arg-type]


def as_pose(value: Any, name: str = "pose") -> Pose:
    """Validate ``value`` as three finite numbers and return it as a :class:`Pose`.

    The heading is kept exactly as given (not wrapped), so nothing the caller passed is
    changed. Raises ``ValueError`` naming ``name`` when the value is not a sequence of
    three finite real numbers.
    """
    if type(value) in (Pose, tuple) and len(value) == 3:  # the common case, kept fast
        x, y, theta = value
        if type(x) is float and type(y) is float and type(theta) is float:
            if abs(x) <= MAX_COORD and abs(y) <= MAX_COORD and abs(theta) <= MAX_HEADING:
                return value if type(value) is Pose else Pose(x, y, theta)
            return _pose_in_range(x, y, theta, name, value)
    if isinstance(value, NOT_A_POSE):  # iterable, but not a sequence of coordinates
        raise ValueError(f"{name} must be a sequence of three numbers (x, y, theta); got {value!r}")
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of three numbers (x, y, theta); got {value!r}") from None
    if len(items) != 3:
        raise ValueError(f"{name} must have exactly three entries (x, y, theta); got {len(items)}: {value!r}")
    if not all(is_real(v) for v in items):  # no bools, strings, complex numbers or nested sequences
        raise ValueError(f"{name} entries must be real numbers; got {value!r}")
    x, y, theta = (float(v) for v in items)
    return _pose_in_range(x, y, theta, name, value)


def _pose_in_range(x: float, y: float, theta: float, name: str, value: object) -> Pose:
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(theta)):
        raise ValueError(f"{name} must have finite x, y and theta; got {value!r}")
    if abs(x) > MAX_COORD or abs(y) > MAX_COORD:
        raise ValueError(f"{name} must have |x|, |y| <= {MAX_COORD:.0e}; got {value!r}")
    if abs(theta) > MAX_HEADING:
        raise ValueError(
            f"{name} heading must lie within +-{MAX_HEADING:.0e} rad (wrap it first: float64 holds "
            f"larger angles too coarsely); got {value!r}"
        )
    return Pose(x, y, theta)


def check_radius(radius: object, name: str = "radius") -> float:
    """Return ``radius`` as a float, raising ``ValueError`` unless it lies in ``RADIUS_RANGE``."""
    if not is_real(radius):
        raise ValueError(f"{name} must be a positive finite number; got {radius!r}")
    r = float(radius)  # type: ignore[arg-type]
    if not (math.isfinite(r) and RADIUS_RANGE[0] <= r <= RADIUS_RANGE[1]):
        raise ValueError(
            f"{name} must be a positive number in [{RADIUS_RANGE[0]:.0e}, {RADIUS_RANGE[1]:.0e}]; got {radius!r}"
        )
    return r


def check_length(length: object, name: str = "length") -> float:
    """Return ``length`` as a float, raising ``ValueError`` unless it is finite and >= 0."""
    if not is_real(length):
        raise ValueError(f"{name} must be a finite number >= 0; got {length!r}")
    s = float(length)  # type: ignore[arg-type]
    if not (math.isfinite(s) and s >= 0.0):
        raise ValueError(f"{name} must be a finite number >= 0; got {length!r}")
    return s


def real_array(value: Any, name: str, copy: bool = True) -> np.ndarray:
    """``value`` as a float array (new, or with ``copy=False`` the input itself when it is
    one), refusing anything but real numbers (no bools, strings, complex numbers or objects;
    numpy would cast or coerce them). Raises ``ValueError``."""
    import numpy as np

    if isinstance(value, NOT_A_POSE):
        raise ValueError(f"{name} must be an array of real numbers; got {value!r}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers; got {value!r}") from None
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name} must hold real numbers; got dtype {arr.dtype} from {value!r}")
    if isinstance(value, (list, tuple)) and holds_bool(value):  # numpy made it 1.0 or 0.0 beside the numbers
        raise ValueError(f"{name} must hold real numbers, not bools; got {reprlib.repr(value)}")
    return arr.astype(float, copy=copy)


def holds_bool(value: Any) -> bool:
    """Whether nested lists or tuples hold a bool (Python's, numpy's, or an array of them)."""
    import numpy as np

    stack = [value]
    while stack:
        for x in stack.pop():
            kind = type(x)
            if kind is float or kind is int:  # the common case first: about 30 ns an entry
                continue
            if isinstance(x, (list, tuple)):
                stack.append(x)
            elif kind is bool or isinstance(x, np.bool_) or (isinstance(x, np.ndarray) and x.dtype.kind == "b"):
                return True
    return False


def per_vehicle(value: Any, n: int, name: str) -> np.ndarray:
    """``value`` as an (n,) float array of positive finite numbers: a number is repeated,
    a sequence must have one entry per vehicle. Raises ``ValueError`` naming ``name``."""
    import numpy as np

    arr = real_array(value, name)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a number or one number per vehicle ({n}); got shape {arr.shape}")
    if not (np.all(np.isfinite(arr)) and np.all(arr > 0)):
        raise ValueError(f"{name} must be positive and finite; got {value!r}")
    return arr


def check_speeds(speeds: np.ndarray, name: str = "speeds") -> np.ndarray:
    """``speeds`` (an array of positive finite numbers, as :func:`per_vehicle` gives them)
    if every one lies in ``SPEED_RANGE``, else ``ValueError`` naming ``name``."""
    lo, hi = SPEED_RANGE
    if speeds.size and not (speeds.min() >= lo and speeds.max() <= hi):
        raise ValueError(f"{name} must lie in [{lo:.0e}, {hi:.0e}] (distance per time unit); got {speeds!r}")
    return speeds


def check_reach(start: Pose, goal: Pose, radius: float) -> None:
    """``ValueError`` unless ``start`` and ``goal`` (checked poses) lie within ``MAX_COORD``
    turning radii ``radius`` of the origin: the domain of :func:`planners.batch.as_queries`,
    tested as it does (so that the scalar and the batched planners refuse the same queries)."""
    top = max(abs(start.x), abs(start.y), abs(start.theta), abs(goal.x), abs(goal.y), abs(goal.theta))
    if top > MAX_COORD * radius:  # the batch's first test (headings, below MAX_COORD, are in its maximum)
        reach = max(abs(start.x), abs(start.y), abs(goal.x), abs(goal.y))
        if reach / radius > MAX_COORD:
            raise ValueError(
                f"start and goal must lie within {MAX_COORD:.0e} turning radii of the origin; got "
                f"{reach:.6g} from it at radius {radius:.6g} ({reach / radius:.3g} radii)"
            )


def pose_array(value: Any, n: int, name: str) -> np.ndarray:
    """``value`` as a new (n, 3) float array of finite poses: an array or nested sequence of
    real numbers (no bools, complex numbers, strings or other objects) of exactly that
    shape; one pose is not repeated. Raises ``ValueError`` naming ``name``."""
    import numpy as np

    arr = real_array(value, name)
    if arr.shape != (n, 3):
        raise ValueError(f"{name} must have shape ({n}, 3), one pose (x, y, theta) per vehicle; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; got {value!r}")
    return arr


def problem_scale(start: Sequence[float], goal: Sequence[float], radius: float) -> float:
    """The distance scale that relative tolerances refer to: the radius or the largest coordinate."""
    return max(radius, abs(start[0]), abs(start[1]), abs(goal[0]), abs(goal[1]))
