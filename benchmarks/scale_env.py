"""How one env scales with its fleet: time per reset and step, and peak memory, per N.

    python benchmarks/scale_env.py [--sizes 100 1000 3000 10000] [--steps 5]

Each size runs in a fresh process (so each peak resident memory is its own), with the
default collision radius and a start region of 2.5 square units per vehicle (vehicles 1
apart placed at random need about 1.4: see ``dubins_env.scenarios.start_capacity``). Prints a table;
the memory added per vehicle should stay flat (linear memory); time per step grows with N.
"""

from __future__ import annotations

import argparse
import json
import math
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
    return {"n": n, "reset_s": t1 - t0, "step_s": (t2 - t1) / steps,
            "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 3000, 10000])
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.steps)))
        return
    print("| vehicles | make + reset (s) | step (ms) | peak memory (MiB) | KiB per vehicle above the first row |")
    print("| ---: | ---: | ---: | ---: | ---: |")
    base = None
    for n in args.sizes:
        done = subprocess.run([sys.executable, __file__, "--child", str(n), "--steps", str(args.steps)],
                              capture_output=True, text=True)
        if done.returncode:
            print(f"| {n:,} | {(done.stderr.strip().splitlines() or ['failed'])[-1]} | | | |", flush=True)
            continue
        row = json.loads(done.stdout.strip().splitlines()[-1])
        base = base or row
        growth = "" if row is base else f"{1024 * (row['peak_mib'] - base['peak_mib']) / (n - base['n']):.1f}"
        print(f"| {n:,} | {row['reset_s']:.2f} | {1e3 * row['step_s']:.1f} | {row['peak_mib']:.0f} | {growth} |",
              flush=True)


if __name__ == "__main__":
    main()
