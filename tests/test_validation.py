"""Bad input gets a ValueError that says what was wrong, from every public function."""

import math

import numpy as np
import pytest

from planners import (
    dubins_paths,
    elongate,
    feasible_lengths,
    shortest_length,
    shortest_path,
)

GOOD = (0.0, 0.0, 0.0)
BAD_POSES = [
    ((math.nan, 0, 0), "finite"),
    ((0, math.inf, 0), "finite"),
    ((0, 0, -math.inf), "finite"),
    ((0, 0), "three"),
    ((0, 0, 0, 0), "three"),
    (np.zeros((3, 1)), "real numbers"),
    ("abc", "sequence"),
    (b"abc", "sequence"),
    ({1.0, 2.0, 3.0}, "sequence"),
    ({0: 0.0, 1: 0.0, 2: 0.0}, "sequence"),
    ((True, 0.0, 0.0), "real numbers"),
    (("1", "2", "3"), "real numbers"),
    ((1j, 0.0, 0.0), "real numbers"),
    (np.array([0, 0, 1j]), "real numbers"),
    (5.0, "sequence"),
    (None, "sequence"),
]
FUNCS = [shortest_path, shortest_length, dubins_paths, feasible_lengths]


@pytest.mark.parametrize("func", FUNCS)
@pytest.mark.parametrize("bad, match", BAD_POSES)
def test_bad_poses(func, bad, match):
    with pytest.raises(ValueError, match=match):
        func(bad, GOOD)
    with pytest.raises(ValueError, match="goal"):
        func(GOOD, bad)
    with pytest.raises(ValueError, match="start"):
        elongate(bad, GOOD, 1.0)


@pytest.mark.parametrize("func", FUNCS)
@pytest.mark.parametrize("radius", [0.0, -1.0, math.nan, math.inf, "one", None, True, "1.0", 1 + 0j, [1.0]])
def test_bad_radius(func, radius):
    with pytest.raises(ValueError, match="radius"):
        func(GOOD, (1, 1, 1), radius)


@pytest.mark.parametrize("length", [math.nan, -1.0, math.inf, -math.inf, "long", None, True, "9", 9 + 0j])
def test_bad_length(length):
    with pytest.raises(ValueError, match="length"):
        elongate(GOOD, (5, 0, 0), length)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"feasibility_features": "no"}, "feasibility_features"),
        ({"feasibility_features": 1}, "feasibility_features"),
        ({"radius": True}, "radius"),
        ({"speed": "1.0"}, "speed"),
        ({"speed": [1, 1, 1 + 1j]}, "speed"),
        ({"dt": "0.05"}, "dt"),
        ({"pos_tol": True}, "pos_tol"),
        ({"arrival_time": True}, "arrival_time"),
        ({"arrival_time": "3"}, "arrival_time"),
    ],
)
def test_env_arguments_of_the_wrong_kind_are_refused(kw, match):
    from dubins_env import formation_v0

    with pytest.raises(ValueError, match=match):
        formation_v0.parallel_env(n_agents=3, formation="line", **kw)


def test_numbers_of_every_real_kind_are_accepted():
    from fractions import Fraction

    from dubins_env import formation_v0

    pose = (np.float32(1.0), np.int64(2), Fraction(1, 2))
    assert shortest_length(pose, (np.array(4.0), 0, 0), radius=np.float16(1.0)) > 0
    env = formation_v0.parallel_env(
        n_agents=2, formation="line", dt=np.float32(0.25), radius=np.array([1, 2]), feasibility_features=np.bool_(True)
    )
    assert env.dt == 0.25 and env.config.feasibility_features is True


def test_numpy_and_list_poses_are_accepted_and_not_changed():
    start = np.array([0.0, 0.0, 7.0])
    goal = [3, 4, -1]
    path = shortest_path(start, goal)
    assert path.start.theta == 7.0  # the heading the caller gave is kept, not wrapped
    assert list(start) == [0.0, 0.0, 7.0] and goal == [3, 4, -1]


