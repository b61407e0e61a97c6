"""Formation slots."""

import numpy as np

from dubins_env import formation_v0


def test_triangle_has_rows_of_one_two_three_and_is_the_papers_for_six():
    from dubins_env.task.formations import formation_slots, triangle_rows
    from planners.paper import SLOTS

    six = formation_slots("triangle", 6)
    assert np.array_equal(six[:, :2], np.array(SLOTS)) and np.all(six[:, 2] == 0.0)
    assert sorted(map(tuple, np.round(triangle_rows(6), 12))) == sorted(map(tuple, np.round(np.array(SLOTS), 12)))
    ten = triangle_rows(10)
    assert [int(np.sum(np.isclose(ten[:, 0], x))) for x in sorted(set(np.round(ten[:, 0], 9)), reverse=True)] == [
        1,
        2,
        3,
        4,
    ]
    four = triangle_rows(4)  # a leader, two behind, one centred behind them
    assert np.allclose(four, [[3**0.5, 0], [0, 1], [0, -1], [-(3**0.5), 0]])
    for n in (2, 4, 7, 10):
        env = formation_v0.parallel_env(n_agents=n)
        env.reset(seed=0)
        assert env.slots.shape == (n, 3)
    import gymnasium as gym

    assert gym.make("dubins_env/Formation-v0", n_agents=3).observation_space.shape == (3 * (7 + 4 * 2),)


def test_formations_scale_with_n():
    for name in ("triangle", "line", "wedge", "circle", "grid"):
        for n in (1, 3, 12):
            env = formation_v0.parallel_env(n_agents=n, formation=name, start_region=(-20, 20, -20, 20))
            env.reset(seed=0)
            assert env.slots.shape == (n, 3)
            if n > 1:
                d = np.hypot(*(env.slots[:, None, :2] - env.slots[None, :, :2]).transpose(2, 0, 1))
                assert np.min(d[~np.eye(n, dtype=bool)]) >= 2.0 - 1e-9
