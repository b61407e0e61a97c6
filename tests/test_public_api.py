"""The public API: the short names users type, and type hints on every public function."""

import importlib
import inspect
import pkgutil

import gymnasium
import pytest

# modules that need an optional extra to import; their annotations are checked by mypy
NEEDS_EXTRA = {"dubins_env.integrations.benchmarl", "dubins_env.integrations.rllib", "dubins_env.envs.torchrl_env"}


def _modules():
    for name in ("planners", "dubins_env"):
        package = importlib.import_module(name)
        yield package
        for info in pkgutil.walk_packages(package.__path__, name + "."):
            if info.name not in NEEDS_EXTRA:
                yield importlib.import_module(info.name)


def _unannotated(func) -> list:
    sig = inspect.signature(func)
    missing = [
        name
        for name, p in sig.parameters.items()
        if name not in ("self", "cls") and p.annotation is inspect.Parameter.empty
    ]
    if sig.return_annotation is inspect.Signature.empty and func.__name__ != "__init__":
        missing.append("return")
    return missing


def _public_functions(module):
    for attr, obj in vars(module).items():
        if attr.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj):
            yield f"{module.__name__}.{attr}", obj
        elif inspect.isclass(obj):
            for name, member in vars(obj).items():
                if name.startswith("_") and name != "__init__":
                    continue
                func = member.fget if isinstance(member, property) else getattr(member, "__func__", member)
                if inspect.isfunction(func):
                    yield f"{module.__name__}.{attr}.{name}", func


def test_every_public_function_and_method_is_annotated():
    missing = {
        name: gaps for module in _modules() for name, func in _public_functions(module) if (gaps := _unannotated(func))
    }
    assert missing == {}


def test_the_check_sees_an_unannotated_function():
    def bare(x, y: int):
        return x

    assert _unannotated(bare) == ["x", "return"]


def test_the_short_entry_points():
    import dubins_env
    from dubins_env import FormationVectorEnv, OraclePolicy, TaskConfig, evaluate, formation_v0

    assert {"dubins_env/Formation-v0", "dubins_env/Arrival-v0"} <= set(gymnasium.registry)
    assert FormationVectorEnv.__module__ == "dubins_env.envs.formation_vector"
    assert OraclePolicy.__module__ == "dubins_env.baselines.policies" and callable(evaluate)
    assert TaskConfig().n_agents == 6 and callable(formation_v0.parallel_env)
    assert set(dubins_env.__all__) <= set(dir(dubins_env))
    with pytest.raises(AttributeError, match="no attribute 'Nope'"):
        _ = dubins_env.Nope