def test_the_core_never_imports_the_rl_libraries():
    import subprocess
    import sys

    code = (
        "import sys, planners, dubins_env, dubins_env.envs.formation_vector, dubins_env.baselines.evaluation, dubins_env.cli; "  # noqa: E501
        "print(sorted(m for m in ('torch', 'stable_baselines3', 'supersuit', 'ray') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"start_region": (0, 1, 2)}, "start_region"),
        ({"start_region": (0, math.nan, 0, 1)}, "start_region"),
        ({"start_region": "abcd"}, "start_region"),
        ({"n_neighbours": True}, "n_neighbours"),
        ({"max_cycles": 1.5}, "max_cycles"),
        ({"max_cycles": True}, "max_cycles"),
        ({"formation_spacing": "a"}, "formation_spacing"),
        ({"formation_heading": math.nan}, "formation_heading"),
        ({"obstacles": 5}, "obstacles"),
        ({"obstacles": [[[0, 0], [1, 0], [0, "x"]]]}, "obstacle 0"),
        ({"n_agents": 10**6}, "n_agents"),
    ],
)
def test_more_env_arguments_of_the_wrong_kind(kw, match):
    from dubins_env import formation_v0

    with pytest.raises(ValueError, match=match):
        formation_v0.parallel_env(**kw)


def test_bools_among_numbers_are_refused_not_read_as_one_and_zero():
    # numpy turns [True, 1.0] into [1.0, 1.0]: a bool beside numbers in a list would be a
    # speed, a radius or a coordinate of 1 or 0 without a word
    from dubins_env import formation_v0
    from planners import batch

    for kw in (
        {"speed": [True, 1.0]},
        {"radius": (1.0, np.True_)},
        {"formation": [[0.0, 0.0, 0.0], [2.0, 0.0, False]]},
    ):
        with pytest.raises(ValueError, match="bool"):
            formation_v0.parallel_env(n_agents=2, **kw)
    env = formation_v0.parallel_env(n_agents=2)
    with pytest.raises(ValueError, match="bool"):
        env.reset(seed=0, options={"starts": [[0.0, 0.0, 0.0], [3.0, True, 0.0]]})
    with pytest.raises(ValueError, match="bool"):
        batch.shortest_lengths([[0.0, 0.0, True]], [[3.0, 1.0, 0.0]])
    with pytest.raises(ValueError, match="bool"):
        batch.feasible_lengths([np.array([True, False, True]), (1.0, 2.0, 3.0)], [[3.0, 1.0, 0.0]] * 2)
    with pytest.raises(ValueError, match="bool"):
        batch.shortest_lengths([(0.0, 0.0, 0.0)], [(3.0, 1.0, 0.0)], radius=[np.bool_(True)])
    # numbers of every kind in lists are still numbers
    assert batch.shortest_lengths([[0, 0, 0.0]], [(3, np.int64(1), np.float32(0.5))]).shape == (1,)
    assert formation_v0.parallel_env(n_agents=2, speed=[1, np.float32(1.5)]).unwrapped.task.config.speeds.tolist() == [
        1.0,
        1.5,
    ]


def test_fleets_beyond_the_supported_scale_are_refused_before_allocating():
    from dubins_env.envs.formation_vector import FormationVectorEnv

    with pytest.raises(ValueError, match="vehicles"):
        FormationVectorEnv(10**9)


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_bad_seeds_are_value_errors_and_numpy_ints_are_seeds(seed):
    import gymnasium as gym

    import dubins_env  # noqa: F401
    from dubins_env import formation_v0

    envs = [
        formation_v0.parallel_env(),
        gym.make("dubins_env/Formation-v0").unwrapped,
        gym.make("dubins_env/Arrival-v0").unwrapped,
    ]
    for env in envs:
        with pytest.raises(ValueError, match="seed"):
            env.reset(seed=seed)
        a = env.reset(seed=np.int64(3))[0]
        b = env.reset(seed=3)[0]
        assert repr(a) == repr(b)


def test_planner_arguments_of_the_wrong_kind():
    from planners import assign_slots
    from planners.paper import CASES, goals

    for lower in (math.nan, "x", -1.0, True):
        with pytest.raises(ValueError, match="lower"):
            assign_slots(CASES["A"], goals(), lower=lower)
    path = shortest_path((0, 0, 0), (4, 3, 1))
    for step in ("a", True, 1e-300):
        with pytest.raises(ValueError, match="step"):
            path.sample(step)


