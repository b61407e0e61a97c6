"""Multi-agent PPO (RLlib) on ``formation_v0``: one policy shared by every vehicle.

    pip install torch==2.13.0 && pip install ".[rllib]"     # torch first: the CPU build
    python examples/train_rllib_formation.py --timesteps 200000 --seed 0           # a local Ray instance
    python examples/train_rllib_formation.py --address auto --num-env-runners 32   # on a running Ray cluster

The env goes through RLlib's ``ParallelPettingZooEnv`` wrapper (:func:`dubins_env.integrations.rllib.register`).
With ``--address`` the script joins an existing Ray cluster (``ray start --head`` on one
node, ``ray start --address=HEAD:6379`` on the others) and spreads ``--num-env-runners``
sampling workers over it; nothing else changes. Saves an RLlib checkpoint and the
learning curve (CSV and PNG) in ``--out-dir``, then scores the policy with the evaluation
code of ``dubins-env evaluate``.
"""

import argparse
import json
import os
import sys

from dubins_env.checks import count_option, positive_float_option, positive_int_option


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=positive_int_option, default=200_000, help="env steps to sample")
    parser.add_argument("--seed", type=count_option, default=0)
    parser.add_argument("--n-agents", type=positive_int_option, default=6)
    parser.add_argument("--reward", choices=("sparse", "shaped"), default="shaped")
    parser.add_argument("--feasibility-features", action="store_true")
    parser.add_argument("--dt", type=positive_float_option, default=0.1)
    parser.add_argument("--address", default=None, help="Ray cluster address ('auto' to join a running one)")
    parser.add_argument("--num-env-runners", type=count_option, default=0, help="sampling workers (0: in this process)")
    parser.add_argument("--batch-size", type=positive_int_option, default=4000, help="env steps per training iteration")
    parser.add_argument("--episodes", type=positive_int_option, default=10, help="evaluation episodes")
    parser.add_argument("--out-dir", default="out/rllib_formation")
    args = parser.parse_args()

    try:
        import ray
        from ray.rllib.algorithms.ppo import PPOConfig
        from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
        from ray.rllib.core.rl_module.rl_module import RLModuleSpec
    except ImportError as exc:  # the extra is missing: say how to get it, in one line
        raise SystemExit(
            f"{exc}; this example needs the rllib extra, in its own venv (it pins gymnasium): "
            "pip install torch==2.13.0 && pip install '.[rllib]'"
        ) from None

    from dubins_env.baselines.evaluation import evaluate, json_ready
    from dubins_env.integrations.rllib import RLlibPolicy, register
    from dubins_env.integrations.sb3 import save_curve

    os.makedirs(args.out_dir, exist_ok=True)
    ray.init(
        address=args.address,
        include_dashboard=False,
        log_to_driver=False,
        **({} if args.address else {"num_cpus": max(1, args.num_env_runners + 1)}),
    )
    formation = "triangle" if args.n_agents == 6 else "line"
    kw = dict(
        n_agents=args.n_agents,
        formation=formation,
        dt=args.dt,
        reward=args.reward,
        feasibility_features=args.feasibility_features,
    )
    batch = min(args.batch_size, args.timesteps)
    config = (
        PPOConfig()
        .environment(register(), env_config=kw)
        .multi_agent(policies={"shared"}, policy_mapping_fn=lambda agent_id, *a, **k: "shared")
        .rl_module(rl_module_spec=MultiRLModuleSpec(rl_module_specs={"shared": RLModuleSpec()}))
        .env_runners(num_env_runners=args.num_env_runners)
        .training(train_batch_size_per_learner=batch, minibatch_size=min(256, batch), num_epochs=5)
        .debugging(seed=args.seed)
    )
    algo = config.build_algo()
    rows = []
    sampled = 0
    while sampled < args.timesteps:
        result = algo.train()
        sampled = int(result["env_runners"]["num_env_steps_sampled_lifetime"])
        mean_return = result["env_runners"].get("episode_return_mean")
        if mean_return is not None:
            rows.append((sampled, float(mean_return)))
        shown = "no episode ended yet" if mean_return is None else f"mean return {float(mean_return):.3f}"
        print(f"steps {sampled:,} / {args.timesteps:,}: {shown}", file=sys.stderr, flush=True)  # a line per iteration
    algo.save_to_path(os.path.abspath(os.path.join(args.out_dir, "checkpoint")))
    save_curve(
        rows,
        os.path.join(args.out_dir, "learning_curve.csv"),
        os.path.join(args.out_dir, "learning_curve.png"),
        f"RLlib multi-agent PPO, {args.reward} reward",
    )
    policy = RLlibPolicy(algo.get_module("shared"), name="ppo-rllib")
    result = evaluate(policy, episodes=args.episodes, seed=1000 + args.seed, scenario="random", **kw)
    result.pop("per_episode")
    algo.stop()
    ray.shutdown()
    print(json.dumps(json_ready(result)))


if __name__ == "__main__":
    main()
