"""Contacts against formation: PPO trained with a contact penalty that grows over training,
and a cost for coming near.

    pip install torch==2.13.0 && pip install ".[rl]"
    python benchmarks/penalty_curriculum.py --start examples/pretrained/ppo-random6.zip \\
        --steps 5000000 --penalty 2 --ramp 0.6 --seed 0 --out-dir out/curriculum

Trains the policy file ``--start`` on (without it, a new policy with the protocol's
observations: two neighbours, the feasibility features, ``dt`` 0.1) with
``dubins_env.integrations.vector_ppo.train`` and its recommended settings
(``--learning-rate`` over them) on random 6-vehicle triangles, at ``--arrival-time``
(default ``separated``, where safe success is scored), with a contact penalty that grows
linearly from 0 to ``--penalty`` over the first ``--ramp`` of the steps and then stays: the
formation first, the contacts as it is kept. ``--proximity W`` adds vector_ppo's cost for
coming near (``proximity_penalty=W`` a time unit at contact distance, nothing from
``--proximity-radius`` out). ``--neighbour-intent`` has a new policy observe each
neighbour's last turn command and spare length as well. ``--terminate`` ends a training
episode at its first contact, so that a contact costs every vehicle its distance from its
slot. ``--log-std`` sets the policy's exploration first (a converged policy barely
explores). ``--filter`` trains with a ``SafetyFilter`` (``--filter-horizon``,
``--filter-clearance``) inside the env, each override costing ``--intervention-penalty``;
each evaluation then scores the policy alone and flown through the filter (``filtered``). Every ``--eval-every`` vehicle-steps, and at
the end, the policy is scored by ``evaluate`` on the protocol's 20 random-6 episodes (seeds
10,000 on; ``--eval-episodes``) at the separated arrival time: formation error, success and
safe success at 0.5 / 0.25 / 0.1, contacts an episode. Writes ``results.json`` (the command,
the settings, a row per evaluation) and the policy file ``policy.zip`` to ``--out-dir``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.baselines.safety import CLEARANCE, HORIZON, FilteredPolicy, SafetyFilter
from dubins_env.baselines.suites import COMMON, SUITES
from dubins_env.checks import (
    count_option,
    finite_float_option,
    nonnegative_float_option,
    positive_float_option,
    positive_int_option,
)

EVAL_EPISODES = 20
EVAL_SEED = 10_000
KEYS = ("formation_error", "success_rates", "safe_success_rates", "collisions")


def share_option(text: str) -> float:
    """A share of the steps, in (0, 1]."""
    value = positive_float_option(text)
    if value > 1:
        raise argparse.ArgumentTypeError(f"must be in (0, 1]: {text!r}")
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--start", default=None, help="the policy file to train on (default: a new policy)")
    parser.add_argument("--steps", type=positive_int_option, default=5_000_000, help="vehicle-steps")
    parser.add_argument("--penalty", type=nonnegative_float_option, default=2.0, help="the penalty at the end")
    parser.add_argument("--ramp", type=share_option, default=0.6, help="share of the steps the penalty grows over")
    parser.add_argument(
        "--proximity", type=nonnegative_float_option, default=0.0, help="cost a time unit at contact distance"
    )
    parser.add_argument(
        "--proximity-radius", type=positive_float_option, default=1.0, help="distance from which it is charged"
    )
    parser.add_argument(
        "--terminate",
        action="store_true",
        help="training episodes end at the first contact (on_collision='terminate'): a contact costs every "
        "vehicle its distance from its slot",
    )
    parser.add_argument(
        "--filter", action="store_true", help="train with the safety filter inside the env (SafetyFilter)"
    )
    parser.add_argument(
        "--filter-horizon", type=positive_float_option, default=None, help=f"time units (default {HORIZON:g})"
    )
    parser.add_argument(
        "--filter-clearance", type=positive_float_option, default=None, help=f"distance units (default {CLEARANCE:g})"
    )
    parser.add_argument(
        "--intervention-penalty", type=nonnegative_float_option, default=0.0, help="cost of each override"
    )
    parser.add_argument(
        "--neighbour-intent",
        action="store_true",
        help="a new policy observes each neighbour's last command and spare length (neighbour_intent=True)",
    )
    parser.add_argument("--arrival-time", choices=("min", "separated"), default="separated")
    parser.add_argument("--learning-rate", type=positive_float_option, default=3e-4)
    parser.add_argument("--eval-every", type=positive_int_option, default=1_000_000)
    parser.add_argument("--eval-episodes", type=positive_int_option, default=EVAL_EPISODES)
    parser.add_argument("--num-envs", type=positive_int_option, default=64, help="envs (of 64 steps a rollout)")
    parser.add_argument(
        "--log-std",
        type=finite_float_option,
        default=None,
        help="set the policy's exploration (log of the std of its turn commands) before training on",
    )
    parser.add_argument("--name", default="ppo+curriculum", help="the policy's name in its file (what evaluate shows)")
    parser.add_argument("--seed", type=count_option, default=0)
    parser.add_argument("--out-dir", default="out/curriculum")
    args = parser.parse_args()
    import torch

    from dubins_env.integrations import vector_ppo
    from dubins_env.integrations.sb3 import load_policy, observed_with, save_policy

    torch.set_num_threads(1)
    os.makedirs(args.out_dir, exist_ok=True)
    start = load_policy(args.start) if args.start is not None else None
    given = [name for name in ("horizon", "clearance") if getattr(args, f"filter_{name}") is not None]
    if given and not args.filter:
        parser.error(f"--filter-{given[0]} sets the safety filter: give --filter")
    if args.intervention_penalty and not args.filter:
        parser.error("--intervention-penalty charges the filter's overrides: give --filter")
    if args.neighbour_intent and start is not None:
        parser.error("--neighbour-intent sets what a new policy observes; --start observes as it was trained")
    if args.log_std is not None and start is None:
        parser.error("--log-std sets the exploration of --start: give --start")
    if args.log_std is not None:
        # a converged policy explores little (the 20M PPO: log std -2.7, a std of 0.07 a step),
        # too little to find a way around another vehicle
        start.model.policy.log_std.data.fill_(args.log_std)
    observed = observed_with(start) if start is not None else dict(COMMON, feasibility_features=True)
    if args.neighbour_intent:
        observed["neighbour_intent"] = True
    train_kwargs = dict(SUITES["random-6"], **observed, reward="shaped", shaping_gamma=vector_ppo.GAMMA)
    train_kwargs["arrival_time"] = args.arrival_time
    if args.terminate:
        train_kwargs["on_collision"] = "terminate"
    score_kwargs = dict(SUITES["random-6"], **observed, arrival_time="separated")
    settings = dict(
        vector_ppo.RECOMMENDED, num_envs=args.num_envs, learning_rate=args.learning_rate, gamma=vector_ppo.GAMMA
    )
    command = " ".join(["python", "benchmarks/penalty_curriculum.py", *sys.argv[1:]])
    rows: list = []
    shield = None
    if args.filter:
        horizon = HORIZON if args.filter_horizon is None else args.filter_horizon
        shield = SafetyFilter(horizon, CLEARANCE if args.filter_clearance is None else args.filter_clearance)
    began = time.perf_counter()

    def penalty(share: float) -> float:
        return args.penalty * min(1.0, share / args.ramp)

    def report(steps: int, policy) -> None:
        scores = evaluate(policy, episodes=args.eval_episodes, seed=EVAL_SEED, **score_kwargs)
        row = {"vehicle_steps": steps, "penalty": penalty(steps / args.steps), **{k: scores[k] for k in KEYS}}
        if shield is not None:  # the same episodes flown through the filter
            flown = FilteredPolicy(policy, shield)
            filtered = evaluate(flown, episodes=args.eval_episodes, seed=EVAL_SEED, **score_kwargs)
            row["filtered"] = {k: filtered[k] for k in KEYS}
            row["filtered"]["override_share"] = flown.overrides / flown.commands
        row["seconds"] = round(time.perf_counter() - began, 1)
        rows.append(row)
        print(json.dumps(json_ready(row)), flush=True)
        record = {"command": command, "start": args.start, "log_std": args.log_std, "settings": settings}
        record["proximity"] = {"penalty": args.proximity, "radius": args.proximity_radius}
        record["safety_filter"] = repr(shield) if shield is not None else None
        record["intervention_penalty"] = args.intervention_penalty
        record["train_kwargs"] = train_kwargs
        with open(os.path.join(args.out_dir, "results.json"), "w") as fh:
            json.dump(json_ready(dict(record, rows=rows)), fh, indent=1)

    if start is not None:
        report(0, start)
    due = [args.eval_every]

    def on_rollout(steps: int, policy, _returns) -> None:
        if steps >= due[0] and steps < args.steps:
            due[0] += args.eval_every
            report(steps, policy)

    tuned = vector_ppo.train(
        train_kwargs,
        args.steps,
        seed=args.seed,
        start=start,
        collision_penalty=penalty,
        proximity_penalty=args.proximity,
        proximity_radius=args.proximity_radius,
        safety_filter=shield,
        intervention_penalty=args.intervention_penalty,
        on_rollout=on_rollout,
        progress=sys.stderr,
        **settings,
    )
    report(tuned.model.num_timesteps, tuned)
    about = {"name": args.name, "command": command, "seed": args.seed, "start": args.start}
    save_policy(os.path.join(args.out_dir, "policy.zip"), tuned.model, tuned.normalizer, train_kwargs, about)


if __name__ == "__main__":
    main()
