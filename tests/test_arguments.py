"""help() on every front end shows its whole argument table, with the defaults the env really uses."""

import ast
import pydoc
import re

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from dubins_env import formation_v0
from dubins_env.envs.arrival import ArrivalEnv
from dubins_env.envs.formation_env import FormationEnv
from dubins_env.envs.formation_vector import FormationVectorEnv

ROW = re.compile(r"^\s*\|?\s*\| ``(\w+)`` \| (.+?) \| (.+) \|$", re.M)

FRONT_ENDS = {
    "formation_v0.env": (formation_v0.env, lambda **k: formation_v0.env(**k).unwrapped),
    "formation_v0.parallel_env": (formation_v0.parallel_env, lambda **k: formation_v0.parallel_env(**k)),
    "FormationEnv": (FormationEnv, lambda **k: FormationEnv(**k)),
    "FormationVectorEnv": (FormationVectorEnv, lambda **k: FormationVectorEnv(num_envs=1, **k)),
    "ArrivalEnv": (ArrivalEnv, lambda **k: ArrivalEnv(**k)),
}


def table_of(obj):
    text = pydoc.render_doc(obj, renderer=pydoc.plaintext)
    return text, {name: (default, meaning) for name, default, meaning in ROW.findall(text)}


def accepted(make):
    """The names the front end takes: those its error for an unknown one lists, but those it refuses."""
    with pytest.raises(ValueError, match="its arguments are") as err:
        make(zzz_not_an_argument=1)
    names = str(err.value).split("its arguments are ")[1].split(", ")
    return {n for n in names if n != "num_envs" or make is not FRONT_ENDS["FormationVectorEnv"][1]}


@pytest.mark.parametrize("name", FRONT_ENDS)
def test_help_shows_every_argument_the_front_end_takes(name):
    obj, make = FRONT_ENDS[name]
    _, table = table_of(obj)
    takes = accepted(make)
    for arg in takes - set(table):
        # the only names missing from a table are those the front end refuses by name
        with pytest.raises(ValueError, match=f"takes no.*{arg}"):
            make(**{arg: 1})
    assert set(table) <= takes | {"num_envs"}
    for arg, (default, meaning) in table.items():
        assert meaning.strip() and default.strip(), (name, arg)


@pytest.mark.parametrize("name", FRONT_ENDS)
def test_the_defaults_shown_are_the_ones_the_env_uses(name):
    obj, make = FRONT_ENDS[name]
    _, table = table_of(obj)
    env = make()
    checked = 0
    for arg, (default, _) in table.items():
        if default == "required":
            continue
        shown = default.strip("`")
        value = AutoresetMode[shown.split(".")[1]] if shown.startswith("AutoresetMode.") else ast.literal_eval(shown)
        if arg in ("render_mode", "max_extra_length", "observation_layout", "autoreset_mode"):
            used = getattr(env, arg, None)
        elif arg == "arrival_time" and isinstance(env, ArrivalEnv):
            used = env.arrival_mode
        elif arg == "start_region":
            assert value is None  # None: the default region, grown with the fleet (test_config)
            continue
        else:
            used = getattr(env.config, arg)
        if isinstance(used, np.ndarray) or isinstance(value, tuple):
            assert np.array_equal(np.asarray(used, dtype=float), np.asarray(value, dtype=float)), (name, arg)
        elif arg == "autoreset_mode":
            assert AutoresetMode(used) == AutoresetMode(value)
        else:
            assert used == value, (name, arg, used, value)
        checked += 1
    assert checked >= 15


def test_the_vector_env_documents_every_autoreset_mode():
    text, table = table_of(FormationVectorEnv)
    assert table["num_envs"][0] == "required"
    for mode in AutoresetMode:
        assert f"AutoresetMode.{mode.name}" in table["autoreset_mode"][1] and mode.value in table["autoreset_mode"][1]
        assert FormationVectorEnv(num_envs=1, autoreset_mode=mode.value).autoreset_mode == mode


def test_help_of_formation_v0_shows_the_rules_and_the_arguments():
    text = pydoc.render_doc(formation_v0, renderer=pydoc.plaintext)
    for section in ("Action space", "Observation space", "Rewards", "Episode end", "Arguments"):
        assert section in text
    assert "{argument_table}" not in text and "| ``collision_penalty`` | ``0.0`` |" in text
