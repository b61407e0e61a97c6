"""The RL benchmark protocol: baselines and parameter-shared PPO on fixed scenario suites.

    pip install torch==2.13.0 && pip install ".[rl]"     # torch first: the CPU build
    python benchmarks/rl_benchmark.py --baselines-only                       # random / shortest / oracle rows
    python benchmarks/rl_benchmark.py --variants shaped                      # one PPO row (seeds 0 1 2)
    python benchmarks/rl_benchmark.py                                        # the whole PPO table (about 30 minutes)

    pip install torch==2.13.0 && pip install ".[rl,benchmarl]"    # BenchMARL rows (their own venv: torchrl 0.11)
    python benchmarks/rl_benchmark.py --variants --algorithms mappo ippo masac --out-dir out/rl_benchmarl
    python benchmarks/rl_benchmark.py --baselines-only --include out/rl_benchmark/results.json out/rl_benchmarl/results.json

Protocol (the constants below are the protocol; change them and it is another benchmark):

- Training: PPO (Stable-Baselines3 defaults but ``n_steps=256``, ``batch_size=1024``; one
  policy shared by every vehicle) on the batched ``FormationVectorEnv`` with 16 random
  6-vehicle triangle formations at a time, observations normalised by ``VecNormalize``
  (rewards not), for ``--timesteps`` vehicle-steps (default 2,000,000), discount ``GAMMA``
  (also the shaping discount), seeds ``--seeds``. Four variants: reward ``sparse`` or
  ``shaped``, with or without ``feasibility_features`` (``+feat``). Every ``EVAL_EVERY``
  steps the policy is scored on ``CURVE_EPISODES`` random-6 episodes: the learning curves
  compare variants on formation error, which returns (shaped or not) cannot.
- BenchMARL rows (``--algorithms``): MAPPO, IPPO and MASAC from BenchMARL on the same
  training task (the ``random-6`` task of :mod:`dubins_env.integrations.benchmarl`: reward
  ``shaped`` with ``feasibility_features``, as the best PPO variant), the same budget in
  vehicle-steps (``--timesteps`` / 6 frames) and discount, BenchMARL's default configs but
  ``BENCHMARL`` below: PPO's rollout (16 envs x 256 steps a batch), SB3's learning rate
  3e-4 and its 10 epochs for the on-policy pair, 200 optimizer steps of 128 frames a batch
  for MASAC. Observations and the state are normalised by the task's fixed statistics
  (its ``ObservationNorm`` transforms: mean and deviation under random turns; PPO's
  ``VecNormalize`` keeps running ones), or not with ``--raw-observations`` (BenchMARL's own default: rows marked
  "raw obs"). MAPPO's and MASAC's critics read the env's ``state()``; BenchMARL's default
  critic gives every vehicle one value of it (``share_param_critic``), though the
  vehicles' rewards differ: ``--per-vehicle-critic`` gives each its own (rows marked
  "critic per vehicle"). Curves as for PPO.
- Evaluation: ``EPISODES`` episodes per suite with reset seeds ``EVAL_SEED + k`` (disjoint
  from training), the same code as ``dubins-env evaluate`` (:func:`dubins_env.baselines.evaluation.evaluate`),
  deterministic actions. Suites: the paper's cases A, B, C, and random 3-, 6- and
  12-vehicle fleets; every suite with ``dt = 0.1``, ``n_neighbours = 2`` (so one policy
  sees the same observation layout for any N) and ``arrival_time = "min"``.
- Metrics: formation error (RMS distance to the slots at T, in turning radii since r = 1),
  heading RMSE (radians), success rate (every vehicle within 0.1 and 0.1 rad at T), graded
  success (the same at 0.5, 0.25 and 0.1 turning radii and radians; PPO cells give the mean over seeds),
  arrival spread (when all arrived), collisions per episode, collision-free rate (episodes
  without a contact) and safe success rate (success without a contact). The oracle
  deconflicts (``OraclePolicy()``: at ``T = t_m`` it flies the paths farthest apart). PPO
  rows give the mean over seeds and, in brackets, the min-max across seeds.

Writes ``results.json``, ``table.md`` and ``learning_curves.png`` to ``--out-dir``
(models, ``VecNormalize`` statistics and per-run curves under ``runs/``).
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import sys
import time
from typing import Optional

import numpy as np

from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.baselines.suites import COMMON, SUITES  # the suites, and the arguments every one is flown with
from dubins_env.checks import count_option, nonnegative_float_option, positive_int_option

GAMMA = 0.995
NUM_ENVS = 16
EPISODES = 20
EVAL_EVERY = 100_000
CURVE_EPISODES = 10
EVAL_SEED = 10_000
TRAIN = dict(n_agents=6, formation="triangle", scenario="random")
BENCHMARL = dict(
    on_policy_collected_frames_per_batch=4096,
    on_policy_n_envs_per_worker=NUM_ENVS,
    on_policy_minibatch_size=256,
    on_policy_n_minibatch_iters=10,
    lr=3e-4,
    off_policy_collected_frames_per_batch=4096,
    off_policy_n_envs_per_worker=NUM_ENVS,
    off_policy_n_optimizer_steps=200,
    off_policy_train_batch_size=128,
    evaluation=False,
)
VARIANTS = {
    "sparse": dict(reward="sparse", feasibility_features=False),
    "shaped": dict(reward="shaped", feasibility_features=False),
    "sparse+feat": dict(reward="sparse", feasibility_features=True),
    "shaped+feat": dict(reward="shaped", feasibility_features=True),
}
METRICS = (
    "formation_error",
    "heading_rmse",
    "success_rate",
    "success_rates",
    "arrival_spread",
    "collisions",
    "collision_free_rate",
    "safe_success_rate",
)


def score(policy, features: bool = False, episodes: int = EPISODES, observe: Optional[dict] = None) -> dict:
    """Evaluate ``policy`` on every suite; returns ``{suite: summary}``. ``observe``: the
    observation arguments of a policy file (its ``dt``, neighbours, features), over ``COMMON``'s."""
    out = {}
    looks = {**COMMON, "feasibility_features": features, **(observe or {})}
    for suite, kw in SUITES.items():
        result = evaluate(policy, episodes=episodes, seed=EVAL_SEED, **looks, **kw)
        result.pop("per_episode")
        out[suite] = json_ready(result)
    return out


