"""Environment throughput, side by side with the peers: MPE2, JaxMARL and VMAS.

    python benchmarks/bench_env.py [--seconds 3] [--plot FILE]

Every row uses random actions (a bank of 64 random action batches drawn before timing,
cycled) with collisions on (numpy decides disc contacts, pymunk only discs against
obstacles). The compared rows run in one worker process each, built once and timed one at a
time in five alternating rounds, so that all see the same machine noise; medians are
compared.

1. ``formation_v0.parallel_env(n_agents=6)`` against MPE2 ``simple_spread_v3.parallel_env(N=6)``.
2. ``FormationVectorEnv(1024, 6)``, its autoresets included (about 4 envs start a new
   episode each step), against JaxMARL ``MPE_simple_spread_v3`` with 6 agents
   (``jax.jit(jax.vmap(env.step_env))`` over 1024 envs, on the CPU, timed after compilation;
   ``step_env`` does not reset) and VMAS ``simple_spread`` with 6 agents (1024 envs, torch CPU).
3. ``FormationVectorEnv(num_envs, 6)`` for several ``num_envs``; the time per step of one env
   against the number of vehicles (6 to 1000); the state memory per vehicle.

``--baseline DIR`` also times the ``FormationVectorEnv(1024, 6)`` of another checkout (``git
worktree add DIR <commit>``) in the same rounds, for the speed-up of a change.

A peer that is not installed is named with how to install it (``pip install torch==2.13.0``,
the CPU build, then ``pip install '.[bench]'``).
"""

from __future__ import annotations

import argparse
import multiprocessing
import time

import numpy as np

from dubins_env import formation_v0
from dubins_env.envs.formation_vector import FormationVectorEnv


def timed(step, seconds: float) -> float:
    """Steps per second of ``step()`` over about ``seconds`` (after a short warm-up)."""
    for _ in range(20):
        step()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step()
        n += 1
    return n / (time.perf_counter() - t0)


def cycling(step, bank: list):
    """A stepper that calls ``step`` with the actions of ``bank``, one after the other, round and round."""
    box = {"t": 0}

    def go():
        step(bank[box["t"] % len(bank)])
        box["t"] += 1

    return go


def mpe2_module():
    """MPE2's simple_spread (``simple_spread_v4`` from mpe2 1.2, ``simple_spread_v3`` before), or None."""
    try:
        from mpe2 import simple_spread_v4 as module
    except ImportError:
        try:
            from mpe2 import simple_spread_v3 as module
        except ImportError:
            return None
    return module


def mpe2_stepper():
    module = mpe2_module()
    if module is None:
        return None
    env = module.parallel_env(N=6, max_cycles=10**9, continuous_actions=True)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    bank = [{a: rng.uniform(0, 1, env.action_space(a).shape).astype(np.float32) for a in env.agents} for _ in range(64)]
    return cycling(env.step, bank)


def jaxmarl_stepper(num_envs: int = 1024, n_agents: int = 6):
    """JaxMARL's simple_spread with ``n_agents``: its step, jit-compiled and vmapped over envs."""
    try:
        import jax
        from jaxmarl import make
    except ImportError:
        return None
    env = make("MPE_simple_spread_v3", num_agents=n_agents, num_landmarks=n_agents)
    keys = jax.random.split(jax.random.PRNGKey(0), num_envs)
    _, state = jax.vmap(env.reset)(keys)
    step = jax.jit(jax.vmap(env.step_env))
    rng = np.random.default_rng(0)
    n_actions = env.action_space(env.agents[0]).n
    bank = [
        {a: jax.numpy.asarray(rng.integers(0, n_actions, num_envs), dtype=jax.numpy.int32) for a in env.agents}
        for _ in range(64)
    ]
    box = {"state": state, "t": 0}

    def go():
        _, box["state"], reward, _, _ = step(keys, box["state"], bank[box["t"] % 64])
        box["t"] += 1
        jax.block_until_ready(reward)

    go()  # compile before timing
    return go


