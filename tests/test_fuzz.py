"""Fuzz the public entry points with values of every kind: a clear ValueError and nothing
changed, or an answer that checks out. Hypothesis profiles (tests/conftest.py): ``ci``
(derandomised, the default under CI), ``dev`` and ``deep`` (``HYPOTHESIS_PROFILE=deep``)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from dubins_env import formation_v0
from planners import elongate, feasible_lengths, shortest_path, verify_path
from planners.errors import InfeasibleLengthError

# anything a caller might pass: numbers of every kind and size, and things that are not numbers
scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.complex_numbers(max_magnitude=1e3),
    st.text(max_size=4),
    st.binary(max_size=4),
)
values = st.one_of(
    scalars,
    st.lists(scalars, max_size=4),
    st.lists(st.lists(st.floats(-10, 10), min_size=3, max_size=3), min_size=1, max_size=4),
    st.dictionaries(st.text(max_size=3), scalars, max_size=2),
    st.sets(st.integers(0, 5), max_size=3),
)
ARGS = (
    "dt",
    "speed",
    "radius",
    "arrival_time",
    "arrival_slack",
    "max_cycles",
    "n_neighbours",
    "feasibility_features",
    "pos_tol",
    "heading_tol",
    "collision_radius",
    "obstacles",
    "start_region",
    "min_separation",
    "formation_spacing",
    "formation_heading",
    "heading_weight",
    "shaping_gamma",
)


def _flies(env) -> None:
    """A built env resets and flies a few steps with finite observations."""
    obs, infos = env.reset(seed=0)
    for _ in range(3):
        if not env.agents:
            break
        obs, *_ = env.step({a: np.zeros(1, np.float32) for a in env.agents})
        assert all(np.isfinite(o).all() for o in obs.values())


@given(name=st.sampled_from(ARGS), value=values)
def test_env_arguments_are_refused_clearly_or_work(name, value):
    kw = {"n_agents": 3, "formation": "line", name: value}
    try:
        env = formation_v0.parallel_env(**kw)
    except ValueError:
        return
    try:
        _flies(env)
    except ValueError as err:  # refused at reset (an arrival time that cannot be flown, a region too small...)
        assert str(err)


@given(key=st.sampled_from(["starts", "slots", "arrival_time"]), value=values)
def test_reset_options_are_refused_without_changing_the_env(key, value):
    env = formation_v0.parallel_env(n_agents=3, formation="line")
    env.reset(seed=0)
    env.step({a: np.full(1, 0.5, np.float32) for a in env.agents})
    before = (env.poses.copy(), env.slots.copy(), env.time, env.arrival_time, env.np_random.bit_generator.state)
    try:
        env.reset(options={key: value})
    except ValueError:
        after = (env.poses, env.slots, env.time, env.arrival_time, env.np_random.bit_generator.state)
        assert np.array_equal(before[0], after[0]) and np.array_equal(before[1], after[1])
        assert before[2:] == after[2:]
        return
    assert np.isfinite(env.poses).all() and env.arrival_time > 0


@given(action=values)
def test_actions_are_refused_clearly_or_flown(action):
    env = formation_v0.parallel_env(n_agents=2, formation="line")
    env.reset(seed=0)
    poses = env.poses.copy()
    try:
        obs, *_ = env.step({a: action for a in env.agents})
    except ValueError:
        assert np.array_equal(env.poses, poses)
        return
    assert all(np.isfinite(o).all() for o in obs.values())


poses = st.one_of(values, st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-20, 20)))


@given(start=poses, goal=poses, radius=st.one_of(scalars, st.floats(0.01, 100)))
def test_planners_refuse_clearly_or_return_a_verified_path(start, goal, radius):
    try:
        path = shortest_path(start, goal, radius)
        fs = feasible_lengths(start, goal, radius)
    except ValueError:
        return
    assert math.isfinite(path.length) and path.length == pytest.approx(fs.lm, rel=1e-9, abs=1e-9)
    verify_path(path, start, goal, float(radius), length=path.length)
    target = fs.lm + 7.0 * float(radius)
    try:
        longer = elongate(start, goal, target, radius)
    except InfeasibleLengthError:
        assert target not in fs
        return
    verify_path(longer, start, goal, float(radius), length=target)


fleet_values = st.one_of(
    values,
    st.lists(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=3, max_size=3), min_size=1, max_size=3),
    st.lists(st.lists(st.floats(-1e200, 1e200), min_size=3, max_size=3), min_size=1, max_size=3),
)
number_values = st.one_of(scalars, st.floats(1e-3, 1e3), st.lists(st.floats(0.1, 10), min_size=1, max_size=3))


@given(
    starts=fleet_values,
    goals=fleet_values,
    speeds=number_values,
    radii=number_values,
    window=st.one_of(st.none(), values, st.tuples(st.floats(allow_nan=True), st.floats(allow_nan=True))),
    lower=scalars,
)
def test_fleet_planners_refuse_clearly_or_answer(starts, goals, speeds, radii, window, lower):
    from planners import assign_slots, schedule_arrival

    try:
        plan = schedule_arrival(starts, goals, speeds, radii, window=window)
    except ValueError:
        pass
    else:
        for path, s, g, length, r in zip(plan.paths, starts, goals, plan.lengths, plan.radii):
            verify_path(path, s, g, r, length=length)
    try:
        assignment = assign_slots(starts, goals, speeds, radii, lower=lower)
    except ValueError:
        pass
    else:
        assert sorted(assignment.slot_of) == list(range(len(starts)))


@given(starts=values, goals=values, radius=number_values, lengths=values)
def test_batch_planners_refuse_clearly_or_answer(starts, goals, radius, lengths):
    from planners import batch, batch_elongation

    for call in (
        lambda: batch.shortest_lengths(starts, goals, radius),
        lambda: batch.feasible_lengths(starts, goals, radius),
        lambda: batch_elongation.elongate(starts, goals, lengths, radius),
    ):
        try:
            out = call()
        except ValueError:
            continue
        if isinstance(out, np.ndarray):
            assert np.isfinite(out).all()


@given(start=values, radius=scalars, segments=values, step=scalars)
def test_paths_and_samples_refuse_clearly_or_answer(start, radius, segments, step):
    from planners import Path

    try:
        path = Path(start, radius, segments)
    except ValueError:
        return
    try:
        poses = path.sample(step)
    except ValueError:
        return
    assert poses.shape[1] == 3 and np.isfinite(poses).all()


action_values = st.one_of(
    values,
    st.sampled_from(
        [
            np.True_,
            np.array([True]),
            np.array(["0.5"]),
            np.array([0.5], dtype=object),
            np.array([1j]),
            np.datetime64("2020-01-01"),
            np.timedelta64(1, "s"),
            10**400,
        ]
    ),
    st.floats(-2, 2),
    st.integers(0, 2),
    st.just(np.zeros(1, np.float32)),
)


def _is_a_number(action) -> bool:
    from planners.pose import holds_bool

    try:
        arr = np.asarray(action)
    except (TypeError, ValueError, OverflowError):
        return False
    return arr.dtype.kind in "iuf" and arr.size == 1 and not (isinstance(action, (list, tuple)) and holds_bool(action))


@given(
    action=action_values,
    action_type=st.sampled_from(["continuous", "discrete"]),
    front_end=st.sampled_from(["parallel", "aec", "Formation-v0", "Arrival-v0", "vector"]),
)
def test_every_front_end_flies_only_actions_that_are_numbers(action, action_type, front_end):
    import gymnasium as gym

    from dubins_env import FormationVectorEnv

    kw = dict(n_agents=2, formation="line", action_type=action_type)
    if front_end == "parallel":
        env = formation_v0.parallel_env(**kw)
        env.reset(seed=0)
        fly = lambda: env.step({a: action for a in env.agents})  # noqa: E731
        task = env.task
    elif front_end == "aec":
        env = formation_v0.env(**kw)
        env.reset(seed=0)
        fly = lambda: env.step(action)  # noqa: E731
        task = env.unwrapped.task
    elif front_end == "vector":
        env = FormationVectorEnv(1, **kw)
        env.reset(seed=0)
        grid = np.empty((1, 2), dtype=object)
        grid[0, 0] = grid[0, 1] = action
        number = np.full((1, 2), np.asarray(action).reshape(-1)[0]) if _is_a_number(action) else None
        fly = lambda: env.step(grid if number is None else number)  # noqa: E731
        task = env.task
    else:
        kw = dict(kw, n_agents=1) if front_end == "Arrival-v0" else kw
        kw.pop("formation") if front_end == "Arrival-v0" else None
        kw.pop("n_agents") if front_end == "Arrival-v0" else None
        env = gym.make(f"dubins_env/{front_end}", **kw).unwrapped
        env.reset(seed=0)
        fly = lambda: env.step(action if front_end == "Arrival-v0" else [action, action])  # noqa: E731
        task = env.task
    poses = task.fleet.poses.copy()
    try:
        fly()
    except ValueError:
        assert np.array_equal(task.fleet.poses, poses)  # a refused action moves nothing
        return
    assert _is_a_number(action), f"{front_end} flew {action!r}"
    assert np.isfinite(task.fleet.poses).all()


simple_polygons = st.integers(3, 9).flatmap(
    lambda m: st.lists(
        st.tuples(st.floats(-3, 3, allow_nan=False), st.floats(-3, 3, allow_nan=False)), min_size=m, max_size=m
    )
)


@given(poly=simple_polygons, points=st.lists(st.tuples(st.floats(-4, 4), st.floats(-4, 4)), min_size=1, max_size=20))
def test_obstacles_are_refused_unless_simple_and_then_touched_exactly(poly, points):
    from dubins_env.sim.collisions import ObstacleWorld, check_obstacles

    from .test_collisions import _disc_touches_polygon

    try:
        (arr,) = check_obstacles([poly])
    except ValueError as err:
        assert "simple polygon" in str(err) or "positive area" in str(err)
        return
    world = ObstacleWorld(0.25, [arr])
    for p in points:
        near_a_tie = min(abs(np.hypot(*(np.array(p) - v)) - 0.25) for v in arr) < 1e-6
        if not near_a_tie:
            edges = np.roll(arr, -1, axis=0) - arr
            lengths = np.maximum(np.einsum("ij,ij->i", edges, edges), 1e-300)  # a repeated vertex: a point
            t = np.clip(np.einsum("ij,ij->i", np.array(p) - arr, edges) / lengths, 0, 1)
            gap = np.hypot(*(np.array(p) - arr - t[:, None] * edges).T).min()
            if abs(gap - 0.25) > 1e-6:
                assert bool(world.touching(p)) == _disc_touches_polygon(p, 0.25, arr), (poly, p)


@given(seed=st.integers(0, 2**32 - 1), ulps=st.integers(-20_000, 20_000), n=st.integers(1, 4))
def test_a_window_and_schedule_at_accept_the_same_times(seed, ulps, n):
    # one tolerance rule for windows and sets: (T, T) near the earliest common time is a
    # window schedule_arrival takes exactly when schedule_at takes T (1e-12 is ~4500 ulps)
    from planners import schedule_arrival, schedule_at

    rng = np.random.default_rng(seed)
    starts = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(-4, 4, n)])
    goals = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(-4, 4, n)])
    speeds = rng.uniform(0.5, 2.0, n)
    t_m = schedule_arrival(starts, goals, speeds).arrival_time
    t = t_m + ulps * math.ulp(t_m)
    try:
        at = schedule_at(starts, goals, t, speeds).arrival_time
    except InfeasibleLengthError:
        at = None
    try:
        windowed = schedule_arrival(starts, goals, speeds, window=(t, t)).arrival_time
    except InfeasibleLengthError:
        windowed = None
    assert at == windowed and at in (None, t)


raw_segments = st.lists(
    st.tuples(
        st.sampled_from(["L", "R", "S"]),
        st.one_of(scalars, st.integers(10**300, 10**400), st.floats(0, 1e308)),
        st.one_of(scalars, st.just(math.inf), st.floats(0.5, 1e308)),
    ),
    max_size=4,
)


@given(segments=raw_segments)
def test_segments_paths_and_dicts_refuse_anything_but_numbers(segments):
    # strings, bools, ints beyond the float range, a missing radius, an infinite total:
    # a ValueError, or a path of float fields and a finite length (the same by every door)
    from planners import Path, Segment

    doors = {
        "Segment": lambda: Path((0.0, 0.0, 0.0), 0.5, [Segment(*s) for s in segments]),
        "Path": lambda: Path((0.0, 0.0, 0.0), 0.5, segments),
        "from_dict": lambda: Path.from_dict(
            {
                "start": [0.0, 0.0, 0.0],
                "radius": 0.5,
                "segments": [{"kind": k, "length": length, "radius": r} for k, length, r in segments],
            }
        ),
    }
    outcomes = {}
    for door, build in doors.items():
        try:
            path = build()
        except ValueError:
            outcomes[door] = None
            continue
        assert all(type(x) is float for seg in path.segments for x in seg[1:]) and math.isfinite(path.length)
        outcomes[door] = path
    # None is a straight's radius in a dict (to_dict writes it), not in a Segment
    if not any(r is None for _, _, r in segments):
        assert len({None if p is None else p for p in outcomes.values()}) == 1


def _refuses(call) -> bool:
    try:
        call()
    except ValueError:
        return True
    return False


@given(radius=st.one_of(scalars, st.floats(1e-110, 1e110), st.floats().map(np.float64)))
def test_empty_batches_refuse_the_radii_that_one_query_refuses(radius):
    # one number for every query (a list is one per query: it cannot fit both batches)
    from planners import batch, batch_elongation

    one, empty = (np.zeros((1, 3)), np.ones((1, 3))), (np.zeros((0, 3)), np.zeros((0, 3)))
    for call in (batch.shortest_lengths, batch.feasible_lengths):
        assert _refuses(lambda call=call: call(*empty, radius)) == _refuses(lambda call=call: call(*one, radius))
    assert _refuses(lambda: batch_elongation.elongate(*empty, np.zeros(0), radius)) == _refuses(
        lambda: batch.feasible_lengths(*one, radius)
    )


exponents = st.integers(-120, 110)


@given(
    xy=st.lists(st.tuples(st.floats(-1, 1), exponents), min_size=4, max_size=4),
    r_exp=exponents,
    headings=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
)
def test_the_scalar_and_the_batched_planners_refuse_the_same_poses(xy, r_exp, headings):
    # one domain: poses within MAX_COORD of the origin and within MAX_COORD turning radii of it
    from planners import batch, shortest_length

    (x0, y0, x1, y1) = (m * 10.0**e for m, e in xy)
    start, goal, radius = (x0, y0, headings[0]), (x1, y1, headings[1]), 10.0**r_exp
    scalar = _refuses(lambda: shortest_length(start, goal, radius))
    assert scalar == _refuses(lambda: feasible_lengths(start, goal, radius))
    assert scalar == _refuses(lambda: batch.shortest_lengths([start], [goal], radius))


@given(
    separation=st.one_of(st.floats(0.0, 1e-290), st.sampled_from([5e-324, 1e-310, 0.5])),
    speeds=st.one_of(st.just(1.0), st.floats(1e-320, 1e-90), st.floats(1e90, 1e308)),
)
def test_extreme_separations_and_speeds_are_refused_without_a_warning(separation, speeds):
    import warnings

    from planners import assign_slots, min_separation, schedule_arrival, shortest_path

    starts, goals = (
        [(0.0, 0.0, 0.0), (4.0, 0.0, 1.0), (0.0, 4.0, 2.0)],
        [(1.0, 1.0, 0.0), (3.0, 1.0, 0.0), (2.0, 3.0, 0.0)],
    )
    paths = [shortest_path(s, g) for s, g in zip(starts, goals)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call in (
            lambda: schedule_arrival(starts, goals, speeds, separation=separation),
            lambda: assign_slots(starts, goals, speeds, separation=separation),
            lambda: min_separation(paths, speeds),
        ):
            _refuses(call)


@given(
    pair=st.tuples(
        st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-7, 7)),
        st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-7, 7)),
    ),
    radius=st.floats(0.01, 100),
    log_ratio=st.floats(-1, 60),
)
def test_huge_lengths_are_refused_or_end_on_the_goal(pair, radius, log_ratio):
    # a length of up to 1e60 times the problem's scale: a ValueError, or a path that ends
    # within 1e-9 of the scale of the goal (verify_path's tolerance no longer grows with it)
    from planners import batch_elongation, schedule_at
    from planners.pose import problem_scale

    start, goal = pair
    scale = problem_scale(start, goal, radius)
    length = scale * 10.0**log_ratio
    for build in (
        lambda: elongate(start, goal, length, radius),
        lambda: batch_elongation.elongate([start], [goal], [length], radius)[0],
        lambda: schedule_at([start], [goal], length, radii=radius).paths[0],
    ):
        try:
            path = build()
        except ValueError:
            continue
        end = verify_path(path, start, goal, radius, length=length)
        assert math.hypot(end.x - goal[0], end.y - goal[1]) <= 1e-9 * scale
        assert math.hypot(path.end.x - goal[0], path.end.y - goal[1]) <= 1e-9 * scale


@given(
    pair=st.tuples(
        st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-7, 7)),
        st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-7, 7)),
    ),
    extra=st.floats(0, 40),
    count=st.integers(1, 200_000),
)
def test_sample_is_pose_at_of_linspace_in_bounded_memory(pair, extra, count):
    # sample is evaluated a chunk at a time: the same poses to the bit as pose_at of the
    # whole np.linspace, and a peak within 1.5x the result (it was 3.6x)
    import tracemalloc

    start, goal = pair
    fs = feasible_lengths(start, goal)
    path = elongate(start, goal, fs.next_feasible(fs.lm + extra))
    if path.length == 0.0:
        return
    step = path.length / (count + 0.5)
    tracemalloc.start()
    try:
        poses = path.sample(step)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert np.array_equal(poses, path.pose_at(np.linspace(0.0, path.length, len(poses))))
    assert peak <= 1.5 * poses.nbytes + (8 << 20)  # + one chunk's temporaries (~5 MB)


@given(
    centres=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
    phases=st.tuples(st.floats(-4, 4), st.floats(-4, 4)),
    turns=st.tuples(st.sampled_from("LR"), st.sampled_from("LR")),
    radius=st.floats(0.3, 3.0),
    same_rate=st.booleans(),
    log_length=st.floats(0, 6),
)
def test_long_arcs_are_answered_in_bounded_memory_or_refused(centres, phases, turns, radius, same_rate, log_length):
    # two vehicles circling for up to 1e6: at one rate the first period answers, at two
    # rates the work cap (MAX_CUTS) refuses what it cannot do in bounded time; memory
    # stays bounded either way (it grew by ~330 bytes per 0.1 rad turned)
    import tracemalloc

    from planners import Path, Segment, min_separation

    length = 10.0**log_length
    a = Path((0.0, 0.0, phases[0]), 1.0, (Segment(turns[0], length, 1.0),))
    r_b = radius if same_rate else radius * 1.01
    b = Path((*centres, phases[1]), r_b, (Segment(turns[1], length * r_b / radius, r_b),))
    speeds = [1.0, radius]  # rates 1 and radius / r_b
    tracemalloc.start()
    try:
        got = min_separation([a, b], speeds)
    except ValueError as err:
        assert "MAX_CUTS" in str(err) and not same_rate
        return
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peak < 150e6
    # never closer than the two circles are, and no farther than dense sampling of the start
    ca = np.array(Path((0.0, 0.0, phases[0]), 1.0, ()).start[:2]) + (
        (-math.sin(phases[0]), math.cos(phases[0])) if turns[0] == "L" else (math.sin(phases[0]), -math.cos(phases[0]))
    )
    cb = np.array(centres) + r_b * (
        np.array(
            (-math.sin(phases[1]), math.cos(phases[1]))
            if turns[1] == "L"
            else (math.sin(phases[1]), -math.cos(phases[1]))
        )
    )
    gap = np.hypot(*(ca - cb))
    floor = max(gap - 1.0 - r_b, abs(1.0 - r_b) - gap, 0.0)
    t = np.linspace(0.0, min(length, 4 * 2 * math.pi), 20_001)
    xy = [p.pose_at(np.minimum(v * t, p.length))[:, :2] for p, v in zip((a, b), speeds)]
    sampled = np.hypot(*(xy[0] - xy[1]).T).min()
    assert floor - 1e-9 <= got.distance <= sampled + 1e-9


@given(max_seconds=st.one_of(scalars, st.floats(1e-9, 1e-2)), seed=st.integers(0, 3))
def test_a_search_budget_is_refused_clearly_or_kept(max_seconds, seed):
    # any value: a ValueError naming it, or a search that ends (a plan, an infeasible fleet,
    # or the budget spent) within a second of the budget
    import time

    from planners import schedule_arrival
    from planners.pose import is_real

    rng = np.random.default_rng(seed)
    starts = np.column_stack([rng.uniform(-4, 4, (8, 2)), rng.uniform(-3, 3, 8)])
    goals = np.column_stack([rng.uniform(-2, 2, (8, 2)), np.zeros(8)])
    started = time.monotonic()
    try:
        schedule_arrival(starts, goals, separation=0.55, max_seconds=max_seconds)
    except ValueError as err:
        assert "max_seconds" in str(err) or isinstance(err, InfeasibleLengthError)
    if is_real(max_seconds) and 0 < max_seconds < 1:
        assert time.monotonic() - started < max_seconds + 1.0