def train(variant: str, seed: int, timesteps: int, run_dir: str, collision_penalty: float = 0.0):
    """Train one PPO run; saves the model, the normaliser and the learning curves in ``run_dir``.
    ``collision_penalty``: the reward each vehicle loses per contact it begins, while it trains
    (the protocol's is 0; the scoring is the same either way).

    Returns ``(policy, curve)``: an :class:`~dubins_env.integrations.sb3.SB3Policy` and the rows
    ``(vehicle-steps, formation_error, heading_rmse)`` of the periodic evaluations.
    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from dubins_env.envs.formation_vector import FormationVectorEnv
    from dubins_env.integrations.sb3 import SB3Policy, learning_curve_callback, save_curve, vehicle_vec_env

    torch.set_num_threads(1)
    os.makedirs(run_dir, exist_ok=True)
    features = VARIANTS[variant]["feasibility_features"]
    envs = FormationVectorEnv(
        num_envs=NUM_ENVS,
        shaping_gamma=GAMMA,
        collision_penalty=collision_penalty,
        **TRAIN,
        **COMMON,
        **VARIANTS[variant],
    )
    venv = VecNormalize(VecMonitor(vehicle_vec_env(envs)), norm_obs=True, norm_reward=False, gamma=GAMMA)
    model = PPO("MlpPolicy", venv, seed=seed, gamma=GAMMA, n_steps=256, batch_size=1024, verbose=0)
    policy = SB3Policy(model, name=f"ppo-{variant}", normalizer=venv)
    curve = []

    def checkpoint(steps: int) -> None:
        r = evaluate(
            policy,
            episodes=CURVE_EPISODES,
            seed=EVAL_SEED,
            feasibility_features=features,
            **COMMON,
            **SUITES["random-6"],
        )
        curve.append((steps, r["formation_error"], r["heading_rmse"]))

    class Checkpoints(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps >= (len(curve)) * EVAL_EVERY:
                checkpoint(self.num_timesteps)
            return True

    returns = learning_curve_callback()
    model.learn(total_timesteps=timesteps, callback=CallbackList([returns, Checkpoints()]))
    checkpoint(model.num_timesteps)
    model.save(os.path.join(run_dir, "model"))
    venv.save(os.path.join(run_dir, "vecnormalize.pkl"))
    export(run_dir, variant, seed, timesteps, envs.config.collision_penalty)  # read off the env it trained on
    save_curve(
        returns.rows,
        os.path.join(run_dir, "learning_curve.csv"),
        os.path.join(run_dir, "learning_curve.png"),
        f"PPO {variant}, seed {seed}",
    )
    with open(os.path.join(run_dir, "eval_curve.csv"), "w") as fh:
        fh.write("timesteps,formation_error,heading_rmse\n")
        fh.writelines(f"{t},{e},{h}\n" for t, e, h in curve)
    return policy, curve


def export(run_dir: str, variant: str, seed: int, timesteps: int, collision_penalty: float = 0.0) -> str:
    """The PPO run in ``run_dir`` (``model.zip``, ``vecnormalize.pkl``) as one policy file,
    ``policy.zip`` (:func:`dubins_env.integrations.sb3.save_policy`), which
    ``dubins-env evaluate --policy FILE`` scores with the observations it was trained on."""
    from stable_baselines3 import PPO

    from dubins_env.integrations.sb3 import save_policy

    model = PPO.load(os.path.join(run_dir, "model.zip"), device="cpu")
    with open(os.path.join(run_dir, "vecnormalize.pkl"), "rb") as fh:
        normalizer = pickle.load(fh)  # VecNormalize pickles its statistics without its env
    env_kwargs = {**TRAIN, **COMMON, **VARIANTS[variant], "shaping_gamma": GAMMA}
    command = f"python benchmarks/rl_benchmark.py --variants {variant} --seeds {seed} --timesteps {timesteps}"
    if collision_penalty:
        command += f" --collision-penalty {collision_penalty:g}"
    about = {
        "name": f"ppo-{variant}",
        "seed": seed,
        "timesteps": timesteps,
        "command": command,
        "collision_penalty": collision_penalty,
    }
    return save_policy(os.path.join(run_dir, "policy.zip"), model, normalizer, env_kwargs, about)


def train_benchmarl(
    algorithm: str, seed: int, timesteps: int, run_dir: str, raw: bool = False, per_vehicle_critic: bool = False
):
    """Train one BenchMARL run (``mappo``, ``ippo``, ``masac``) on the ``random-6`` task; returns
    ``(policy, curve)`` as :func:`train` (the experiment's logs and checkpoint in ``run_dir``)."""
    import torch

    from dubins_env.integrations.benchmarl import TASK_CONFIGS, LearningCurve
    from dubins_env.integrations.benchmarl import train as benchmarl_train

    torch.set_num_threads(1)
    n = TASK_CONFIGS["random-6"]["n_agents"]
    if (
        TASK_CONFIGS["random-6"]["shaping_gamma"] != GAMMA
        or not TASK_CONFIGS["random-6"]["normalize_observations"]
        or any(TASK_CONFIGS["random-6"][k] != v for k, v in {**TRAIN, **COMMON}.items())
    ):
        raise ValueError("the random-6 BenchMARL task no longer matches the protocol's training env")
    checkpoints = LearningCurve(
        EVAL_EVERY,
        CURVE_EPISODES,
        EVAL_SEED,
        dict(feasibility_features=True, **COMMON, **SUITES["random-6"]),
        name=algorithm,
    )
    experiment, policy = benchmarl_train(
        algorithm,
        "random-6",
        seed=seed,
        frames=-(-timesteps // n),
        out_dir=run_dir,
        experiment_overrides=BENCHMARL,
        callbacks=[checkpoints],
        task_overrides={"normalize_observations": False} if raw else None,
        algorithm_overrides={"share_param_critic": False} if per_vehicle_critic else None,
    )
    checkpoints.record(policy)
    curve = checkpoints.rows
    with open(os.path.join(run_dir, "eval_curve.csv"), "w") as fh:
        fh.write("timesteps,formation_error,heading_rmse\n")
        fh.writelines(f"{t},{e},{h}\n" for t, e, h in curve)
    return policy, curve


def _cell(values, digits: int = 3) -> str:
    vals = [v for v in values if v is not None]
    if not vals:
        return "-"
    mean = float(np.mean(vals))
    if len(vals) == 1:
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} [{min(vals):.{digits}f}-{max(vals):.{digits}f}]"


def table(results: dict) -> str:
    """One markdown table per metric group: rows are policies, columns suites; graded success
    gives the rates at 0.5, 0.25 and 0.1 (turning radii and radians) in one cell; arrival
    spread is over the episodes where every vehicle arrived ("-" where none did in any seed)."""
    lines = []
    for metric, digits in (
        ("formation_error", 3),
        ("success_rate", 2),
        ("success_rates", 2),
        ("heading_rmse", 2),
        ("arrival_spread", 2),
        ("collisions", 2),
        ("collision_free_rate", 2),
        ("safe_success_rate", 2),
    ):
        title = "success_rates (at 0.5 / 0.25 / 0.1)" if metric == "success_rates" else metric
        lines += [f"**{title}**", "", "| policy | " + " | ".join(SUITES) + " |", "| --- |" + " --- |" * len(SUITES)]
        for row, runs in results.items():
            if metric == "success_rates":
                cells = [
                    " / ".join(
                        f"{np.mean([run[suite][metric][tol] for run in runs]):.{digits}f}"
                        for tol in runs[0][suite][metric]
                    )
                    for suite in SUITES
                ]
            else:
                cells = [_cell([run[suite].get(metric) for run in runs], digits) for suite in SUITES]
            lines.append(f"| {row} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def plot_curves(curves: dict, path: str) -> None:
    """Formation error and heading RMSE on random-6 against training steps: mean and range over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for variant, runs in curves.items():
        length = min(len(run) for run in runs)
        data = np.array([run[:length] for run in runs])  # (seeds, checkpoints, 3)
        steps = data[0, :, 0]
        for ax, col in zip(axes, (1, 2)):
            name = f"PPO {variant}" if variant in VARIANTS else variant
            (line,) = ax.plot(steps, data[:, :, col].mean(0), "o-", ms=3, label=f"{name} ({len(runs)} seeds)")
            ax.fill_between(steps, data[:, :, col].min(0), data[:, :, col].max(0), color=line.get_color(), alpha=0.15)
    for ax, label in zip(axes, ("formation error (turning radii)", "heading RMSE (rad)")):
        ax.set_xlabel("vehicle-steps")
        ax.set_ylabel(label)
        ax.set_yscale("log")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.suptitle(
        f"Trained on random 6-vehicle formations, scored every {EVAL_EVERY:,} steps on {CURVE_EPISODES} episodes"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=positive_int_option, default=2_000_000, help="vehicle-steps per PPO run")
    parser.add_argument("--seeds", type=count_option, nargs="+", default=[0, 1, 2])
    parser.add_argument(
        "--variants",
        nargs="*",
        choices=tuple(VARIANTS),
        default=list(VARIANTS),
        help="PPO variants (none: no PPO rows)",
    )
    parser.add_argument(
        "--algorithms",
        nargs="*",
        choices=("mappo", "ippo", "masac"),
        default=[],
        help="BenchMARL rows (the benchmarl extra)",
    )
    parser.add_argument(
        "--raw-observations", action="store_true", help="BenchMARL rows without the task's observation normalisation"
    )
    parser.add_argument(
        "--per-vehicle-critic",
        action="store_true",
        help="BenchMARL rows with share_param_critic=False (a value per vehicle from the state)",
    )
    parser.add_argument(
        "--include",
        nargs="*",
        default=[],
        help="results.json files of earlier runs whose learned rows and curves join the table",
    )
    parser.add_argument(
        "--collision-penalty",
        type=nonnegative_float_option,
        default=0.0,
        help="PPO rows: reward a vehicle loses per contact it begins, while it trains (the protocol: 0)",
    )
    parser.add_argument(
        "--policy-files",
        nargs="*",
        default=[],
        metavar="FILE",
        help="policy files (save_policy: the imitation rows, examples/pretrained/*.zip) scored as rows, untrained",
    )
    parser.add_argument("--baselines-only", action="store_true")
    parser.add_argument(
        "--export",
        metavar="RUN_DIR",
        default=None,
        help="only write RUN_DIR/policy.zip from a finished PPO run of --variants (one) --seeds (one) --timesteps",
    )
    parser.add_argument(
        "--episodes",
        type=positive_int_option,
        default=EPISODES,
        help=f"episodes per suite (the protocol: {EPISODES}; fewer only for a smoke test)",
    )
    parser.add_argument("--out-dir", default="out/rl_benchmark")
    args = parser.parse_args()
    if args.export:
        if len(args.variants) != 1 or len(args.seeds) != 1:
            parser.error("--export takes one variant and one seed")
        print(export(args.export, args.variants[0], args.seeds[0], args.timesteps, args.collision_penalty))
        return
    os.makedirs(args.out_dir, exist_ok=True)

    results, curves, timing = {}, {}, {}
    earlier_runs = []
    for path in args.include:
        with open(path) as fh:
            earlier = json.load(fh)
        if earlier["episodes"] != args.episodes:
            parser.error(f"{path} scored {earlier['episodes']} episodes per suite, this run {args.episodes}")
        earlier_runs.append(earlier)
    for name in ("random", "shortest", "oracle"):
        results[name] = [score(name, episodes=args.episodes)]
        print(f"{name}: done", file=sys.stderr)
    files = {}
    for path in args.policy_files:  # learned elsewhere (imitation.py, an earlier run): scored here alike
        from dubins_env.integrations.sb3 import load_policy, observed_with

        policy = load_policy(path)
        row = f"{policy.name} ({os.path.basename(path)})"
        results[row] = [score(policy, episodes=args.episodes, observe=observed_with(policy))]
        files[row] = {"file": path, **policy.about}
        print(f"{row}: done", file=sys.stderr)
    for earlier in earlier_runs:  # their learned rows; the baselines are this run's
        results.update((row, runs) for row, runs in earlier["results"].items() if row not in results)
        curves.update(earlier["curves"])
        timing.update(earlier["train_seconds"])
    if not args.baselines_only:
        for algorithm in args.algorithms:
            raw = ", raw obs" if args.raw_observations else ""
            critic = ", critic per vehicle" if args.per_vehicle_critic else ""
            row = f"{algorithm.upper()} shaped+feat{raw}{critic} ({args.timesteps // 1000}k)"
            label = algorithm.upper() + raw + critic
            results[row], curves[label] = [], []
            for seed in args.seeds:
                start = time.perf_counter()
                run = f"{algorithm}{'-raw' if raw else ''}{'-pv' if critic else ''}-{seed}"
                policy, curve = train_benchmarl(
                    algorithm,
                    seed,
                    args.timesteps,
                    os.path.join(args.out_dir, "runs", run),
                    raw=bool(raw),
                    per_vehicle_critic=bool(critic),
                )
                timing[run] = time.perf_counter() - start
                results[row].append(score(policy, True, args.episodes))
                curves[label].append(curve)
                print(f"{row} seed {seed}: trained in {timing[run]:.0f} s", file=sys.stderr)
        penalty = f", penalty {args.collision_penalty:g}" if args.collision_penalty else ""
        for variant in args.variants:
            row = f"PPO {variant}{penalty} ({args.timesteps // 1000}k)"
            label = variant + penalty
            results[row], curves[label] = [], []
            for seed in args.seeds:
                start = time.perf_counter()
                run = f"{variant}{f'-penalty{args.collision_penalty:g}' if penalty else ''}-{seed}"
                policy, curve = train(
                    variant, seed, args.timesteps, os.path.join(args.out_dir, "runs", run), args.collision_penalty
                )
                timing[run] = time.perf_counter() - start
                results[row].append(score(policy, VARIANTS[variant]["feasibility_features"], args.episodes))
                curves[label].append(curve)
                print(f"{row} seed {seed}: trained in {timing[run]:.0f} s", file=sys.stderr)
    if curves:
        plot_curves(curves, os.path.join(args.out_dir, "learning_curves.png"))
    with open(os.path.join(args.out_dir, "results.json"), "w") as fh:
        json.dump(
            json_ready(
                {
                    "timesteps": args.timesteps,
                    "seeds": args.seeds,
                    "episodes": args.episodes,
                    "train_seconds": timing,
                    "policy_files": files,
                    "curves": curves,
                    "results": results,
                }
            ),
            fh,
            indent=1,
        )
    text = table(results)
    with open(os.path.join(args.out_dir, "table.md"), "w") as fh:
        fh.write(text)
    print(text)


if __name__ == "__main__":
    main()
