"""The difficulty ladder: every policy on every level of ``dubins_env.baselines.suites.LEVELS``.

    python benchmarks/ladder.py --policies oracle shortest random [FILE.zip ...] [--episodes 20] [--out-dir out/ladder]
        [--safety-filter]

A level is a suite flown at the separated arrival time and scored at one tolerance (easy:
random-3 at 0.5; medium: random-6 at 0.25; hard: random-12 at 0.1, in turning radii and
radians). Each policy flies ``--episodes`` episodes a level (reset seeds 10000 + k, those of
the protocol's evaluation); a policy file (``dubins_env.integrations.sb3.save_policy``)
observes as it was trained to. With ``--safety-filter`` each policy flies through
``dubins_env.baselines.safety.SafetyFilter()`` (its rows are named ``NAME+filter``). Writes ``ladder.json`` and ``ladder.md`` (one row per level
and policy: success and safe success at the level's tolerance, formation error, contacts).
"""

from __future__ import annotations

import argparse
import json
import os
import time

from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.baselines.policies import make_policy
from dubins_env.baselines.safety import FilteredPolicy, SafetyFilter
from dubins_env.baselines.suites import LEVELS

EVAL_SEED = 10_000


def policy_and_kwargs(name: str):
    """A baseline name, or a policy file with the env arguments it observes with."""
    if not name.endswith(".zip"):
        return name, name, {}
    from dubins_env.integrations.sb3 import load_policy, observed_with

    policy = load_policy(name)
    return os.path.basename(name)[:-4], policy, observed_with(policy)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--policies", nargs="+", default=["oracle", "shortest", "random"])
    parser.add_argument("--levels", nargs="+", choices=tuple(LEVELS), default=list(LEVELS))
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--out-dir", default="out/ladder")
    parser.add_argument("--safety-filter", action="store_true", help="fly every policy through SafetyFilter()")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error("--episodes must be positive")
    os.makedirs(args.out_dir, exist_ok=True)
    rows = []
    for level in args.levels:
        spec = LEVELS[level]
        for name in args.policies:
            label, policy, observe = policy_and_kwargs(name)
            if args.safety_filter:
                flown = make_policy(policy, seed=EVAL_SEED) if isinstance(policy, str) else policy
                label, policy = f"{label}+filter", FilteredPolicy(flown, SafetyFilter())
            start = time.perf_counter()
            r = evaluate(policy, episodes=args.episodes, seed=EVAL_SEED, **{**spec.env_kwargs(), **observe})
            tol = str(spec.tolerance)
            rows.append(
                {
                    "level": level,
                    "suite": spec.suite,
                    "tolerance": spec.tolerance,
                    "policy": label,
                    "success": r["success_rates"][tol],
                    "safe_success": r["safe_success_rates"][tol],
                    "formation_error": r["formation_error"],
                    "collisions": r["collisions"],
                    "seconds": round(time.perf_counter() - start, 1),
                }
            )
            print(json.dumps(rows[-1]), flush=True)
    with open(os.path.join(args.out_dir, "ladder.json"), "w") as fh:
        record = {"episodes": args.episodes, "seed": EVAL_SEED, "rows": rows}
        if args.safety_filter:
            record["safety_filter"] = repr(SafetyFilter())
        json.dump(json_ready(record), fh, indent=1)
    lines = [
        "| level | policy | success | safe success | formation error | contacts / episode |",
        "| --- | --- | ---: | ---: | ---: | ---: |",
    ]
    for row in rows:
        lines.append(
            f"| {row['level']} ({row['suite']} at {row['tolerance']:g}) | {row['policy']} | {row['success']:.2f} "
            f"| {row['safe_success']:.2f} | {row['formation_error']:.3f} | {row['collisions']:.2f} |"
        )
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out_dir, "ladder.md"), "w") as fh:
        fh.write(text)
    print(text)


if __name__ == "__main__":
    main()
