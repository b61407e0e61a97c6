"""The predictive safety filter (:mod:`dubins_env.baselines.safety`): exact predictions,
overrides only where two vehicles would come near, and fewer contacts when flown."""

import numpy as np
import pytest

from dubins_env.baselines.evaluation import evaluate
from dubins_env.baselines.policies import make_policy
from dubins_env.baselines.safety import CLEARANCE, FilteredPolicy, SafetyFilter
from dubins_env.baselines.suites import suite_kwargs
from dubins_env.envs.formation_vector import FormationVectorEnv


def test_the_prediction_is_the_env_flying_the_command_held():
    envs = FormationVectorEnv(num_envs=2, n_agents=3, dt=0.1, collision_radius=0.0)
    envs.reset(seed=4)
    poses = envs.poses.copy()
    fleet = envs.task.fleet
    commands = np.array([[1.0, -0.3, 0.0], [0.5, -1.0, 0.7]])
    shield = SafetyFilter(horizon=0.5, step=0.1)
    predicted = shield.predict(poses, fleet.speeds, fleet.radii, commands)  # (2, 3, 5)
    for s in range(5):
        envs.step(commands)
        flown = envs.poses[..., 0] + 1j * envs.poses[..., 1]
        np.testing.assert_allclose(predicted[..., s], flown, atol=1e-12)


def _head_on(gap):
    """Two vehicles on the x axis flying at each other, ``gap`` apart, and a third far off."""
    return np.array([[[0.0, 0.0, 0.0], [gap, 0.0, np.pi], [0.0, 50.0, 0.0]]])


def test_a_head_on_pair_is_turned_apart_and_the_far_vehicle_left_alone():
    shield = SafetyFilter(horizon=1.0, clearance=CLEARANCE)
    commands = np.array([[0.0, 0.0, 0.3]])
    filtered, overridden = shield.filter(_head_on(1.5), 1.0, 1.0, commands)
    assert overridden[0, :2].all() and not overridden[0, 2] and filtered[0, 2] == 0.3
    held = shield.predict(_head_on(1.5), 1.0, 1.0, commands)[0]
    turned = shield.predict(_head_on(1.5), 1.0, 1.0, filtered)[0]
    assert np.abs(held[0] - held[1]).min() < 0.15  # holding on, they would meet (0.1 apart at the samples)
    assert np.abs(turned[0] - turned[1]).min() > 0.5  # turned, they keep out of contact (0.5 apart)
    assert np.array_equal(commands, [[0.0, 0.0, 0.3]])  # the commands given are not changed


def test_vehicles_apart_keep_their_commands_exactly():
    shield = SafetyFilter()
    commands = np.array([[0.123, -0.77, 1.0]])
    filtered, overridden = shield.filter(_head_on(10.0), 1.0, 1.0, commands)
    assert not overridden.any()
    np.testing.assert_array_equal(filtered, commands)
    one = shield.filter(np.zeros((3, 1, 3)), 1.0, 1.0, np.full((3, 1), 0.4))  # a lone vehicle: nothing to keep from
    assert not one[1].any() and np.all(one[0] == 0.4)


def test_flown_through_the_filter_the_shortest_paths_touch_no_more():
    kwargs = dict(suite_kwargs("random-6"))
    plain = evaluate("shortest", episodes=3, seed=0, **kwargs)
    filtered = FilteredPolicy(make_policy("shortest"), SafetyFilter())
    shielded = evaluate(filtered, episodes=3, seed=0, **kwargs)
    assert plain["collisions"] > 1 and shielded["collisions"] == 0.0
    assert 0 < filtered.overrides < 0.2 * filtered.commands
    assert shielded["policy"] == "shortest+filter"


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(horizon=0.0), "horizon"),
        (dict(clearance=-1.0), "clearance"),
        (dict(step=2.0), "at most the horizon"),
        (dict(candidates=[0.0, 1.5]), "candidates"),
        (dict(candidates=[]), "candidates"),
    ],
)
def test_bad_settings_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SafetyFilter(**kwargs)


def test_bad_shapes_and_discrete_envs_are_refused():
    with pytest.raises(ValueError, match=r"poses must be \(E, N, 3\)"):
        SafetyFilter().filter(np.zeros((2, 3)), 1.0, 1.0, np.zeros(2))
    with pytest.raises(ValueError, match="flies turn commands"):
        evaluate(FilteredPolicy(make_policy("random"), SafetyFilter()), episodes=1, action_type="discrete")


def test_the_vehicle_with_the_most_spare_length_turns_away_most():
    from dubins_env.baselines.safety import slack_order
    from dubins_env.task.config import TaskConfig

    config = TaskConfig(n_agents=3, feasibility_features=True)
    observations = np.zeros((1, 3, config.obs_dim))
    # (lm - b) / r: vehicle 1 has 4 turning radii to spare, vehicle 0 none, vehicle 2 one
    observations[0, :, config.layout.feasibility.start] = [0.0, -4.0, -1.0]
    order = slack_order(observations, config)
    assert order.tolist() == [[1, 2, 0]]
    assert slack_order(observations, TaskConfig(n_agents=3)) is None  # no features, no order
    poses = np.array([[[0.0, 0.0, 0.0], [2.0, 0.0, np.pi], [0.0, 50.0, 0.0]]])  # 0 and 1 meet at t = 1
    shield = SafetyFilter()
    by_index, _ = shield.filter(poses, 1.0, 1.0, np.zeros((1, 3)))
    by_spare, _ = shield.filter(poses, 1.0, 1.0, np.zeros((1, 3)), order)
    # the vehicle taken first turns as far as it can, the other then as little as clears the way
    assert abs(by_index[0, 0]) > abs(by_index[0, 1]) and abs(by_spare[0, 1]) > abs(by_spare[0, 0])
    with pytest.raises(ValueError, match="order must be a permutation"):
        shield.filter(poses, 1.0, 1.0, np.zeros((1, 3)), np.array([[0, 0, 1]]))
