"""task.scenarios: start poses (random and the paper's) and the arrival time rules."""

import math

import numpy as np
import pytest

from dubins_env import formation_v0
from planners import feasible_lengths
from planners.paper import CASES, MIN_COMMON

BOX = (-5.0, 5.0, -5.0, 5.0)  # the default region of fleets up to 42


def test_a_start_region_too_small_for_the_fleet_fails_at_once():
    # refused before a single draw (the message names the capacity), not after a long search
    with pytest.raises(ValueError, match="holds about 84 vehicles"):
        formation_v0.parallel_env(n_agents=90, formation="line", start_region=BOX).reset(seed=0)
    with pytest.raises(ValueError, match="could not place 82"):  # within the estimate, but the draws jam
        formation_v0.parallel_env(n_agents=82, formation="line", start_region=BOX).reset(seed=0)


def _reference_starts(rng, n, region, min_separation, max_tries=200):
    """random_starts as its docstring states it: scalar rng.uniform calls, in their order."""
    xmin, xmax, ymin, ymax = region
    out = []
    for _ in range(max_tries * n + 1000):
        x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
        if any((px - x) ** 2 + (py - y) ** 2 < min_separation**2 for px, py, _ in out):
            continue
        out.append((x, y, rng.uniform(0.0, 2 * math.pi)))
        if len(out) == n:
            return np.array(out)
    raise ValueError("jammed")


@pytest.mark.parametrize(
    "case",
    [
        (6, (-5.0, 5.0, -5.0, 5.0), 1.0),
        (12, (-3.0, 3.0, -2.0, 4.0), 1.0),
        (1, (-1.0, 1.0, -1.0, 1.0), 0.0),
        (8, (-2.0, 2.0, -2.0, 2.0), 1.3),
        (11, (-2.0, 2.0, -2.0, 2.0), 1.3),
        (3, (0.0, 1e-9, 0.0, 1.0), 0.0),
    ],
)
@pytest.mark.parametrize("bits", [np.random.PCG64, np.random.MT19937])
def test_random_starts_draw_what_scalar_uniform_calls_draw(case, bits):
    """The starts, and where they leave the generator, are those of rng.uniform called one draw
    at a time (the fast path computes the same numbers; a jam raises after the same draws)."""
    from dubins_env.task.scenarios import random_starts

    for seed in range(40):
        mine, theirs = np.random.Generator(bits(seed)), np.random.Generator(bits(seed))
        try:
            got = random_starts(mine, *case, max_tries=20)
        except ValueError:
            got = None
        try:
            want = _reference_starts(theirs, *case, max_tries=20)
        except ValueError:
            want = None
        assert (got is None) == (want is None)
        if got is not None:
            assert got.tobytes() == want.tobytes()
        assert mine.random() == theirs.random()


@pytest.mark.parametrize("case", "ABC")
def test_paper_scenarios_start_exactly_and_use_the_minimum_common_time(case):
    env = formation_v0.parallel_env(scenario=f"paper-{case}")
    env.reset(seed=0)
    assert np.array_equal(env.poses, np.array(CASES[case]))
    assert env.arrival_time == pytest.approx(MIN_COMMON[case], abs=5e-5)
    assert env.arrival_time == env.min_common_time


def test_arrival_times_are_checked_by_one_rule_in_every_env():
    import gymnasium as gym

    for bad in (True, "3", "gap", -1.0, float("nan"), [1.0]):
        with pytest.raises(ValueError, match="arrival_time must be 'min' or 'separated' or a positive finite number"):
            formation_v0.parallel_env(arrival_time=bad)
    for bad in (True, "3", "soon", 0.0, float("inf")):
        with pytest.raises(ValueError, match="arrival_time must be 'random' or 'min' or 'gap' or a positive"):
            gym.make("dubins_env/Arrival-v0", arrival_time=bad)
    env = gym.make("dubins_env/Arrival-v0")
    with pytest.raises(ValueError, match="arrival_time must be"):
        env.reset(seed=0, options={"arrival_time": True})


def test_slack_and_fixed_arrival_times():
    base = formation_v0.parallel_env(scenario="paper-B")
    base.reset(seed=0)
    slack = formation_v0.parallel_env(scenario="paper-B", arrival_slack=0.1)
    slack.reset(seed=0)
    assert slack.arrival_time >= 1.1 * base.arrival_time - 1e-12
    for s, g in zip(slack.poses, slack.slots):
        assert slack.arrival_time in feasible_lengths(s, g)
    fixed = formation_v0.parallel_env(scenario="paper-B", arrival_time=5.0)
    fixed.reset(seed=0)
    assert fixed.arrival_time == 5.0 and fixed.min_common_time == base.arrival_time


def test_the_default_start_region_grows_with_the_fleet_and_only_past_42():
    from dubins_env.task.config import TaskConfig
    from dubins_env.task.scenarios import DEFAULT_START_REGION, START_FILL, default_start_region, start_capacity

    assert TaskConfig(n_agents=42).start_region == DEFAULT_START_REGION  # what every fleet up to 42 had
    for n in (43, 80, 500, 2000):
        region = default_start_region(n, 1.0)
        assert region[1] > 5.0 and START_FILL * start_capacity(region, 1.0) == pytest.approx(n)
    # and such fleets are placed by the envs at their defaults; a region given is kept
    env = formation_v0.parallel_env(n_agents=80)
    env.reset(seed=0)
    assert len(env.agents) == 80
    assert TaskConfig(n_agents=80, start_region=(-20, 20, -20, 20)).start_region == (-20.0, 20.0, -20.0, 20.0)


def test_the_command_line_takes_a_start_region(capsys):
    from dubins_env.cli import main

    argv = ["evaluate", "--policy", "random", "--scenario", "random", "--n-agents", "80", "--episodes", "1", "--json"]
    assert main(argv + ["--dt", "1.0"]) == 0
    assert main(argv + ["--dt", "1.0", "--start-region", "-2", "2", "-2", "2"]) == 2  # 80 do not fit in 4 x 4
    assert "start_region (-2.0, 2.0, -2.0, 2.0) holds about" in capsys.readouterr().err
    assert main(["evaluate", "--scenario", "paper-A", "--start-region", "0", "1", "0", "1"]) == 2
    assert "--start-region goes with a random scenario" in capsys.readouterr().err
