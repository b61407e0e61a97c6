"""MAPPO, IPPO or MASAC (BenchMARL) on a formation task, then scored like the baselines.

    pip install torch==2.13.0 && pip install ".[benchmarl]"     # torch first: the CPU build
    python examples/train_benchmarl.py --algorithm mappo --task random-6 --seed 0 --frames 333334
    python examples/train_benchmarl.py --algorithm mappo --task random-6 --restore out/benchmarl/.../checkpoint_336000.pt

The task is ``formation_v0`` on the batched TorchRL env (:mod:`dubins_env.integrations.benchmarl`;
tasks ``random-6``, ``random-12``, ``paper-A``, ``paper-B``, ``paper-C``); a frame is one
step of one env with all its vehicles, so 333,334 frames of 6 vehicles are 2M
vehicle-steps. BenchMARL's default configs, but the discount is the task's shaping discount
(0.995); observations and state normalised by fixed statistics (``--raw-observations``: not); MAPPO's
and MASAC's critics read the env's global ``state()``. The experiment
(csv logs, checkpoint) goes to ``--out-dir``; then the policy is scored by
:func:`dubins_env.baselines.evaluation.evaluate` on ``--episodes`` episodes of the task (reset seeds
``--eval-seed + k``) and the summary printed and written to ``evaluation.json``, at the
task's arrival time or ``--arrival-time`` (``separated``: where safe success is scored). With
``--restore`` the checkpoint is loaded and scored, without training.
"""

import argparse
import json
import os

from dubins_env.checks import count_option, positive_float_option, positive_int_option


def main() -> None:
    try:
        from dubins_env.integrations.benchmarl import ALGORITHMS, TASK_CONFIGS
    except ImportError as exc:  # the extra is missing: say how to get it
        raise SystemExit(
            f"{exc}; this example needs the benchmarl extra, in its own venv: "
            "pip install torch==2.13.0 && pip install '.[benchmarl]'"
        ) from None

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algorithm", choices=ALGORITHMS, default="mappo")
    parser.add_argument("--task", choices=tuple(TASK_CONFIGS), default="random-6")
    parser.add_argument("--seed", type=count_option, default=0)
    parser.add_argument(
        "--frames", type=positive_int_option, default=333_334, help="env steps to collect (all vehicles of an env)"
    )
    parser.add_argument(
        "--frames-per-batch",
        type=positive_int_option,
        default=None,
        help="frames collected per iteration (default: BenchMARL's, 6000)",
    )
    parser.add_argument(
        "--n-envs", type=positive_int_option, default=None, help="batched envs collecting (default: BenchMARL's, 10)"
    )
    parser.add_argument(
        "--minibatch-iters",
        type=positive_int_option,
        default=None,
        help="on-policy epochs per iteration (default: BenchMARL's, 45)",
    )
    parser.add_argument(
        "--optimizer-steps",
        type=positive_int_option,
        default=None,
        help="off-policy optimizer steps per iteration (default: BenchMARL's, 1000)",
    )
    parser.add_argument(
        "--lr", type=positive_float_option, default=None, help="learning rate (default: BenchMARL's, 5e-5)"
    )
    parser.add_argument(
        "--raw-observations",
        action="store_true",
        help="do not normalise the observations (the tasks' default normalises them)",
    )
    parser.add_argument(
        "--per-vehicle-critic",
        action="store_true",
        help="share_param_critic=False: the centralised critic values each vehicle on its own",
    )
    parser.add_argument("--episodes", type=positive_int_option, default=20, help="evaluation episodes")
    parser.add_argument("--eval-seed", type=count_option, default=10_000)
    parser.add_argument(
        "--arrival-time",
        choices=("min", "separated"),
        default=None,
        help="the arrival time of the evaluation episodes (default: the task's, min)",
    )
    parser.add_argument("--restore", default=None, help="a checkpoint to score instead of training")
    parser.add_argument("--out-dir", default="out/benchmarl")
    args = parser.parse_args()

    import torch

    from dubins_env.baselines.evaluation import evaluate, json_ready
    from dubins_env.integrations import benchmarl as bt
    from dubins_env.integrations.benchmarl import BenchMARLPolicy, checkpoint_of, experiment

    torch.set_num_threads(1)
    overrides = {}
    if args.frames_per_batch is not None:
        overrides.update(
            on_policy_collected_frames_per_batch=args.frames_per_batch,
            off_policy_collected_frames_per_batch=args.frames_per_batch,
            evaluation_interval=args.frames_per_batch,
        )
    if args.n_envs is not None:
        overrides.update(on_policy_n_envs_per_worker=args.n_envs, off_policy_n_envs_per_worker=args.n_envs)
    if args.minibatch_iters is not None:
        overrides["on_policy_n_minibatch_iters"] = args.minibatch_iters
    if args.optimizer_steps is not None:
        overrides["off_policy_n_optimizer_steps"] = args.optimizer_steps
    if args.lr is not None:
        overrides["lr"] = args.lr
    try:
        exp = experiment(
            args.algorithm,
            args.task,
            seed=args.seed,
            frames=args.frames,
            out_dir=args.out_dir,
            experiment_overrides=overrides,
            restore=args.restore,
            task_overrides={"normalize_observations": False} if args.raw_observations else None,
            algorithm_overrides={"share_param_critic": False} if args.per_vehicle_critic else None,
        )
    except ValueError as err:  # a wrong --restore file: one line
        raise SystemExit(f"train_benchmarl.py: {err}") from None
    if args.restore is None:
        exp.run()
        print(f"trained {exp.total_frames} frames; checkpoint {checkpoint_of(exp)}")
    policy = BenchMARLPolicy.from_experiment(exp, name=args.algorithm)
    env_kwargs = bt.env_kwargs(TASK_CONFIGS[args.task])
    env_kwargs.pop("max_cycles")  # scored as the RL protocol scores: the episode ends at T
    if args.arrival_time is not None:
        env_kwargs["arrival_time"] = args.arrival_time
    result = evaluate(policy, episodes=args.episodes, seed=args.eval_seed, **env_kwargs)
    result.pop("per_episode")
    result = json_ready(dict(result, arrival_time=env_kwargs.get("arrival_time", "min")))
    with open(os.path.join(str(exp.folder_name), "evaluation.json"), "w") as fh:
        json.dump(result, fh, indent=1)
    print(
        json.dumps(
            {
                k: result[k]
                for k in (
                    "policy",
                    "episodes",
                    "formation_error",
                    "heading_rmse",
                    "success_rate",
                    "success_rates",
                    "safe_success_rates",
                    "arrival_spread",
                    "collisions",
                    "arrival_time",
                )
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
