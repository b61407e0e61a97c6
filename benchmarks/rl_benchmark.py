"""The RL benchmark protocol: baselines and parameter-shared PPO on fixed scenario suites.

    pip install torch==2.13.0 && pip install ".[rl]"     # torch first: the CPU build
    python benchmarks/rl_benchmark.py --baselines-only                       # random / shortest / oracle rows
    python benchmarks/rl_benchmark.py --variants shaped --seeds 0 1 2        # one PPO row (3 seeds)
    python benchmarks/rl_benchmark.py                                        # the whole table (about an hour)

Protocol (the constants below are the protocol; change them and it is another benchmark):

- Training: PPO (Stable-Baselines3, one policy shared by every vehicle) on the batched
  ``FormationVectorEnv`` with 16 random 6-vehicle triangle formations at a time, for
  ``--timesteps`` vehicle-steps (default 1,000,000), discount ``GAMMA`` (also the shaping
  discount), seeds ``--seeds``. Four variants: reward ``sparse`` or ``shaped``, with or
  without ``feasibility_features`` (``+feat``).
- Evaluation: ``EPISODES`` episodes per suite with reset seeds ``EVAL_SEED + k`` (disjoint
  from training), the same code as ``dubins-env evaluate`` (:func:`dubins_env.evaluation.evaluate`),
  deterministic actions. Suites: the paper's cases A, B, C, and random 3-, 6- and
  12-vehicle fleets; every suite with ``dt = 0.1``, ``n_neighbours = 2`` (so one policy
  sees the same observation layout for any N) and ``arrival_time = "min"``.
- Metrics: formation error (RMS distance to the slots at T, in turning radii since r = 1),
  heading RMSE (radians), success rate (every vehicle within 0.1 and 0.1 rad at T),
  arrival spread (when all arrived), collisions per episode. PPO rows give the mean over
  seeds and, in brackets, the min-max across seeds.

Writes ``results.json``, ``table.md`` and ``learning_curves.png`` to ``--out-dir``
(models and per-run curves under ``runs/``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from dubins_env.evaluation import evaluate, json_ready

GAMMA = 0.995
NUM_ENVS = 16
EPISODES = 20
EVAL_SEED = 10_000
COMMON = dict(dt=0.1, n_neighbours=2)
TRAIN = dict(n_agents=6, formation="triangle", scenario="random")
SUITES = {
    "paper-A": dict(scenario="paper-A"),
    "paper-B": dict(scenario="paper-B"),
    "paper-C": dict(scenario="paper-C"),
    "random-3": dict(scenario="random", n_agents=3, formation="wedge"),
    "random-6": dict(scenario="random", n_agents=6, formation="triangle"),
    "random-12": dict(scenario="random", n_agents=12, formation="wedge"),
}
VARIANTS = {
    "sparse": dict(reward="sparse", feasibility_features=False),
    "shaped": dict(reward="shaped", feasibility_features=False),
    "sparse+feat": dict(reward="sparse", feasibility_features=True),
    "shaped+feat": dict(reward="shaped", feasibility_features=True),
}
METRICS = ("formation_error", "heading_rmse", "success_rate", "arrival_spread", "collisions")


def score(policy, features: bool = False) -> dict:
    """Evaluate ``policy`` on every suite; returns ``{suite: summary}``."""
    out = {}
    for suite, kw in SUITES.items():
        result = evaluate(policy, episodes=EPISODES, seed=EVAL_SEED, feasibility_features=features, **COMMON, **kw)
        result.pop("per_episode")
        out[suite] = json_ready(result)
    return out


def train(variant: str, seed: int, timesteps: int, run_dir: str):
    """Train one PPO run; saves the model and its learning curve in ``run_dir``."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from dubins_env.sb3 import learning_curve_callback, save_curve, vehicle_vec_env
    from dubins_env.vector import FormationVectorEnv

    torch.set_num_threads(1)
    os.makedirs(run_dir, exist_ok=True)
    envs = FormationVectorEnv(num_envs=NUM_ENVS, shaping_gamma=GAMMA, **TRAIN, **COMMON, **VARIANTS[variant])
    venv = VecMonitor(vehicle_vec_env(envs))
    model = PPO("MlpPolicy", venv, seed=seed, gamma=GAMMA, n_steps=256, batch_size=1024, verbose=0)
    curve = learning_curve_callback()
    model.learn(total_timesteps=timesteps, callback=curve)
    model.save(os.path.join(run_dir, "model"))
    save_curve(curve.rows, os.path.join(run_dir, "learning_curve.csv"), os.path.join(run_dir, "learning_curve.png"),
               f"PPO {variant}, seed {seed}")
    return model, curve.rows