def vmas_stepper(num_envs: int = 1024, n_agents: int = 6):
    """VMAS simple_spread with ``n_agents`` on torch's CPU device."""
    try:
        import torch
        import vmas
    except ImportError:
        return None
    env = vmas.make_env(
        "simple_spread", num_envs=num_envs, device="cpu", continuous_actions=True, n_agents=n_agents, seed=0
    )
    env.reset()
    torch.set_flush_denormal(True)  # its best case: tiny velocities otherwise slow it down up to 5x
    gen = torch.Generator().manual_seed(0)
    bank = [[torch.rand((num_envs, 2), generator=gen) * 2 - 1 for _ in env.agents] for _ in range(64)]
    return cycling(env.step, bank)


def vector_stepper(num_envs: int = 1024, n_agents: int = 6):
    """``FormationVectorEnv`` with random actions; its NEXT_STEP autoresets run inside the steps."""
    return _random_stepper(FormationVectorEnv, num_envs, n_agents)


def _random_stepper(vector_env, num_envs: int, n_agents: int):
    env = vector_env(num_envs=num_envs, n_agents=n_agents)
    env.reset(seed=0)
    bank = np.random.default_rng(0).uniform(-1, 1, (64, num_envs, n_agents)).astype(np.float32)
    return cycling(env.step, bank)


def baseline_stepper(tree: str, num_envs: int = 1024, n_agents: int = 6):
    """:func:`vector_stepper` of the checkout at ``tree`` (in this worker process only: the
    project's modules are imported again from there)."""
    import inspect
    import os
    import sys

    for name in [m for m in sys.modules if m.split(".")[0] in ("dubins_env", "planners")]:
        del sys.modules[name]
    sys.path.insert(0, os.path.abspath(tree))
    from dubins_env.envs.formation_vector import FormationVectorEnv as Baseline

    assert inspect.getfile(Baseline).startswith(os.path.abspath(tree)), inspect.getfile(Baseline)
    return _random_stepper(Baseline, num_envs, n_agents)


def parallel_stepper(n_agents: int = 6, formation: str = "triangle"):
    env = formation_v0.parallel_env(
        n_agents=n_agents, formation=formation, start_region=(-3 * n_agents**0.5 - 5, 3 * n_agents**0.5 + 5) * 2
    )
    env.reset(seed=0)
    bank = np.random.default_rng(0).uniform(-1, 1, (64, n_agents, 1)).astype(np.float32)
    box = {"t": 0}

    def step():
        if not env.agents:
            env.reset()
        actions = bank[box["t"] % 64]
        env.step({a: actions[k] for k, a in enumerate(env.agents)})
        box["t"] += 1

    return step


def parallel_rate(seconds: float, n_agents: int = 6, formation: str = "triangle") -> float:
    return timed(parallel_stepper(n_agents, formation), seconds)


def _serve(conn, factory: str, args: tuple) -> None:
    """A worker process: build one stepper, then time it for as long as it is asked."""
    try:
        stepper = globals()[factory](*args)
    except BaseException:
        import traceback

        conn.send(traceback.format_exc())  # the caller raises it
        return
    conn.send(stepper is not None)
    while (seconds := conn.recv()) is not None:
        conn.send(timed(stepper, seconds))


def side_by_side(steppers: dict, seconds: float, rounds: int = 5) -> dict:
    """Steps per second of each stepper, given as ``name: (factory, args)``, each in its own
    process (one runtime's threads and caches cannot slow another down: after JAX has run in
    a process, numpy in it was up to a quarter slower) and timed one at a time in alternating
    rounds, so that all see the same machine noise; the medians, None for a peer not installed."""
    context = multiprocessing.get_context("spawn")
    workers = {}
    for name, (factory, args) in steppers.items():
        mine, theirs = context.Pipe()
        process = context.Process(target=_serve, args=(theirs, factory, args), daemon=True)
        process.start()
        ready = mine.recv()
        if isinstance(ready, str):
            for conn, started in workers.values():  # stop the others before raising
                conn.send(None)
                started.join()
            process.join()
            raise RuntimeError(f"the {name} stepper failed:\n{ready}")
        if ready:
            workers[name] = (mine, process)
        else:
            mine.send(None)
            process.join()
    rates = {name: [] for name in workers}
    for _ in range(rounds):
        for name, (conn, _) in workers.items():
            conn.send(seconds / rounds)
            rates[name].append(conn.recv())
    for conn, process in workers.values():
        conn.send(None)
        process.join()
    return {name: float(np.median(rates[name])) if name in rates else None for name in steppers}


