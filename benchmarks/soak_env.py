"""Long-run checks: kinematic drift over a million steps, and flat memory in the env.

    python benchmarks/soak_env.py [--steps 1000000] [--env-steps 100000]

1. One vehicle circles with full left turn for ``--steps`` steps of the core integrator;
   its pose is compared with the closed-form circle at the same time (drift), and the
   heading must stay in [-pi, pi).
2. ``formation_v0`` (6 vehicles, collisions on) runs ``--env-steps`` steps with resets;
   the resident memory of the process is sampled as it goes and must not grow.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from dubins_env import formation_v0
from dubins_env.sim.fleet import Fleet


def drift(steps: int, dt: float = 0.05) -> None:
    fleet = Fleet(1, 1, dt, 0.1, 0.1)
    x0, y0, th0 = 3.0, -2.0, 0.5
    fleet.poses[0, 0] = (x0, y0, th0)
    u, d = np.ones((1, 1)), np.full(1, dt)
    t0 = time.perf_counter()
    worst_heading = 0.0
    for _ in range(steps):
        fleet.integrate(u, d)
        worst_heading = max(worst_heading, abs(fleet.poses[0, 0, 2]))
    elapsed = time.perf_counter() - t0
    th = th0 + dt * steps
    cx, cy = x0 - math.sin(th0), y0 + math.cos(th0)
    err = math.hypot(fleet.poses[0, 0, 0] - (cx + math.sin(th)), fleet.poses[0, 0, 1] - (cy - math.cos(th)))
    print(
        f"core: {steps:,} steps in {elapsed:.1f} s ({steps / elapsed:,.0f} steps/s); "
        f"position drift vs closed form {err:.2e}; max |heading| {worst_heading:.6f} (<= pi)"
    )


def rss_kib() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * (os.sysconf("SC_PAGE_SIZE") // 1024)


def memory(env_steps: int) -> None:
    env = formation_v0.parallel_env(max_cycles=500)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    samples = []
    t0 = time.perf_counter()
    for k in range(env_steps):
        if not env.agents:
            env.reset()
        env.step({a: rng.uniform(-1, 1, 1).astype(np.float32) for a in env.agents})
        if k % max(1, env_steps // 10) == 0:
            samples.append(rss_kib())
    elapsed = time.perf_counter() - t0
    print(
        f"formation_v0: {env_steps:,} steps ({env_steps // 500} episodes) in {elapsed:.1f} s; "
        f"resident memory at 10 points (KiB): " + ", ".join(str(s) for s in samples)
    )
    print(f"growth from the 2nd to the last sample: {samples[-1] - samples[1]} KiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--env-steps", type=int, default=100_000)
    args = parser.parse_args()
    drift(args.steps)
    memory(args.env_steps)


if __name__ == "__main__":
    main()