@pytest.mark.parametrize(
    "start, goal, radius, match",
    [
        ((0, 0, 0), (1, 1, 1), 1e308, "radius"),
        ((0, 0, 0), (1, 1, 1), 1e-308, "radius"),
        ((0, 0, 1e15), (1, 1, 1), 1.0, "heading"),
        ((0, 0, 0), (1, 1, -1e9), 1.0, "heading"),
        ((1e160, 0, 0), (0, 0, 0), 1.0, r"\|x\|"),
    ],
)
def test_values_beyond_the_supported_range_are_refused(start, goal, radius, match):
    from planners import batch

    for func in FUNCS:
        with pytest.raises(ValueError, match=match):
            func(start, goal, radius)
    with pytest.raises(ValueError, match=match):
        batch.shortest_lengths(np.array([start], float), np.array([goal], float), radius)


def test_batch_refuses_offsets_its_squares_would_overflow_and_agrees_with_the_scalar_at_the_edges():
    from planners import batch

    with pytest.raises(ValueError, match="turning radii"):
        batch.feasible_lengths(np.array([[1e90, 0, 0]]), np.zeros((1, 3)), 1e-90)
    for scale, radius in ((1e90, 1e80), (1e-90, 1e-90), (1e50, 1.0)):
        s, g = (3 * scale, -2 * scale, 0.5), (-scale, scale, 2.0)
        lm = batch.shortest_lengths(np.array([s]), np.array([g]), radius)[0]
        assert np.isfinite(lm) and lm == pytest.approx(shortest_length(s, g, radius), rel=1e-12)


def _bad_calls():
    """Calls that raised something other than a ValueError (found by a hostile-input pass):
    an int beyond the float range, 0-d arrays where sequences belong, non-dict options,
    unvalidated arguments; and a NaN goal the batched planners let through."""
    import gymnasium as gym

    from dubins_env import formation_v0
    from dubins_env.envs.formation_vector import FormationVectorEnv
    from planners import Path, batch

    huge = 10**400
    fs = feasible_lengths(GOOD, (3.0, 1.0, 0.2))
    path = shortest_path(GOOD, (3.0, 1.0, 0.2))
    fb = batch.feasible_lengths(np.zeros((1, 3)), np.ones((1, 3)))
    par = formation_v0.parallel_env(n_agents=2, formation="line")
    par.reset(seed=0)
    vec = FormationVectorEnv(2)
    arrival = gym.make("dubins_env/Arrival-v0").unwrapped
    arrival.reset(seed=0)
    return {
        "radius 10**400": lambda: shortest_path(GOOD, (3.0, 1.0, 0.2), huge),
        "elongate 10**400": lambda: elongate(GOOD, (3.0, 1.0, 0.2), huge),
        "next_feasible(None)": lambda: fs.next_feasible(None),
        "prev_feasible(10**400)": lambda: fs.prev_feasible(huge),
        "clamp(array([]))": lambda: fs.clamp(np.array([])),
        "pose_at(1j)": lambda: path.pose_at(1j),
        "pose_at(10**400)": lambda: path.pose_at(huge),
        "from_dict(float32)": lambda: Path.from_dict(np.float32(1.0)),
        "contains(tol=None)": lambda: fb.contains(np.ones(1), tol=None),
        "contains(tol=-1)": lambda: fb.contains(np.ones(1), tol=-1.0),
        "batch NaN goal": lambda: batch.shortest_lengths(np.zeros((1, 3)), np.array([[3.0, 1.0, np.nan]])),
        "batch NaN goal x": lambda: batch.feasible_lengths(np.zeros((1, 3)), np.array([[np.nan, 1.0, 0.0]])),
        "vector reset(options=True)": lambda: vec.reset(options=True),
        "vector reset(seed=array(1.))": lambda: vec.reset(seed=np.array(1.0)),
        "obstacles=array(1.)": lambda: formation_v0.parallel_env(obstacles=np.array(1.0)),
        "start_region=array(1.)": lambda: formation_v0.parallel_env(start_region=np.array(1.0)),
        "formation=1j": lambda: formation_v0.parallel_env(formation=1j),
        "arrival_time=10**400": lambda: formation_v0.parallel_env(arrival_time=huge),
        "max_extra_length=None": lambda: gym.make("dubins_env/Arrival-v0", max_extra_length=None),
        "max_extra_length='x'": lambda: gym.make("dubins_env/Arrival-v0", max_extra_length="x"),
        "parallel action 10**400": lambda: par.step({a: huge for a in par.agents}),
        "arrival action 10**400": lambda: arrival.step(huge),
    }


