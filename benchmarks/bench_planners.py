"""Queries per second of the planners, scalar and batched, side by side with OMPL.

    python benchmarks/bench_planners.py [--queries 20000] [--batch 200000] [--seed 0] [--plot FILE]

Scalar rows use ``--queries`` random pairs, batched rows ``--batch`` (one call each);
``--plot`` also saves the batched throughput against the number of queries.

OMPL's ``DubinsStateSpace.distance`` is timed two ways on the ``--batch`` queries:

- per query from Python, the way a user with poses in hand would call it: set the six
  coordinates of two states, then ask for the distance;
- best case: every state allocated and set before timing, only the ``distance`` calls
  timed. This is OMPL's own speed as far as Python can reach it, and the fair anchor.

Each row gets its ratio against both. Every row runs in this one process; both OMPL
timings and the batched rows are taken in five alternating rounds and the best of each is
reported, so that the ratios hold on a noisy machine.
"""

from __future__ import annotations

import argparse
import math
import random
import time

import numpy as np

from planners import (
    assign_slots,
    batch,
    batch_elongation,
    elongate,
    feasible_lengths,
    schedule_arrival,
    shortest_length,
    shortest_path,
)


def rate(func, items, repeat: int = 3) -> float:
    """Best of `repeat` runs, in calls per second."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for item in items:
            func(*item)
        best = min(best, time.perf_counter() - t0)
    return len(items) / best


def ompl_space():
    try:
        from ompl import base as ob
    except ImportError:
        return None
    return ob.DubinsStateSpace(1.0)


def ompl_distance(space):
    """OMPL per query from Python: the two states set from the poses, then the distance."""
    a, b = space.allocState(), space.allocState()

    def distance(s, g):
        a.setX(s[0])
        a.setY(s[1])
        a.setYaw(s[2])  # noqa: E702
        b.setX(g[0])
        b.setY(g[1])
        b.setYaw(g[2])  # noqa: E702
        return space.distance(a, b)

    return distance


def ompl_states(space, poses):
    """One OMPL state per pose, allocated and set (before any timing)."""
    states = []
    for x, y, yaw in poses.tolist():
        state = space.allocState()
        state.setX(x)
        state.setY(y)
        state.setYaw(yaw)  # noqa: E702
        states.append(state)
    return states


def rate_distance_only(space, pairs) -> float:
    """OMPL's best case, in calls per second: only ``space.distance`` in the timed loop."""
    distance = space.distance
    t0 = time.perf_counter()
    for a, b in pairs:
        distance(a, b)
    return len(pairs) / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--queries", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--batch", type=int, default=200000)
    parser.add_argument("--plot", help="save the scaling curve (needs matplotlib)")
    args = parser.parse_args()
    rng = random.Random(args.seed)

    def pose():
        return (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi))

    pairs = [(pose(), pose()) for _ in range(args.queries)]
    few = pairs[: max(1, args.queries // 10)]
    with_length = []
    for s, g in few:
        fs = feasible_lengths(s, g)
        lo, hi = fs.intervals[rng.randrange(len(fs.intervals))]
        with_length.append((s, g, lo + rng.random() * (min(hi, lo + 10.0) - lo)))

    space = ompl_space()
    ompl = ompl_distance(space) if space is not None else None
    if ompl is not None:  # the two must agree before their speeds mean anything
        worst = max(abs(ompl(s, g) - shortest_length(s, g)) for s, g in pairs[:2000])
        assert worst < 1e-9, f"OMPL and planners disagree by {worst}"

    rows = [
        ("shortest_length", rate(shortest_length, pairs)),
        ("shortest_path", rate(shortest_path, pairs)),
        ("feasible_lengths", rate(feasible_lengths, pairs)),
        ("elongate", rate(elongate, with_length, repeat=1)),
    ]
    nb = args.batch
    brng = np.random.default_rng(args.seed)
    bs = np.column_stack([brng.uniform(-5, 5, nb), brng.uniform(-5, 5, nb), brng.uniform(-np.pi, np.pi, nb)])
    bg = np.column_stack([brng.uniform(-5, 5, nb), brng.uniform(-5, 5, nb), brng.uniform(-np.pi, np.pi, nb)])
    batched = {"batch.shortest_lengths": batch.shortest_lengths, "batch.feasible_lengths": batch.feasible_lengths}
    best = dict.fromkeys(batched, 0.0)
    peer = {}  # OMPL's two timings, on the batched queries
    if ompl is not None:
        batch_pairs = list(zip(bs.tolist(), bg.tolist()))
        state_pairs = list(zip(ompl_states(space, bs), ompl_states(space, bg)))
        check = np.array([space.distance(a, b) for a, b in state_pairs[:2000]])
        worst = np.abs(check - batch.shortest_lengths(bs[:2000], bg[:2000])).max()
        assert worst < 1e-9, f"OMPL and planners.batch disagree by {worst}"
        peer = {"best case": 0.0, "per query": 0.0}
    # the batched rows and both OMPL timings in alternating rounds, best of each: all see the same machine
    for _ in range(5):
        if peer:
            peer["best case"] = max(peer["best case"], rate_distance_only(space, state_pairs))
            peer["per query"] = max(peer["per query"], rate(ompl, batch_pairs, repeat=1))
        for name, func in batched.items():
            best[name] = max(best[name], rate(lambda a, b, func=func: func(a, b), [(bs, bg)], repeat=1) * nb)
    rows += list(best.items())
    # elongate, many pairs at once: closed-form lengths (>= lm + 2 pi r), and a mix of all kinds
    ne = max(1, min(2000, nb // 40))
    fb = batch.feasible_lengths(bs[:ne], bg[:ne])
    loop_len = fb.lm + 2 * np.pi + brng.uniform(0, 10, ne)
    mixed = fb.lm + brng.uniform(0, 10, ne)
    mixed = np.where(fb.contains(mixed), mixed, np.where(np.isfinite(fb.second_lo), fb.second_lo, fb.lm))
    for name, lens in (("closed-form lengths", loop_len), ("any feasible lengths", mixed)):
        t0 = time.perf_counter()
        batch_elongation.elongate(bs[:ne], bg[:ne], lens)
        fast = ne / (time.perf_counter() - t0)
        t0 = time.perf_counter()
        for i in range(ne):
            elongate(bs[i], bg[i], lens[i])
        slow = ne / (time.perf_counter() - t0)
        print(f"batch_elongation.elongate, {ne} pairs, {name}: {fast:,.0f} paths/s (scalar loop {slow:,.0f} paths/s)")
    print(
        f"{len(pairs)} random scalar queries (elongate: {len(with_length)}), {nb} batched, poses in [-5, 5]^2, radius 1"
    )
    if peer:
        print("OMPL DubinsStateSpace.distance, timed two ways on the batched queries:")
        print("  best case: states allocated and set before timing, only distance(a, b) timed (the fair anchor)")
        print("  per query: the six coordinates set from Python before each distance(a, b)")
    print(f"{'function':<40}{'queries/s':>12}{'vs OMPL best case':>19}{'vs OMPL per query':>19}")
    for name, value in rows:
        ratios = (
            "".join(f"{value / peer[k]:>18.3f}x" for k in ("best case", "per query"))
            if peer
            else f"{'n/a':>19}{'n/a':>19}"
        )
        print(f"{'planners.' + name:<40}{value:>12,.0f}{ratios}")
    if peer:
        for k, label in (("best case", "OMPL distance, best case"), ("per query", "OMPL distance, per query")):
            ratios = "".join(f"{peer[k] / peer[j]:>18.3f}x" for j in ("best case", "per query"))
            print(f"{label:<40}{peer[k]:>12,.0f}{ratios}")
    else:
        print("(OMPL not installed: pip install '.[bench]' for the peer columns)")
    for n in (100, 1000):
        starts = np.column_stack([brng.uniform(-50, 50, n), brng.uniform(-50, 50, n), brng.uniform(0, 2 * np.pi, n)])
        slots = np.column_stack([brng.uniform(-20, 20, n), brng.uniform(-20, 20, n), np.zeros(n)])
        t0 = time.perf_counter()
        schedule_arrival(starts, slots)
        took = time.perf_counter() - t0
        print(f"schedule_arrival, {n} vehicles (feasible sets, common time, every elongated path): {took:.3f} s")
    for n in (100, 1000):
        t0 = time.perf_counter()
        assign_slots(starts[:n], slots[:n])
        print(f"assign_slots, {n} vehicles ({n * n} feasible sets and the matchings): {time.perf_counter() - t0:.3f} s")
    sizes = [10, 100, 1000, 10000, 100000, nb]
    curve = [
        (
            m,
            rate(lambda a, b: batch.feasible_lengths(a, b), [(bs[:m], bg[:m])], repeat=5) * m,
            rate(lambda a, b: batch.shortest_lengths(a, b), [(bs[:m], bg[:m])], repeat=5) * m,
        )
        for m in sizes
    ]
    print("batched throughput against the number of queries (queries/s):")
    print(f"{'queries':>10}{'shortest_lengths':>20}{'feasible_lengths':>20}")
    for m, feas, short in curve:
        print(f"{m:>10}{short:>20,.0f}{feas:>20,.0f}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        ax.loglog([c[0] for c in curve], [c[2] for c in curve], "o-", label="batch.shortest_lengths")
        ax.loglog([c[0] for c in curve], [c[1] for c in curve], "s-", label="batch.feasible_lengths")
        if peer:
            ax.axhline(peer["best case"], color="k", ls="-", label="OMPL distance, best case (states set before)")
            ax.axhline(peer["per query"], color="k", ls="--", label="OMPL distance, per query from Python")
        ax.set_xlabel("queries per call")
        ax.set_ylabel("queries / s")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