def vector_rate(num_envs: int, seconds: float) -> float:
    return timed(vector_stepper(num_envs), seconds)


def state_bytes_per_vehicle(num_envs: int = 1024) -> float:
    env = FormationVectorEnv(num_envs=num_envs, n_agents=6)
    f = env.task.fleet
    arrays = [f.poses, f.slots, f.speeds, f.radii, f.first_arrival, env.task._potential, env.task._feasible]
    per_env = [f.time, f.arrival_time, env.task.collisions.counts, env.task.cycles, env.task.min_common_time]
    total = sum(a.nbytes for a in arrays) + sum(a.nbytes for a in per_env)
    return total / (num_envs * 6)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--plot", help="save the scaling curves (needs matplotlib)")
    parser.add_argument(
        "--baseline",
        help="another checkout (git worktree add DIR <commit>): its "
        "FormationVectorEnv(1024, 6) is timed in the same rounds",
    )
    args = parser.parse_args()
    single = side_by_side({"mpe2": ("mpe2_stepper", ()), "ours": ("parallel_stepper", ())}, 2 * args.seconds)
    peer, ours = single["mpe2"], single["ours"]
    print(f"{'environment':<58}{'env steps/s':>14}{'agent steps/s':>16}{'ours / peer':>12}")
    print(f"{'formation_v0.parallel_env (6 vehicles)':<58}{ours:>14,.0f}{6 * ours:>16,.0f}{'':>12}")
    if peer:
        label = f"  mpe2 {mpe2_module().__name__.split('.')[-1]}.parallel_env (6 agents)"
        print(f"{label:<58}{peer:>14,.0f}{6 * peer:>16,.0f}{ours / peer:>11.1f}x")
    else:
        print("  (mpe2 not installed: pip install '.[bench]')")
    e = 1024
    steppers = {"ours": ("vector_stepper", (e,)), "jaxmarl": ("jaxmarl_stepper", (e,)), "vmas": ("vmas_stepper", (e,))}
    if args.baseline:
        steppers["baseline"] = ("baseline_stepper", (args.baseline, e))
    batched = side_by_side(steppers, 3 * args.seconds)
    mine = batched["ours"] * e
    print(f"{f'FormationVectorEnv({e}, 6), autoresets included':<58}{mine:>14,.0f}{6 * mine:>16,.0f}{'':>12}")
    if args.baseline:
        rate = batched["baseline"] * e
        print(
            f"{f'  the same at {args.baseline}':<58}{rate:>14,.0f}{6 * rate:>16,.0f}{mine / rate:>11.1f}x"
            f"   ({1e3 / batched['ours']:.2f} ms a step here, {1e3 / batched['baseline']:.2f} ms there)"
        )
    names = {
        "jaxmarl": f"  JaxMARL MPE_simple_spread_v3, 6 agents, jit(vmap) x {e}, CPU",
        "vmas": f"  VMAS simple_spread, 6 agents, {e} envs, torch CPU",
    }
    for key, label in names.items():
        if batched[key]:
            rate = batched[key] * e
            print(f"{label:<58}{rate:>14,.0f}{6 * rate:>16,.0f}{mine / rate:>11.1f}x")
        else:
            print(f"  ({key} not installed: pip install torch==2.13.0, then pip install '.[bench]')")
    curve_envs = []
    for num_envs in (1, 16, 64, 256, 1024):
        rate = vector_rate(num_envs, args.seconds)
        curve_envs.append((num_envs, rate * num_envs * 6))
        name = f"FormationVectorEnv({num_envs}, 6)"
        print(f"{name:<58}{rate * num_envs:>14,.0f}{rate * num_envs * 6:>16,.0f}{'':>12}")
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
        for key, style in (("jaxmarl", "--"), ("vmas", ":")):
            if batched[key]:
                a.axhline(6 * e * batched[key], color="k", ls=style, label=names[key].strip())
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
