"""The checks of user arguments that every front end shares: numbers, counts, seeds,
choices and option dicts. Each refuses a bad value with a ``ValueError`` that names the
argument, what was given and what is allowed, and returns the value as the env keeps it.
"""

from __future__ import annotations

import argparse
import math
from typing import Any, Dict, Optional, Sequence

import numpy as np

from planners.pose import holds_bool, real

MAX_MAGNITUDE = 1e9  # lengths, speeds and times an argument may have (float32 observations keep 7 digits)


def is_integer(value: Any) -> bool:
    """True for a Python or numpy integer; False for bools and everything else."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def positive(value: Any, name: str, allow_zero: bool = False) -> float:
    v = real(value, name)
    if abs(v) > MAX_MAGNITUDE:
        raise ValueError(f"{name} must be at most {MAX_MAGNITUDE:.0e} (observations are float32); got {value!r}")
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ValueError(f"{name} must be {'>= 0' if allow_zero else '> 0'} and finite; got {value!r}")
    return v


def count(value: Any, name: str, low: int, high: Optional[int] = None, allowed: Optional[str] = None) -> int:
    """An integer (Python or numpy, not a bool) in ``[low, high]``, as a Python int; the
    message says ``allowed`` (default: "an integer >= low", or "from low to high")."""
    if not is_integer(value) or value < low or (high is not None and value > high):
        if allowed is None:
            allowed = f"an integer >= {low}" if high is None else f"an integer from {low} to {high:,}"
        raise ValueError(f"{name} must be {allowed}; got {value!r}")
    return int(value)


def finite(value: Any, name: str) -> float:
    v = real(value, name)
    if not (math.isfinite(v) and abs(v) <= MAX_MAGNITUDE):
        raise ValueError(f"{name} must be finite and at most {MAX_MAGNITUDE:.0e} in size; got {value!r}")
    return v


def scaled(values: np.ndarray, name: str) -> np.ndarray:
    """Per-vehicle speeds or radii within the supported scale."""
    if np.any(values > MAX_MAGNITUDE) or np.any(values < 1.0 / MAX_MAGNITUDE):
        raise ValueError(f"{name} must lie in [{1.0 / MAX_MAGNITUDE:.0e}, {MAX_MAGNITUDE:.0e}]; got {values.tolist()}")
    return values


def region(value: Any) -> tuple:
    if isinstance(value, (str, bytes, dict, set)) or np.ndim(value) != 1 or len(value) != 4:
        raise ValueError(f"start_region must be four numbers (xmin, xmax, ymin, ymax); got {value!r}")
    xmin, xmax, ymin, ymax = (finite(v, "start_region") for v in value)
    if not (xmin < xmax and ymin < ymax):
        raise ValueError(f"start_region must be (xmin, xmax, ymin, ymax) with min < max; got {tuple(value)}")
    return xmin, xmax, ymin, ymax


def choice(value: Any, allowed: Sequence[Any], name: str) -> Any:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}; got {value!r}")
    return value


NUMBER_KINDS = "iuf"  # numpy dtype kinds of real numbers: signed and unsigned integers, floats


def numbers(value: Any, name: str) -> np.ndarray:
    """``value`` as an array of real numbers (integers or floats, as given: not converted);
    refuses bools, strings, complex numbers, dates, objects and ``None``, naming the dtype."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError, OverflowError):  # ragged nestings
        raise ValueError(f"{name} must be numbers; got {value!r}") from None
    if arr.dtype.kind not in NUMBER_KINDS:
        raise ValueError(f"{name} must be numbers (integers or floats); got dtype {arr.dtype}: {value!r}")
    if isinstance(value, (list, tuple)) and holds_bool(value):  # numpy made them 1 or 0 beside the numbers
        raise ValueError(f"{name} must be numbers (integers or floats), not bools; got {value!r}")
    return arr


def flag(value: Any, name: str) -> bool:
    """``True`` or ``False`` (a Python or numpy bool), as a Python bool."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False; got {value!r}")
    return bool(value)


def seed(value: Any, allowed: str = "None or an integer >= 0", allow_none: bool = True) -> Optional[int]:
    """A seed: ``None`` (when ``allow_none``) or an integer >= 0; the message says ``allowed``."""
    if value is None and allow_none:
        return None
    if not is_integer(value) or value < 0:
        raise ValueError(f"seed must be {allowed}; got {value!r}")
    return int(value)


def options(value: Any, allowed: str) -> Dict[str, Any]:
    """Reset options: ``None`` (no options) or a dict, as a new dict the caller may pop
    from; ``allowed`` says what may be in it. Unknown keys are the caller's to report."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"reset options must be a dict ({allowed}); got {value!r}")
    return dict(value)


# command-line options (argparse ``type=``): a bad value is one line of usage error, not a traceback


def _float_option(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def finite_float_option(text: str) -> float:
    """A finite number."""
    value = _float_option(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number: {text!r}")
    return value


def positive_float_option(text: str) -> float:
    """A finite number > 0."""
    value = _float_option(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number: {text!r}")
    return value


def nonnegative_float_option(text: str) -> float:
    """A finite number >= 0."""
    value = _float_option(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a number >= 0: {text!r}")
    return value


def integer_option(text: str, low: int) -> int:
    """An integer >= ``low``."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"must be an integer >= {low}: {text!r}")
    return value


def count_option(text: str) -> int:
    """An integer >= 0 (a seed, a number of neighbours)."""
    return integer_option(text, 0)


def positive_int_option(text: str) -> int:
    """An integer >= 1 (episodes, timesteps, envs, vehicles)."""
    return integer_option(text, 1)
