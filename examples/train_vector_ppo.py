"""Parameter-shared PPO on the batched core, the fastest route that learns as much as the protocol.

    pip install torch==2.13.0 && pip install ".[rl]"     # torch first: the CPU build
    python examples/train_vector_ppo.py --timesteps 2000000 --seed 0

Trains :func:`dubins_env.integrations.vector_ppo.train` with its recommended settings
(:data:`~dubins_env.integrations.vector_ppo.RECOMMENDED`) on random 6-vehicle triangles with
the benchmark protocol's observations and reward (``dt`` 0.1, two neighbours, feasibility
features, the shaped reward), one core. Writes to ``--out-dir`` (default ``out/vector_ppo``,
under the folder it runs in) the policy file ``policy.zip`` (``dubins-env evaluate --policy
FILE`` scores it) and the learning curve (CSV and PNG), with a line per rollout on stderr,
then scores the policy on ``--episodes`` random-6 episodes and prints the result as JSON.
"""

import argparse
import json
import os
import sys

from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.baselines.suites import COMMON
from dubins_env.checks import count_option, positive_int_option

ENV_KWARGS = dict(
    n_agents=6, formation="triangle", scenario="random", reward="shaped", feasibility_features=True, **COMMON
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=positive_int_option, default=2_000_000, help="vehicle-steps")
    parser.add_argument("--seed", type=count_option, default=0)
    parser.add_argument("--episodes", type=positive_int_option, default=20, help="evaluation episodes")
    parser.add_argument("--out-dir", default="out/vector_ppo")
    args = parser.parse_args()
    try:
        import torch

        from dubins_env.integrations import vector_ppo
        from dubins_env.integrations.sb3 import save_curve, save_policy
    except ImportError:
        sys.exit("train_vector_ppo.py needs the rl extra: pip install torch==2.13.0 && pip install '.[rl]'")

    torch.set_num_threads(1)
    os.makedirs(args.out_dir, exist_ok=True)
    settings = dict(vector_ppo.RECOMMENDED, gamma=vector_ppo.GAMMA)
    env_kwargs = dict(ENV_KWARGS, shaping_gamma=settings["gamma"])
    rows = []
    policy = vector_ppo.train(
        env_kwargs,
        args.timesteps,
        seed=args.seed,
        progress=sys.stderr,
        on_rollout=lambda steps, _, returns: rows.extend((steps, r) for r in returns),
        **settings,
    )
    command = f"python examples/train_vector_ppo.py --timesteps {args.timesteps} --seed {args.seed}"
    about = {"name": "vector-ppo", "command": command, "seed": args.seed, "settings": settings}
    path = save_policy(os.path.join(args.out_dir, "policy.zip"), policy.model, policy.normalizer, env_kwargs, about)
    save_curve(
        rows,
        os.path.join(args.out_dir, "learning_curve.csv"),
        os.path.join(args.out_dir, "learning_curve.png"),
        f"vector PPO, seed {args.seed}",
    )
    result = evaluate(policy, episodes=args.episodes, seed=10_000, **env_kwargs)
    result.pop("per_episode")
    print(json.dumps(json_ready(dict(result, policy_file=path))))


if __name__ == "__main__":
    main()