@pytest.mark.parametrize("name", list(_bad_calls()))
def test_hostile_input_gets_a_value_error(name):
    with pytest.raises(ValueError):
        _bad_calls()[name]()


from dubins_env import formation_v0  # noqa: E402

NOT_NUMBERS = [
    "0.5",
    b"1",
    True,
    np.True_,
    np.array([True]),
    np.array(["0.5"]),
    np.array([0.5], dtype=object),
    0.5 + 0j,
    np.array([1j]),
    np.datetime64("2020-01-01"),
    np.timedelta64(1, "s"),
    None,
    [None],
    10**400,
]


def _dtype_error():
    return pytest.raises(ValueError, match=r"must be numbers|must be one number|actions must have shape")


@pytest.mark.parametrize("action", NOT_NUMBERS, ids=repr)
@pytest.mark.parametrize("action_type", ["continuous", "discrete"])
def test_actions_that_are_not_numbers_are_refused_by_every_front_end(action, action_type):
    import gymnasium as gym

    from dubins_env.envs.formation_vector import FormationVectorEnv

    par = formation_v0.parallel_env(n_agents=2, action_type=action_type)
    par.reset(seed=0)
    before = par.task.fleet.poses.copy()
    with _dtype_error():
        par.step({"vehicle_0": action, "vehicle_1": 1})
    assert np.array_equal(par.task.fleet.poses, before)  # no vehicle moved
    aec = formation_v0.env(n_agents=2, action_type=action_type)
    aec.reset(seed=0)
    with pytest.raises(ValueError, match="vehicle_0"):
        aec.step(action)
    for env_id, shape in (("dubins_env/Formation-v0", 2), ("dubins_env/Arrival-v0", 1)):
        env = gym.make(env_id, action_type=action_type, **({"n_agents": 2} if shape == 2 else {})).unwrapped
        env.reset(seed=0)
        with _dtype_error():
            env.step(action if shape == 1 else [action, 1])
        assert env.task.fleet.time[0] == 0.0
    vec = FormationVectorEnv(2, n_agents=2, action_type=action_type)
    vec.reset(seed=0)
    bad = np.empty((2, 2), dtype=object)
    bad[:] = 1
    bad[0, 0] = action
    for actions in (bad, np.full((2, 2), action) if np.ndim(action) == 0 and action is not None else bad):
        with _dtype_error():
            vec.step(actions)
    assert vec.task.fleet.time.tolist() == [0.0, 0.0]


def test_a_refused_action_names_its_dtype():
    env = formation_v0.parallel_env(n_agents=1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action of vehicle_0 must be numbers \(integers or floats\); got dtype bool"):
        env.step({"vehicle_0": True})
    discrete = formation_v0.parallel_env(n_agents=1, action_type="discrete")
    discrete.reset(seed=0)
    with pytest.raises(ValueError, match="got dtype <U3"):  # a ValueError, not numpy's ufunc TypeError
        discrete.step({"vehicle_0": "two"})


def test_evaluate_refuses_a_policy_whose_actions_are_not_numbers():
    from dubins_env import evaluate
    from dubins_env.baselines.policies import Policy

    class Strings(Policy):
        name = "strings"

        def act(self, env, observations):
            return {agent: "0.1" for agent in env.agents}

    with pytest.raises(ValueError, match="must be numbers"):
        evaluate(Strings(), episodes=1, n_agents=2)


def test_the_aec_env_refuses_a_bad_action_at_its_agents_turn_and_goes_on():
    env = formation_v0.env(n_agents=3)
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))  # vehicle_0
    assert env.agent_selection == "vehicle_1"
    with pytest.raises(ValueError, match="action of vehicle_1: actions must be finite"):
        env.step(np.array([np.nan], dtype=np.float32))  # refused at its own turn (was: at vehicle_2's, then stuck)
    assert env.agent_selection == "vehicle_1"  # not taken: vehicle_1 acts again
    env.step(np.zeros(1, dtype=np.float32))
    env.step(np.zeros(1, dtype=np.float32))  # vehicle_2 closes the cycle: the fleet flies
    assert env.unwrapped.task.fleet.time[0] == pytest.approx(env.unwrapped.config.dt)
    steps = 0
    while env.agents:
        agent = env.agent_selection
        done = env.terminations[agent] or env.truncations[agent]
        env.step(None if done else np.zeros(1, dtype=np.float32))
        steps += 1
    assert steps > 3
