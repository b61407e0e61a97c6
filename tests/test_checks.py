"""dubins_env.checks: the argument checks every front end shares."""

import numpy as np
import pytest

from dubins_env import checks


@pytest.mark.parametrize("value", [0, 3, np.int64(7), np.uint8(2)])
def test_is_integer_takes_python_and_numpy_integers(value):
    assert checks.is_integer(value)


@pytest.mark.parametrize("value", [True, np.bool_(False), 1.0, "1", None, np.float64(2.0), [1]])
def test_is_integer_refuses_bools_floats_and_the_rest(value):
    assert not checks.is_integer(value)


def test_count_returns_a_python_int_and_names_the_bound():
    assert checks.count(np.int32(5), "n", 1) == 5 and type(checks.count(np.int32(5), "n", 1)) is int
    with pytest.raises(ValueError, match=r"^n must be an integer >= 1; got 0$"):
        checks.count(0, "n", 1)
    with pytest.raises(ValueError, match=r"^n must be an integer from 1 to 10,000; got 10001$"):
        checks.count(10_001, "n", 1, 10_000)
    with pytest.raises(ValueError, match=r"^num_envs must be a positive integer; got True$"):
        checks.count(True, "num_envs", 1, allowed="a positive integer")


def test_seed_takes_none_or_a_non_negative_integer():
    assert checks.seed(None) is None and checks.seed(np.int64(3)) == 3
    with pytest.raises(ValueError, match=r"^seed must be None or an integer >= 0; got -1$"):
        checks.seed(-1)
    with pytest.raises(ValueError, match=r"^seed must be an integer >= 0 \(why\); got None$"):
        checks.seed(None, "an integer >= 0 (why)", allow_none=False)
    with pytest.raises(ValueError, match="got 1.5"):
        checks.seed(1.5)


def test_positive_finite_and_flag():
    assert checks.positive(0.0, "x", allow_zero=True) == 0.0
    for bad, message in (
        (0.0, "x must be > 0 and finite"),
        (float("inf"), r"x must be at most 1e\+09"),
        (-1.0, "x must be > 0 and finite"),
        (2e9, r"x must be at most 1e\+09 \(observations are float32\)"),
    ):
        with pytest.raises(ValueError, match=message):
            checks.positive(bad, "x")
    with pytest.raises(ValueError, match="x must be finite and at most 1e"):
        checks.finite(float("nan"), "x")
    assert checks.flag(np.bool_(True), "f") is True
    with pytest.raises(ValueError, match="^f must be True or False; got 1$"):
        checks.flag(1, "f")


def test_options_copies_a_dict_and_refuses_anything_else():
    given = {"a": 1}
    out = checks.options(given, "keys a")
    out.pop("a")
    assert given == {"a": 1} and checks.options(None, "keys a") == {}
    with pytest.raises(ValueError, match=r"^reset options must be a dict \(keys a\); got \[1\]$"):
        checks.options([1], "keys a")


def test_region_and_choice():
    assert checks.region((0, 1, 2, 3)) == (0.0, 1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match="with min < max"):
        checks.region((1, 0, 2, 3))
    with pytest.raises(ValueError, match="four numbers"):
        checks.region("abcd")
    assert checks.choice("a", ("a", "b"), "mode") == "a"
    with pytest.raises(ValueError, match=r"^mode must be one of \('a', 'b'\); got 'c'$"):
        checks.choice("c", ("a", "b"), "mode")
