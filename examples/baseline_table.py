"""The README's baseline table: oracle, shortest and random on the paper cases and a random suite.

    python examples/baseline_table.py [--episodes 20] [--seed 0]

Each row is what ``dubins-env evaluate --policy P --scenario S --episodes N --seed 0``
prints (paper cases are deterministic, one episode each; random policies are seeded).
"""

import argparse

from dubins_env.baselines.evaluation import evaluate
from dubins_env.checks import count_option, positive_int_option


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=positive_int_option, default=20)
    parser.add_argument("--seed", type=count_option, default=0)
    args = parser.parse_args()
    print(
        "| policy | scenario | episodes | formation error (mean) | heading RMSE (mean) | arrival spread (mean) | success rate | collisions / episode | collision-free rate | safe success rate |"
    )
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for policy in ("oracle", "shortest", "random"):
        for scenario in ("paper-A", "paper-B", "paper-C", "random"):
            episodes = args.episodes if scenario == "random" else 1
            r = evaluate(policy, episodes=episodes, seed=args.seed, scenario=scenario)
            spread = "n/a" if r["arrival_spread"] is None else f"{r['arrival_spread']:.3f}"
            print(
                f"| {policy} | {scenario} | {episodes} | {r['formation_error']:.2e} | {r['heading_rmse']:.2e} | "
                f"{spread} | {r['success_rate']:.2f} | {r['collisions']:.2f} | {r['collision_free_rate']:.2f} | "
                f"{r['safe_success_rate']:.2f} |"
            )


if __name__ == "__main__":
    main()
