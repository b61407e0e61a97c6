"""task.config: TaskConfig validates every argument of the environments."""
import pytest

from dubins_env import formation_v0


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"n_agents": 0}, "n_agents"),
        ({"formation": "blob"}, "formation"),
        ({"dt": -1.0}, "dt"),
        ({"speed": [1.0, 2.0]}, "speed"),
        ({"radius": 0.0}, "radius"),
        ({"arrival_time": "soon"}, "arrival_time"),
        ({"arrival_time": -3.0}, "arrival_time"),
        ({"max_cycles": 0}, "max_cycles"),
        ({"action_type": "joystick"}, "action_type"),
        ({"reward": "dense"}, "reward"),
        ({"heading_weight": -1.0}, "heading_weight"),
        ({"heading_weight": float("nan")}, "heading_weight"),
        ({"scenario": "paper-D"}, "scenario"),
        ({"n_agents": 4, "formation": "line", "scenario": "paper-A"}, "6 vehicles"),
        ({"obstacles": [[[0, 0], [1, 1]]]}, "obstacle"),
        ({"on_collision": "bounce"}, "on_collision"),
        ({"render_mode": "ascii"}, "render_mode"),
    ],
)
def test_bad_arguments_raise_value_error(kw, match):
    with pytest.raises(ValueError, match=match):
        formation_v0.parallel_env(**kw)
