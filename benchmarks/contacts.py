"""Where a policy's contacts happen: every contact of some episodes, with when, the pair's
relative heading and how much spare length each of the two had at the start.

    pip install torch==2.13.0 && pip install ".[rl]"     # for a policy file
    python benchmarks/contacts.py --policy examples/pretrained/vector-ppo-random6.zip --episodes 20

Flies ``--policy`` (a baseline or a policy file, which observes as it was trained to) on
random-6 at the separated arrival time (reset seeds ``--seed`` on, default 10,000: the
protocol's evaluation episodes) and prints one line per contact that begins (two centres
nearer than ``2 collision_radius``, sampled after every step; the env counts contacts
exactly, between steps too, so its count can be higher): the episode, the share of ``T``
flown, the pair, their relative heading (degrees) and the spare length ``v T - lm`` of each
(turning radii) at the start. The last line sums them up.
"""

from __future__ import annotations

import argparse

import numpy as np

from dubins_env import formation_v0
from dubins_env.baselines.suites import suite_kwargs
from dubins_env.checks import count_option, positive_int_option
from dubins_env.integrations.sb3 import policy_named
from planners.batch import feasible_lengths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", required=True, help="a baseline (oracle, shortest, random) or a policy file")
    parser.add_argument("--episodes", type=positive_int_option, default=20)
    parser.add_argument("--seed", type=count_option, default=10_000)
    args = parser.parse_args()
    policy, observe = policy_named(args.policy, seed=args.seed)
    env = formation_v0.parallel_env(**{**suite_kwargs("random-6"), **observe}, arrival_time="separated")
    contact = 2.0 * env.config.collision_radius
    spares_of_contacts = []
    print("episode  t/T   pair  relative heading  spare length at the start (turning radii)")
    for k in range(args.episodes):
        observations, _ = env.reset(seed=args.seed + k)
        if hasattr(policy, "reset"):
            policy.reset(env)
        lm = feasible_lengths(env.poses, env.slots, env.radii).lm
        spare = (env.speeds * env.arrival_time - lm) / env.radii
        touching: set = set()
        while env.agents:
            observations, _, _, _, _ = env.step(policy.act(env, observations))
            p = env.poses
            gaps = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
            now = {(i, j) for i, j in zip(*np.nonzero(np.triu(gaps < contact, 1)))}
            for i, j in sorted(now - touching):
                turn = abs((p[i, 2] - p[j, 2] + np.pi) % (2 * np.pi) - np.pi)
                print(
                    f"{k:7d}  {env.time / env.arrival_time:4.2f}  {i}-{j}   {np.degrees(turn):16.0f}  "
                    f"{spare[i]:.2f}, {spare[j]:.2f}"
                )
                spares_of_contacts.append(max(spare[i], spare[j]))
            touching = now
    env.close()
    most = np.asarray(spares_of_contacts)
    print(
        f"{len(most)} contacts in {args.episodes} episodes; the more spare of each pair: "
        + (f"min {most.min():.2f}, median {np.median(most):.2f}" if len(most) else "none")
    )


if __name__ == "__main__":
    main()