def _cell(values, digits: int = 3) -> str:
    vals = [v for v in values if v is not None]
    if not vals:
        return "-"
    mean = float(np.mean(vals))
    if len(vals) == 1:
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} [{min(vals):.{digits}f}-{max(vals):.{digits}f}]"


def table(results: dict) -> str:
    """One markdown table per metric group: rows are policies, columns suites."""
    lines = []
    for metric, digits in (("formation_error", 3), ("success_rate", 2), ("heading_rmse", 2), ("collisions", 2)):
        lines += [f"**{metric}**", "", "| policy | " + " | ".join(SUITES) + " |",
                  "| --- |" + " --- |" * len(SUITES)]
        for row, runs in results.items():
            cells = [_cell([run[suite][metric] for run in runs], digits) for suite in SUITES]
            lines.append(f"| {row} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def plot_curves(curves: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for variant, runs in curves.items():
        grid = np.linspace(0, max(r[-1][0] for r in runs if r), 60)
        smoothed = []
        for rows in runs:
            t, ret = np.array(rows).T
            w = max(1, len(ret) // 30)
            mean = np.convolve(ret, np.ones(w) / w, mode="valid")
            smoothed.append(np.interp(grid, t[w - 1:], mean))
        smoothed = np.array(smoothed)
        line, = ax.plot(grid, smoothed.mean(0), label=f"{variant} ({len(runs)} seeds)")
        ax.fill_between(grid, smoothed.min(0), smoothed.max(0), color=line.get_color(), alpha=0.15)
    ax.set_xlabel("vehicle-steps")
    ax.set_ylabel("episode return per vehicle")
    ax.set_title("PPO on random 6-vehicle formations")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=int, default=1_000_000, help="vehicle-steps per PPO run")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--variants", nargs="+", choices=tuple(VARIANTS), default=list(VARIANTS))
    parser.add_argument("--baselines-only", action="store_true")
    parser.add_argument("--out-dir", default="out/rl_benchmark")
    args = parser.parse_args()
    if args.timesteps < 1:
        parser.error(f"--timesteps must be positive; got {args.timesteps}")
    os.makedirs(args.out_dir, exist_ok=True)

    results, curves, timing = {}, {}, {}
    for name in ("random", "shortest", "oracle"):
        results[name] = [score(name)]
        print(f"{name}: done", file=sys.stderr)
    if not args.baselines_only:
        from dubins_env.sb3 import SB3Policy

        for variant in args.variants:
            row = f"PPO {variant} ({args.timesteps // 1000}k)"
            results[row], curves[variant] = [], []
            for seed in args.seeds:
                start = time.perf_counter()
                model, rows = train(variant, seed, args.timesteps, os.path.join(args.out_dir, "runs", f"{variant}-{seed}"))
                timing[f"{variant}-{seed}"] = time.perf_counter() - start
                results[row].append(score(SB3Policy(model, name=f"ppo-{variant}"), VARIANTS[variant]["feasibility_features"]))
                curves[variant].append(rows)
                print(f"{row} seed {seed}: trained in {timing[f'{variant}-{seed}']:.0f} s", file=sys.stderr)
        plot_curves(curves, os.path.join(args.out_dir, "learning_curves.png"))
    with open(os.path.join(args.out_dir, "results.json"), "w") as fh:
        json.dump({"timesteps": args.timesteps, "seeds": args.seeds, "train_seconds": timing, "results": results}, fh,
                  indent=1)
    text = table(results)
    with open(os.path.join(args.out_dir, "table.md"), "w") as fh:
        fh.write(text)
    print(text)


if __name__ == "__main__":
    main()
