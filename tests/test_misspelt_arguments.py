"""A misspelt argument is a ValueError that names it and the closest valid name, in every front end."""

import gymnasium as gym
import pytest

import dubins_env  # noqa: F401  (registers the Gymnasium ids)
from dubins_env import formation_v0
from dubins_env.envs.arrival import ArrivalEnv
from dubins_env.envs.formation_vector import FormationVectorEnv


@pytest.mark.parametrize(
    "make, wrong, right",
    [
        (lambda **k: gym.make("dubins_env/Formation-v0", **k), "n_agent", "n_agents"),
        (lambda **k: formation_v0.parallel_env(**k), "colision_radius", "collision_radius"),
        (lambda **k: formation_v0.env(**k), "rewards", "reward"),
        (lambda **k: FormationVectorEnv(num_envs=2, **k), "autoreset", "autoreset_mode"),
        (lambda **k: ArrivalEnv(**k), "max_extra_lenght", "max_extra_length"),
    ],
)
def test_a_misspelt_argument_names_the_closest_one(make, wrong, right):
    with pytest.raises(ValueError, match=f"got an unexpected keyword argument '{wrong}' \\(did you mean '{right}'"):
        make(**{wrong: 1})


def test_an_argument_far_from_every_name_lists_the_valid_ones():
    with pytest.raises(ValueError, match="unexpected keyword argument 'zzz'; its arguments are .*n_agents") as err:
        formation_v0.parallel_env(zzz=1)
    assert "did you mean" not in str(err.value) and "render_mode" in str(err.value)
    # and it is the TypeError Python would raise, for the libraries that probe for optional arguments
    assert isinstance(err.value, TypeError)
