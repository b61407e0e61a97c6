"""Behaviour cloning probe on random-6 at the separated arrival time (issue: learned arrival).

    pip install torch==2.13.0 && pip install ".[rl,offline]"
    python benchmarks/bc_probe.py [--episodes 150] [--epochs 30] [--out-dir out/bc-probe]

Records ``--episodes`` oracle episodes (seeds 200000 + k) as a Minari dataset, clones them
into an SB3 PPO actor (:mod:`dubins_env.integrations.imitation`, seed 0) and scores the
clone with ``evaluate`` on the protocol's 20 random-6 episodes (seeds 10000 + k), at the
separated arrival time; prints one JSON line and saves the policy file under ``--out-dir``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from dubins_env.baselines.demonstrations import load_minari, record, write_minari
from dubins_env.baselines.evaluation import evaluate
from dubins_env.baselines.suites import suite_kwargs
from dubins_env.integrations.imitation import clone_dataset
from dubins_env.integrations.sb3 import save_policy

KWARGS = dict(suite_kwargs("random-6"), arrival_time="separated", feasibility_features=True, reward="shaped")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=150, help="oracle episodes recorded")
    parser.add_argument("--epochs", type=int, default=30)
    parser.add_argument("--out-dir", default="out/bc-probe")
    args = parser.parse_args()
    if args.episodes < 1 or args.epochs < 1:
        parser.error("--episodes and --epochs must be positive")
    import torch

    torch.set_num_threads(1)
    demos, dataset_id = os.path.join(args.out_dir, "demos"), f"dubins_env/bc-probe-{args.episodes}-v0"
    start = time.perf_counter()
    write_minari(record("oracle", episodes=args.episodes, seed=200_000, **KWARGS), demos, dataset_id, KWARGS)
    recorded = time.perf_counter() - start
    policy, history = clone_dataset(demos, dataset_id, seed=0, epochs=args.epochs)
    cloned = time.perf_counter() - start - recorded
    r = evaluate(policy, episodes=20, seed=10_000, **KWARGS)
    path = save_policy(
        os.path.join(args.out_dir, f"bc-{args.episodes}-{args.epochs}.zip"),
        policy.model,
        policy.normalizer,
        KWARGS,
        {
            "name": "bc",
            "seed": 0,
            "command": f"python benchmarks/bc_probe.py --episodes {args.episodes} --epochs {args.epochs}",
        },
    )
    keys = ("formation_error", "success_rates", "safe_success_rates", "collisions")
    print(
        json.dumps(
            {
                "episodes": args.episodes,
                "epochs": args.epochs,
                "oracle_labels": load_minari(demos, dataset_id).total_steps,
                "final_train_loss": history[-1]["train_loss"],
                "final_validation_loss": history[-1]["validation_loss"],
                "record_seconds": round(recorded, 1),
                "clone_seconds": round(cloned, 1),
                "policy_file": path,
                **{k: r[k] for k in keys},
            }
        )
    )


if __name__ == "__main__":
    main()
