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
    st.none(), st.booleans(), st.integers(-10**20, 10**20), st.floats(allow_nan=True, allow_infinity=True),
    st.complex_numbers(max_magnitude=1e3), st.text(max_size=4), st.binary(max_size=4),
)
values = st.one_of(
    scalars,
    st.lists(scalars, max_size=4),
    st.lists(st.lists(st.floats(-10, 10), min_size=3, max_size=3), min_size=1, max_size=4),
    st.dictionaries(st.text(max_size=3), scalars, max_size=2),
    st.sets(st.integers(0, 5), max_size=3),
)
ARGS = ("dt", "speed", "radius", "arrival_time", "arrival_slack", "max_cycles", "n_neighbours", "feasibility_features",
        "pos_tol", "heading_tol", "collision_radius", "obstacles", "start_region", "min_separation",
        "formation_spacing", "formation_heading", "heading_weight", "shaping_gamma")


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


@given(starts=fleet_values, goals=fleet_values, speeds=number_values, radii=number_values,
       window=st.one_of(st.none(), values, st.tuples(st.floats(allow_nan=True), st.floats(allow_nan=True))),
       lower=scalars)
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
    for call in (lambda: batch.shortest_lengths(starts, goals, radius),
                 lambda: batch.feasible_lengths(starts, goals, radius),
                 lambda: batch_elongation.elongate(starts, goals, lengths, radius)):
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
    values, st.sampled_from([np.True_, np.array([True]), np.array(["0.5"]), np.array([0.5], dtype=object),
                             np.array([1j]), np.datetime64("2020-01-01"), np.timedelta64(1, "s"), 10**400]),
    st.floats(-2, 2), st.integers(0, 2), st.just(np.zeros(1, np.float32)),
)


def _is_a_number(action) -> bool:
    from planners.pose import holds_bool

    try:
        arr = np.asarray(action)
    except (TypeError, ValueError, OverflowError):
        return False
    return arr.dtype.kind in "iuf" and arr.size == 1 and not (isinstance(action, (list, tuple)) and holds_bool(action))


@given(action=action_values, action_type=st.sampled_from(["continuous", "discrete"]),
       front_end=st.sampled_from(["parallel", "aec", "Formation-v0", "Arrival-v0", "vector"]))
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
        fly = lambda: env.step(grid.astype(float) if _is_a_number(action) else grid)  # noqa: E731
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


simple_polygons = st.integers(3, 9).flatmap(lambda m: st.lists(
    st.tuples(st.floats(-3, 3, allow_nan=False), st.floats(-3, 3, allow_nan=False)), min_size=m, max_size=m))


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
