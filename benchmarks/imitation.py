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
from dubins_env.integrations.imitation import clone, dagger, dataset_pairs, make_ppo
from dubins_env.integrations.sb3 import ObservationNorm, SB3Policy, save_policy

EVAL_EPISODES = 20
EVAL_SEED = 10_000
DAGGER_SEED = 300_000
KEYS = ("formation_error", "heading_rmse", "success_rates", "safe_success_rates", "collisions")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--demos", default="out/demos", help="the datasets folder of dubins-env demonstrations")
    parser.add_argument("--dataset-id", default="dubins_env/random-6-oracle-v0")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--epochs", type=int, default=30, help="cloning epochs")
    parser.add_argument("--rounds", type=int, default=4, help="DAgger rounds (0: cloning only)")
    parser.add_argument("--episodes", type=int, default=32, help="episodes a DAgger round")
    parser.add_argument("--round-epochs", type=int, default=10, help="epochs after each DAgger round")
    parser.add_argument("--out-dir", default="out/imitation")
    args = parser.parse_args()
    if min(args.epochs, args.episodes, args.round_epochs) < 1 or args.rounds < 0 or args.seed < 0:
        parser.error("--epochs, --episodes and --round-epochs must be positive, --rounds and --seed >= 0")
    import torch

    torch.set_num_threads(1)
    os.makedirs(args.out_dir, exist_ok=True)
    command = " ".join(
        ["python benchmarks/imitation.py", f"--demos {args.demos}", f"--dataset-id {args.dataset_id}"]
        + [f"--seed {args.seed} --epochs {args.epochs} --rounds {args.rounds} --episodes {args.episodes}"]
        + [f"--round-epochs {args.round_epochs}"]
    )
    dataset = load_minari(args.demos, args.dataset_id)
    env_kwargs = env_kwargs_of(dataset)
    observations, actions = dataset_pairs(dataset)
    start = time.perf_counter()
    norm = ObservationNorm(observations.mean(axis=0), observations.var(axis=0))
    model, _ = make_ppo(env_kwargs, seed=args.seed)
    fit = clone(model, observations, actions, norm, epochs=args.epochs, seed=args.seed)
    policy = SB3Policy(model, name="bc", normalizer=norm)
    rows = []
    results_path = os.path.join(args.out_dir, f"results-seed{args.seed}.json")

    def report(stage: str, labels: int, env_steps: int, extra: dict) -> None:
        scores = evaluate(policy, episodes=EVAL_EPISODES, seed=EVAL_SEED, **env_kwargs)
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
        with open(results_path, "w") as fh:
            json.dump(json_ready({"command": command, "env_kwargs": env_kwargs, "rows": rows}), fh, indent=1)

    report("bc", len(observations), len(observations), {"train_loss": fit[-1]["train_loss"]})
    about = {"seed": args.seed, "command": command}
    save_policy(os.path.join(args.out_dir, f"bc-seed{args.seed}"), model, norm, env_kwargs, {"name": "bc", **about})
    labels = [len(observations)]

    def on_round(k: int, policy: SB3Policy, row: dict) -> None:
        labels.append(row["labels"])
        policy.name = "dagger"
        report(f"dagger-{k}", sum(labels), sum(labels), row)
        save_policy(
            os.path.join(args.out_dir, f"dagger-seed{args.seed}"), model, norm, env_kwargs, {"name": "dagger", **about}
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


if __name__ == "__main__":
    main()
