"""Collision-free simultaneous arrival: the oracle on separated plans, against the blind one.

    python benchmarks/bench_separation.py [--episodes 100] [--dt 0.05] [--out results.json]

At ``dt`` (0.05) with collision radius 0.25 (so the plans keep 2 * 0.25 + 0.05 = 0.55),
for the paper's cases A, B, C and ``--episodes`` random 6-vehicle (triangle) and
12-vehicle (wedge) episodes (reset seeds 0, 1, ...; the env's random starts are at least 1
apart in (-5, 5)^2):

- ``separated``: ``arrival_time="separated"`` and the oracle flying that plan. Reported:
  the share of episodes with 0 contacts and formation error at most 1e-3 (the target:
  every paper case, 98% of random-6, 90% of random-12), the planned closest approach, the
  median and worst ``T / t_m``, and the planning time per episode (the env's reset, which
  plans ``T`` and the paths: feasible sets, elongations, the search; median and worst;
  target under 1 s for 12 vehicles);
- ``min, deconflicted``: ``arrival_time="min"`` (``T = t_m``), the oracle choosing among
  paths of that ``T`` those farthest apart;
- ``min, blind``: ``OraclePolicy(deconflict=False)``, every vehicle planned alone (the
  paper's planner; the oracle before separation).

Contacts are counted by the env (pymunk discs at every step end).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from dubins_env import formation_v0
from dubins_env.baselines.policies import OraclePolicy

SUITES = {
    "paper-A": dict(scenario="paper-A"),
    "paper-B": dict(scenario="paper-B"),
    "paper-C": dict(scenario="paper-C"),
    "random-6": dict(scenario="random", n_agents=6, formation="triangle"),
    "random-12": dict(scenario="random", n_agents=12, formation="wedge"),
}
MODES = {
    "separated": (dict(arrival_time="separated"), True),
    "min, deconflicted": (dict(arrival_time="min"), True),
    "min, blind": (dict(arrival_time="min"), False),
}
FORMATION_OK = 1e-3


def run(suite: dict, mode: str, episodes: int, dt: float) -> dict:
    env_kw, deconflict = MODES[mode]
    env = formation_v0.parallel_env(dt=dt, collision_radius=0.25, **env_kw, **suite)
    policy = OraclePolicy(deconflict=deconflict)
    rows = []
    for seed in range(episodes):
        start = time.perf_counter()
        observations, _ = env.reset(seed=seed)  # "separated": T and the paths are planned here
        planning = time.perf_counter() - start
        start = time.perf_counter()
        policy.reset(env)  # the oracle flies the env's plan (or plans its own at T) and sets up its commands
        while env.agents:
            observations, _, _, _, infos = env.step(policy.act(env, observations))
        info = next(iter(infos.values()))
        plan = env.unwrapped.separated_plan
        rows.append(
            {
                "seed": seed,
                "contacts": int(info["collisions"]),
                "formation_error": float(info["formation_error"]),
                "ratio": float(info["arrival_time"] / info["min_common_time"]),
                "planned_separation": None if policy.min_separation is None else float(policy.min_separation),
                "separated_plan_found": None if plan is None else bool(plan.min_separation >= plan.separation),
                "planning_seconds": planning,
                "flight_seconds": time.perf_counter() - start,
            }
        )
    env.close()
    ok = [r["contacts"] == 0 and r["formation_error"] <= FORMATION_OK for r in rows]
    ratios = [r["ratio"] for r in rows]
    plan_s = [r["planning_seconds"] for r in rows]
    return {
        "episodes": episodes,
        "clean_rate": float(np.mean(ok)),
        "contacts_per_episode": float(np.mean([r["contacts"] for r in rows])),
        "collision_free_rate": float(np.mean([r["contacts"] == 0 for r in rows])),
        "worst_formation_error": float(max(r["formation_error"] for r in rows)),
        "ratio_median": float(np.median(ratios)),
        "ratio_worst": float(max(ratios)),
        "planning_median_s": float(np.median(plan_s)),
        "planning_worst_s": float(max(plan_s)),
        "rows": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=100, help="random episodes per fleet size")
    parser.add_argument("--dt", type=float, default=0.05)
    parser.add_argument("--modes", nargs="+", choices=tuple(MODES), default=list(MODES))
    parser.add_argument("--out", default=None, help="write every episode's numbers to this JSON file")
    args = parser.parse_args()
    results = {}
    print(
        f"{'suite':<10} {'mode':<18} {'episodes':>8} {'0 contacts & err<=1e-3':>23} {'contacts/ep':>11} "
        f"{'T/t_m median':>12} {'worst':>7} {'worst err':>10} {'plan s median':>13} {'worst':>7}"
    )
    for name, suite in SUITES.items():
        n = 1 if name.startswith("paper") else args.episodes
        for mode in args.modes:
            r = run(suite, mode, n, args.dt)
            results[f"{name} / {mode}"] = r
            print(
                f"{name:<10} {mode:<18} {n:>8} {r['clean_rate']:>23.2f} {r['contacts_per_episode']:>11.2f} "
                f"{r['ratio_median']:>12.4f} {r['ratio_worst']:>7.4f} {r['worst_formation_error']:>10.1e} "
                f"{r['planning_median_s']:>13.3f} {r['planning_worst_s']:>7.2f}",
                flush=True,
            )
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(results, fh, indent=1)


if __name__ == "__main__":
    main()
