"""Environment throughput, side by side with PettingZoo-MPE2's simple_spread_v3 (6 agents).

    python benchmarks/bench_env.py [--seconds 3] [--plot FILE]

Rows, all in this one process with random actions (collisions on: pymunk narrow phase
behind a numpy broad phase with conservative advancement): MPE2 ``simple_spread_v3.parallel_env(N=6)`` when ``mpe2`` is installed
(``pip install '.[bench]'``), ``formation_v0.parallel_env(n_agents=6)``, and
``FormationVectorEnv(num_envs, 6)`` for several ``num_envs``; then the time per step of one
env against the number of vehicles (6 to 1000), and the state memory per vehicle. MPE2 and
``formation_v0`` are timed in alternating rounds, so that both see the same machine noise,
and their medians are compared.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dubins_env import formation_v0
from dubins_env.formation_vector import FormationVectorEnv


def timed(step, seconds: float) -> float:
    """Steps per second of ``step()`` over about ``seconds`` (after a short warm-up)."""
    for _ in range(20):
        step()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step()
        n += 1
    return n / (time.perf_counter() - t0)


def mpe2_stepper():
    try:
        from mpe2 import simple_spread_v3
    except ImportError:
        return None
    env = simple_spread_v3.parallel_env(N=6, max_cycles=10**9, continuous_actions=True)
    env.reset(seed=0)
    actions = {a: env.action_space(a).sample() for a in env.agents}
    return lambda: env.step(actions)


def parallel_stepper(n_agents: int = 6, formation: str = "triangle"):
    env = formation_v0.parallel_env(n_agents=n_agents, formation=formation,
                                    start_region=(-3 * n_agents**0.5 - 5, 3 * n_agents**0.5 + 5) * 2)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = {a: rng.uniform(-1, 1, 1).astype(np.float32) for a in env.possible_agents}

    def step():
        if not env.agents:
            env.reset()
        env.step({a: actions[a] for a in env.agents})

    return step


def parallel_rate(seconds: float, n_agents: int = 6, formation: str = "triangle") -> float:
    return timed(parallel_stepper(n_agents, formation), seconds)


def side_by_side(seconds: float, rounds: int = 5):
    """MPE2 and formation_v0 timed in alternating rounds (so that both see the same machine
    noise); returns the median rates ``(mpe2 or None, ours)``."""
    peer, ours = mpe2_stepper(), parallel_stepper()
    peer_rates, our_rates = [], []
    for _ in range(rounds):
        if peer:
            peer_rates.append(timed(peer, seconds / rounds))
        our_rates.append(timed(ours, seconds / rounds))
    return (float(np.median(peer_rates)) if peer else None), float(np.median(our_rates))


def vector_rate(num_envs: int, seconds: float) -> float:
    env = FormationVectorEnv(num_envs=num_envs, n_agents=6)
    env.reset(seed=0)
    actions = env.action_space.sample()
    return timed(lambda: env.step(actions), seconds)


def state_bytes_per_vehicle(num_envs: int = 1024) -> float:
    env = FormationVectorEnv(num_envs=num_envs, n_agents=6)
    f = env.task.fleet
    arrays = [f.poses, f.slots, f.speeds, f.radii, f.first_arrival, env.task._potential, env.task._feasible]
    per_env = [f.time, f.arrival_time, env.task.collisions, env.task.cycles, env.task.min_common_time]
    total = sum(a.nbytes for a in arrays) + sum(a.nbytes for a in per_env)
    return total / (num_envs * 6)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--plot", help="save the scaling curves (needs matplotlib)")
    args = parser.parse_args()
    peer, ours = side_by_side(2 * args.seconds)
    print(f"{'environment':<46}{'env steps/s':>14}{'agent steps/s':>16}{'vs MPE2':>10}")
    if peer:
        print(f"{'mpe2 simple_spread_v3 (6 agents)':<46}{peer:>14,.0f}{6 * peer:>16,.0f}{1.0:>9.1f}x")
    else:
        print("(mpe2 not installed: pip install '.[bench]' for the peer row)")

    def ratio(agent_steps):
        return f"{agent_steps / (6 * peer):>9.1f}x" if peer else "       n/a"

    print(f"{'formation_v0.parallel_env (6 vehicles)':<46}{ours:>14,.0f}{6 * ours:>16,.0f}{ratio(6 * ours)}")
    curve_envs = []
    for num_envs in (1, 16, 64, 256, 1024):
        rate = vector_rate(num_envs, args.seconds)
        curve_envs.append((num_envs, rate * num_envs * 6))
        name = f"FormationVectorEnv({num_envs}, 6)"
        print(f"{name:<46}{rate * num_envs:>14,.0f}{rate * num_envs * 6:>16,.0f}{ratio(rate * num_envs * 6)}")
    print("\none formation_v0 env, line formation, time per step against the number of vehicles:")
    curve_n = []
    for n in (6, 30, 100, 300, 1000):
        rate = parallel_rate(min(args.seconds, 2.0), n_agents=n, formation="line")
        curve_n.append((n, 1e6 / rate))
        print(f"  {n:>5} vehicles: {1e6 / rate:>9.0f} us/step ({rate * n:,.0f} vehicle steps/s)")
    print(f"\nstate memory: {state_bytes_per_vehicle():.0f} bytes per vehicle (FormationVectorEnv(1024, 6) arrays)")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
        a.loglog([c[0] for c in curve_envs], [c[1] for c in curve_envs], "o-", label="FormationVectorEnv, 6 vehicles")
        if peer:
            a.axhline(6 * peer, color="k", ls="--", label="MPE2 simple_spread_v3, 6 agents")
        a.set_xlabel("num_envs")
        a.set_ylabel("agent steps / s")
        a.legend(fontsize=8)
        a.grid(alpha=0.3, which="both")
        b.loglog([c[0] for c in curve_n], [c[1] for c in curve_n], "s-")
        b.set_xlabel("vehicles in one env")
        b.set_ylabel("us per step")
        b.grid(alpha=0.3, which="both")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
