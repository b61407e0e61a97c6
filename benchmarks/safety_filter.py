"""A policy flown alone and through safety filters of several horizons and clearances.

    pip install torch==2.13.0 && pip install ".[rl]"     # for a policy file
    python benchmarks/safety_filter.py --policy examples/pretrained/vector-ppo-random6.zip \\
        --horizons 0.6 1.0 1.5 --clearances 0.52 0.55 0.6 --orders spare index \\
        --episodes 40 --seed 20000 --out out/safety_filter.json

Scores ``--policy`` (a baseline or a policy file, which observes as it was trained to) on
random-6 at the separated arrival time, alone and through
``dubins_env.baselines.safety.SafetyFilter(horizon, clearance)`` for every horizon (time
units) and clearance (distance units) given, each with the vehicles taken by their spare
length, the most first (``spare``: ``FilteredPolicy``'s default), or in index order
(``index``). Every row flies the same
``--episodes`` episodes (reset seeds ``--seed`` on; the default 20,000 keeps them apart from
the protocol's evaluation seeds, 10,000 on, so that choosing a filter here does not fit it
to those). Prints a row a line and writes them, with the command, to ``--out``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
import time

from dubins_env.baselines import safety
from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.baselines.suites import suite_kwargs
from dubins_env.checks import count_option, positive_float_option, positive_int_option
from dubins_env.integrations.sb3 import policy_named

KEYS = ("formation_error", "success_rates", "safe_success_rates", "collisions")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", required=True, help="a baseline (oracle, shortest, random) or a policy file")
    parser.add_argument("--horizons", type=positive_float_option, nargs="+", default=[safety.HORIZON])
    parser.add_argument("--clearances", type=positive_float_option, nargs="+", default=[safety.CLEARANCE])
    parser.add_argument("--orders", choices=("spare", "index"), nargs="+", default=["spare"])
    parser.add_argument("--episodes", type=positive_int_option, default=40)
    parser.add_argument("--seed", type=count_option, default=20_000)
    parser.add_argument("--out", default="out/safety_filter.json")
    args = parser.parse_args()
    policy, observe = policy_named(args.policy, seed=args.seed)
    kwargs = dict(suite_kwargs("random-6"), **observe, arrival_time="separated")
    command = " ".join(["python", "benchmarks/safety_filter.py", *sys.argv[1:]])
    rows = []

    def score(flown, **about) -> None:
        began = time.perf_counter()
        result = evaluate(flown, episodes=args.episodes, seed=args.seed, **kwargs)
        row = dict(about, **{k: result[k] for k in KEYS})
        if isinstance(flown, safety.FilteredPolicy):
            row["override_share"] = flown.overrides / max(flown.commands, 1)
        row["seconds"] = round(time.perf_counter() - began, 1)
        rows.append(row)
        print(json.dumps(json_ready(row)), flush=True)
        os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
        record = {"command": command, "episodes": args.episodes, "seed": args.seed, "rows": rows}
        with open(args.out, "w") as fh:
            json.dump(json_ready(record), fh, indent=1)

    score(policy, filter=None)
    for horizon, clearance, order in itertools.product(args.horizons, args.clearances, args.orders):
        shield = safety.SafetyFilter(horizon=horizon, clearance=clearance)
        score(safety.FilteredPolicy(policy, shield, order=order), filter=repr(shield), order=order)


if __name__ == "__main__":
    main()
