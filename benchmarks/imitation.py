"""Imitation rows: behaviour cloning on oracle demonstrations, then DAgger with the oracle teacher.

    pip install torch==2.13.0 && pip install ".[rl,offline]"
    dubins-env demonstrations --scenario random-6 --episodes 1000 --seed 100000 --out out/demos
    python benchmarks/imitation.py --demos out/demos --seed 0 --out-dir out/imitation

Clones the dataset ``dubins_env/random-6-oracle-v0`` under ``--demos`` into an SB3 PPO
actor (:mod:`dubins_env.integrations.imitation`), then runs ``--rounds`` DAgger rounds of
``--episodes`` episodes each, the stateless oracle teacher
(:class:`~dubins_env.baselines.teacher.OracleTeacher`) labelling every state the policy
visits. After cloning and after each round the policy is scored by ``evaluate`` on the
protocol's 20 random-6 episodes (seeds 10000 + k) at the separated arrival time. Writes
``results.json`` (a row per stage: oracle labels and env steps used so far, seconds, the
scores) and the policy files ``bc-seed{S}.zip`` and ``dagger-seed{S}.zip`` to ``--out-dir``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from dubins_env.baselines.demonstrations import env_kwargs_of, load_minari
from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.checks import count_option, nonnegative_float_option, positive_int_option
from dubins_env.integrations.imitation import clone, dagger, dataset_pairs, fine_tune, make_ppo
from dubins_env.integrations.sb3 import ObservationNorm, SB3Policy, load_policy, save_policy

EVAL_EPISODES = 20
EVAL_SEED = 10_000
DAGGER_SEED = 300_000
KEYS = ("formation_error", "heading_rmse", "success_rates", "safe_success_rates", "collisions")


def reporter(policy, env_kwargs: dict, args, command: str, name: str, start: float):
    """``report(stage, labels, env_steps, extra)``: scores ``policy`` (as it is then) with
    ``evaluate``, prints the row and rewrites ``--out-dir``/``name`` with every row so far."""
    rows: list = []
    path = os.path.join(args.out_dir, name)

    def report(stage: str, labels: int, env_steps: int, extra: dict) -> None:
        scores = evaluate(policy, episodes=args.eval_episodes, seed=EVAL_SEED, **env_kwargs)
        rows.append(
            {
                "stage": stage,
                "oracle_labels": labels,
                "env_steps": env_steps,
                "seconds": round(time.perf_counter() - start, 1),
                **extra,
                **{k: scores[k] for k in KEYS},
            }
        )
        print(json.dumps(json_ready(rows[-1])), flush=True)
        with open(path, "w") as fh:
            json.dump(json_ready({"command": command, "env_kwargs": env_kwargs, "rows": rows}), fh, indent=1)

    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--demos", default="out/demos", help="the datasets folder of dubins-env demonstrations")
    parser.add_argument("--dataset-id", default="dubins_env/random-6-oracle-v0")
    parser.add_argument("--seed", type=count_option, default=0)
    parser.add_argument("--epochs", type=positive_int_option, default=30, help="cloning epochs")
    parser.add_argument("--rounds", type=count_option, default=4, help="DAgger rounds (0: cloning only)")
    parser.add_argument("--episodes", type=positive_int_option, default=32, help="episodes a DAgger round")
    parser.add_argument("--round-epochs", type=positive_int_option, default=10, help="epochs after each DAgger round")
    parser.add_argument(
        "--fine-tune", type=count_option, default=0, help="PPO vehicle-steps from the imitated policy (0: none)"
    )
    parser.add_argument(
        "--fine-tune-arrival",
        choices=("min", "separated"),
        default="separated",
        help="the arrival time PPO trains at (min is cheaper to reset)",
    )
    parser.add_argument(
        "--collision-penalty",
        type=nonnegative_float_option,
        default=0.0,
        help="reward taken off per contact while PPO trains",
    )
    parser.add_argument(
        "--fine-tune-envs", type=positive_int_option, default=16, help="envs PPO trains on (16 x 256 steps a rollout)"
    )
    parser.add_argument("--name", default="bc+ppo", help="the fine-tuned policy's name (its row and file)")
    parser.add_argument("--start", default=None, help="a policy file to fine-tune, instead of cloning and DAgger")
    parser.add_argument(
        "--eval-episodes",
        type=positive_int_option,
        default=EVAL_EPISODES,
        help=f"episodes scored (the protocol: {EVAL_EPISODES})",
    )
    parser.add_argument("--out-dir", default="out/imitation")
    args = parser.parse_args()
    if args.start and not args.fine_tune:
        parser.error("--start FILE goes with --fine-tune STEPS")
    import torch

    torch.set_num_threads(1)
    os.makedirs(args.out_dir, exist_ok=True)
    command = " ".join(
        ["python benchmarks/imitation.py", f"--demos {args.demos}", f"--dataset-id {args.dataset_id}"]
        + [f"--seed {args.seed} --epochs {args.epochs} --rounds {args.rounds} --episodes {args.episodes}"]
        + [f"--round-epochs {args.round_epochs}"]
        + (
            [f"--fine-tune {args.fine_tune} --fine-tune-arrival {args.fine_tune_arrival}"]
            + [f"--collision-penalty {args.collision_penalty:g}"]
            + ([f"--fine-tune-envs {args.fine_tune_envs}"] if args.fine_tune_envs != 16 else [])
            if args.fine_tune
            else []
        )
        + ([f"--start {args.start}"] if args.start else [])
        + ([f"--name {args.name}"] if args.name != "bc+ppo" else [])
    )
    if args.start:
        return fine_tune_only(args, command)
    dataset = load_minari(args.demos, args.dataset_id)
    env_kwargs = env_kwargs_of(dataset)
    observations, actions = dataset_pairs(dataset)
    start = time.perf_counter()
    norm = ObservationNorm(observations.mean(axis=0), observations.var(axis=0))
    model, _ = make_ppo(env_kwargs, seed=args.seed)
    fit = clone(model, observations, actions, norm, epochs=args.epochs, seed=args.seed)
    policy = SB3Policy(model, name="bc", normalizer=norm)
    report = reporter(policy, env_kwargs, args, command, f"results-seed{args.seed}.json", start)

    report("bc", len(observations), len(observations), {"train_loss": fit[-1]["train_loss"]})
    about = {"seed": args.seed, "command": command}
    save_policy(
        os.path.join(args.out_dir, f"bc-seed{args.seed}"),
        model,
        norm,
        env_kwargs,
        {"name": "bc", "oracle_labels": len(observations), **about},
    )
    labels = [len(observations)]

    def on_round(k: int, policy: SB3Policy, row: dict) -> None:
        labels.append(row["labels"])
        policy.name = "dagger"
        report(f"dagger-{k}", sum(labels), sum(labels), row)
        save_policy(
            os.path.join(args.out_dir, f"dagger-seed{args.seed}"),
            model,
            norm,
            env_kwargs,
            {"name": "dagger", "rounds": k, "oracle_labels": sum(labels), **about},
        )

    if args.rounds:
        dagger(
            policy,
            observations,
            actions,
            env_kwargs,
            rounds=args.rounds,
            episodes=args.episodes,
            epochs=args.round_epochs,
            seed=DAGGER_SEED + 10_000 * args.seed,
            on_round=on_round,
        )

    if args.fine_tune:
        tune(policy, env_kwargs, args, command, report, sum(labels))


def tune(policy, env_kwargs: dict, args, command: str, report, labels: int) -> None:
    """PPO from ``policy`` for ``--fine-tune`` vehicle-steps; one more row, one more policy file."""
    start = time.perf_counter()
    tuned = fine_tune(
        policy,
        {**env_kwargs, "arrival_time": args.fine_tune_arrival, "collision_penalty": args.collision_penalty},
        args.fine_tune,
        seed=args.seed,
        num_envs=args.fine_tune_envs,
        name=args.name,
    )
    seconds = time.perf_counter() - start
    trained_on = tuned.model.get_env().unwrapped.envs  # the FormationVectorEnv PPO stepped
    policy.model, policy.name = tuned.model, args.name
    report(
        args.name,
        labels,
        labels + args.fine_tune,
        {
            "ppo_steps": args.fine_tune,
            "ppo_seconds": round(seconds, 1),
            "ppo_steps_per_second": round(args.fine_tune / seconds, 1),
            "ppo_num_envs": trained_on.num_envs,
            "ppo_collision_penalty": trained_on.config.collision_penalty,
            "ppo_arrival_time": trained_on.config.arrival_time,
        },
    )
    save_policy(
        os.path.join(args.out_dir, f"{args.name}-seed{args.seed}"),
        tuned.model,
        tuned.normalizer,
        env_kwargs,
        {"name": args.name, "seed": args.seed, "command": command},
    )


def fine_tune_only(args, command: str) -> None:
    policy = load_policy(args.start)
    env_kwargs = policy.env_kwargs
    report = reporter(policy, env_kwargs, args, command, f"results-finetune-seed{args.seed}.json", time.perf_counter())
    labels = int(policy.about.get("oracle_labels", 0))
    report("start", labels, labels, {"file": args.start})
    tune(policy, env_kwargs, args, command, report, labels)


if __name__ == "__main__":
    main()
