"""How the oracle's formation error shrinks with the step size.

    python benchmarks/bench_oracle.py [--episodes 10] [--dts 0.2 0.1 0.05 0.025 0.0125]

For each dt: the formation error (RMS position error at T) of the oracle on the paper's
cases A, B, C and on a seeded random suite of 6-vehicle triangle formations, and the
slope of log(error) against log(dt) fitted over the dts (the observed order).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dubins_env.baselines.evaluation import evaluate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=10, help="random-suite episodes per dt")
    parser.add_argument("--dts", type=float, nargs="+", default=[0.2, 0.1, 0.05, 0.025, 0.0125])
    args = parser.parse_args()
    rows = []
    print(
        f"{'dt':>8}{'paper A':>12}{'paper B':>12}{'paper C':>12}{'random mean':>14}{'random max':>12}{'s/episode':>11}"
    )
    for dt in args.dts:
        t0 = time.perf_counter()
        paper = [evaluate("oracle", episodes=1, scenario=f"paper-{c}", dt=dt)["formation_error"] for c in "ABC"]
        rand = evaluate("oracle", episodes=args.episodes, seed=100, scenario="random", dt=dt)
        errs = [row["formation_error"] for row in rand["per_episode"]]
        per = (time.perf_counter() - t0) / (3 + args.episodes)
        rows.append((dt, paper, errs))
        print(
            f"{dt:>8g}"
            + "".join(f"{e:>12.2e}" for e in paper)
            + f"{np.mean(errs):>14.2e}{np.max(errs):>12.2e}{per:>11.2f}"
        )
    logdt = np.log([r[0] for r in rows])
    for name, pick in (
        ("paper cases (mean)", lambda r: np.mean(r[1])),
        ("random suite (mean)", lambda r: np.mean(r[2])),
        ("all episodes (max)", lambda r: max(max(r[1]), max(r[2]))),
    ):
        y = np.log([max(pick(r), 1e-300) for r in rows])
        slope = np.polyfit(logdt, y, 1)[0]
        print(f"observed order, {name}: error ~ dt^{slope:.2f}")


if __name__ == "__main__":
    main()
