"""Evaluate a policy on ``formation_v0`` the way a benchmark paper reports it.

    from dubins_env.baselines.evaluation import evaluate
    result = evaluate("oracle", episodes=5, scenario="paper-A", dt=0.05)
    result["formation_error"], result["success_rate"]

``policy`` is a baseline name (``"oracle"``, ``"shortest"``, ``"random"``) or any object
with ``act(env, observations)`` (and optionally ``reset(env)``); see
:mod:`dubins_env.baselines.policies`. Episode ``k`` is reset with seed ``seed + k``, so a result is
reproducible from its arguments.
"""

from __future__ import annotations

import math
import sys
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np

from .. import checks, formation_v0
from .policies import Policy, make_policy

SCORES = ("formation_error", "heading_rmse", "shape_error", "arrival_spread")
SUCCESS_TOLERANCES = (0.5, 0.25, 0.1)  # graded success: position in turning radii, heading in radians


def graded_success(info: Dict[str, Any], radii: np.ndarray) -> Dict[str, bool]:
    """Whether an episode (its final ``info``) succeeded at each of ``SUCCESS_TOLERANCES``:
    every vehicle ``i`` within ``tol * radii[i]`` of its slot and ``tol`` radians of its
    heading at ``T``. Keys are the tolerances as text (``"0.5"``, ``"0.25"``, ``"0.1"``)."""
    pos = np.asarray(info["position_errors"], dtype=float)
    head = np.asarray(info["heading_errors"], dtype=float)
    return {str(tol): bool(np.all(pos <= tol * radii) and np.all(head <= tol)) for tol in SUCCESS_TOLERANCES}


def run_episode(env: Any, policy: Policy, seed: Optional[int] = None) -> Dict[str, Any]:
    """Fly one episode; returns the final info (shared by all agents)."""
    observations, _ = env.reset(seed=seed)
    if hasattr(policy, "reset"):
        policy.reset(env)
    info: Dict[str, Any] = {}
    while env.agents:
        actions = policy.act(env, observations)
        observations, _, _, _, infos = env.step(actions)
        info = next(iter(infos.values()))
    return info


def _progress(done: int, total: int, stream) -> None:
    width = 30
    filled = int(width * done / total)
    stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} episodes")
    if done == total:
        stream.write("\n")
    stream.flush()


def _stats(values: List[float]) -> Dict[str, Optional[float]]:
    arr = np.asarray(values, dtype=float)
    ok = arr[~np.isnan(arr)]
    if ok.size == 0:
        return {"mean": None, "std": None, "min": None, "max": None}
    return {"mean": float(ok.mean()), "std": float(ok.std()), "min": float(ok.min()), "max": float(ok.max())}


def evaluate(
    policy: Union[str, Policy, Any] = "oracle",
    episodes: int = 10,
    seed: int = 0,
    progress: Union[bool, Callable[[int, int], None]] = False,
    **env_kwargs: Any,
) -> Dict[str, Any]:
    """Run ``episodes`` episodes of ``formation_v0(**env_kwargs)`` and summarise the scores.

    Returns a JSON-ready dict: ``policy``, ``scenario``, ``episodes``, ``dt``, ``seed``,
    ``arrival_time`` and ``min_common_time`` (means over episodes), the means of
    ``formation_error``, ``heading_rmse``, ``shape_error``, ``arrival_spread`` (over the
    episodes where every vehicle arrived; ``None`` if none did), ``success_rate``,
    ``collisions`` (per episode), ``collision_free_rate`` (the share of episodes without a
    contact), ``safe_success_rate`` (the share that succeeded without a contact),
    ``success_rates`` and ``safe_success_rates`` (the same at each of ``SUCCESS_TOLERANCES``,
    keyed ``"0.5"``, ``"0.25"``, ``"0.1"``: :func:`graded_success`), a
    ``spread`` entry with mean/std/min/max of each score, and ``per_episode`` (the scores
    of every episode).
    """
    episodes = checks.count(episodes, "episodes", 1, allowed="a positive integer")
    seed = checks.count(seed, "seed", 0, allowed="an integer >= 0 (episode k is reset with seed + k)")
    name = policy if isinstance(policy, str) else getattr(policy, "name", type(policy).__name__)
    if isinstance(policy, str):
        policy = make_policy(policy, seed=seed)
    elif not callable(getattr(policy, "act", None)):
        raise ValueError("policy must be a baseline name or an object with act(env, observations)")
    env = formation_v0.parallel_env(**env_kwargs)
    report = progress if callable(progress) else (lambda d, t: _progress(d, t, sys.stderr)) if progress else None
    rows = []
    for k in range(episodes):
        info = run_episode(env, policy, seed=seed + k)
        rows.append(
            {
                "seed": seed + k,
                "arrival_time": info["arrival_time"],
                "min_common_time": info["min_common_time"],
                **{key: info[key] for key in SCORES},
                # the env says -1.0 (with all_arrived False) where the spread is not defined
                "arrival_spread": info["arrival_spread"] if info["all_arrived"] else math.nan,
                "success": bool(info["success"]),
                "success_at": graded_success(info, env.config.radii),
                "collisions": int(info["collisions"]),
            }
        )
        if report:
            report(k + 1, episodes)
    env.close()
    spread = {key: _stats([row[key] for row in rows]) for key in SCORES + ("arrival_time", "collisions")}
    return {
        "policy": name,
        "scenario": env.config.scenario,
        "episodes": episodes,
        "n_agents": env.config.n_agents,
        "dt": env.config.dt,
        "seed": seed,
        "arrival_time": spread["arrival_time"]["mean"],
        "min_common_time": float(np.mean([row["min_common_time"] for row in rows])),
        **{key: spread[key]["mean"] for key in SCORES},
        "success_rate": float(np.mean([row["success"] for row in rows])),
        "success_rates": {
            key: float(np.mean([row["success_at"][key] for row in rows])) for key in rows[0]["success_at"]
        },
        "collisions": float(np.mean([row["collisions"] for row in rows])),
        "collision_free_rate": float(np.mean([row["collisions"] == 0 for row in rows])),
        "safe_success_rate": float(np.mean([row["success"] and row["collisions"] == 0 for row in rows])),
        "safe_success_rates": {
            key: float(np.mean([row["success_at"][key] and row["collisions"] == 0 for row in rows]))
            for key in rows[0]["success_at"]
        },
        "spread": spread,
        "per_episode": rows,
    }


def json_ready(value: Any) -> Any:
    """NaN and inf become ``None`` (strict JSON), numpy scalars become Python numbers."""
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return None if not math.isfinite(float(value)) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value
