"""How one env scales with its fleet: time per reset and step, and peak memory, per N.

    python benchmarks/scale_env.py [--sizes 100 1000 3000 10000] [--steps 5] [--baseline DIR]

Each size runs in a fresh process (so each peak resident memory is its own), with the
default collision radius and a start region of 2.5 square units per vehicle (vehicles 1
apart placed at random need about 1.4: see ``dubins_env.task.scenarios.start_capacity``). Prints a table;
the memory added per vehicle should stay flat (linear memory); time per step grows with N, and
the last column divides it by N log N (flat when the step is N log N). ``--baseline DIR`` times
another checkout (e.g. ``git worktree add /tmp/base <commit>``) in the same run, size by size,
alternating with this one, and prints the ratio of their step times.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys


def child(n: int, steps: int) -> dict:
    import resource
    import time

    import numpy as np

    from dubins_env import formation_v0

    half = max(5.0, 0.5 * math.sqrt(2.5 * n))
    t0 = time.perf_counter()
    env = formation_v0.parallel_env(n_agents=n, start_region=(-half, half, -half, half))
    env.reset(seed=0)
    t1 = time.perf_counter()
    rng = np.random.default_rng(0)
    actions = {a: rng.uniform(-1, 1, 1).astype(np.float32) for a in env.agents}
    for _ in range(steps):
        env.step(actions)
    t2 = time.perf_counter()
    return {
        "n": n,
        "reset_s": t1 - t0,
        "step_s": (t2 - t1) / steps,
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 3000, 10000])
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--baseline", help="another checkout to time side by side (its step time and the ratio)")
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.steps)))
        return
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def run(n: int, tree: str):
        env = dict(os.environ, PYTHONPATH=tree)
        done = subprocess.run(
            [sys.executable, __file__, "--child", str(n), "--steps", str(args.steps)],
            capture_output=True,
            text=True,
            env=env,
            cwd=tree,
        )
        if done.returncode:
            return (done.stderr.strip().splitlines() or ["failed"])[-1]
        return json.loads(done.stdout.strip().splitlines()[-1])

    extra = " baseline step (ms) | baseline / this |" if args.baseline else ""
    print(
        f"| vehicles | make + reset (s) | step (ms) | step / (N log2 N) (ns) | peak memory (MiB) | "
        f"KiB per vehicle above the first row |{extra}"
    )
    print("| ---: | ---: | ---: | ---: | ---: | ---: |" + (" ---: | ---: |" if args.baseline else ""))
    base = None
    for n in args.sizes:
        row = run(n, here)
        if isinstance(row, str):
            print(f"| {n:,} | {row} | | | | |", flush=True)
            continue
        old = run(n, os.path.abspath(args.baseline)) if args.baseline else None
        base = base or row
        growth = "" if row is base else f"{1024 * (row['peak_mib'] - base['peak_mib']) / (n - base['n']):.1f}"
        per = 1e9 * row["step_s"] / (n * math.log2(n))
        cells = f"| {n:,} | {row['reset_s']:.2f} | {1e3 * row['step_s']:.1f} | {per:.0f} | {row['peak_mib']:.0f} | {growth} |"
        if isinstance(old, dict):
            cells += f" {1e3 * old['step_s']:.1f} | {old['step_s'] / row['step_s']:.1f}x |"
        elif old:
            cells += f" {old} | |"
        print(cells, flush=True)


if __name__ == "__main__":
    main()
