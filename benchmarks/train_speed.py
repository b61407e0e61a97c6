"""Training throughput of each route, in vehicle-steps per second, side by side in one run.

    pip install torch==2.13.0 && pip install ".[rl]"
    python benchmarks/train_speed.py [--steps 300000] [--routes sb3-protocol sb3-large=1000000]
    python benchmarks/train_speed.py --steps 2000000 --score --seeds 0 1 2 \
        --routes sb3-protocol vector-ppo vector-ppo-recommended

Routes (one core, ``torch.set_num_threads(1)``, each trained on random 6-vehicle triangles
with the protocol's observations: ``dt`` 0.1, two neighbours, feasibility features, the
shaped reward; arrival at the minimum time):

- ``sb3-protocol``: the benchmark protocol's PPO (``benchmarks/rl_benchmark.py``): 16 envs,
  ``n_steps=256``, ``batch_size=1024``, 10 epochs, SB3's 64 x 64 MLP, ``VecNormalize``;
- ``sb3-large``: the same PPO on 128 envs with ``n_steps=32`` (the same 4,096 env steps of
  rollout) and ``batch_size=8192``: fewer, larger optimizer steps on the same samples;
- ``sb3-xl``: 512 envs, ``n_steps=8`` (the same 4,096 env steps), one minibatch of the whole
  rollout (24,576 vehicle-steps): ten optimizer steps a rollout;
- ``vector-ppo``: :func:`dubins_env.integrations.vector_ppo.train` with the protocol's
  settings (SB3's update without SB3's per-step and per-minibatch overhead);
- ``vector-ppo-128-e5``: the same on 128 envs of 32 steps with 5 epochs;
- ``vector-ppo-recommended``: its recommended settings, ``vector_ppo.RECOMMENDED`` (64 envs
  of 64 steps, 4 epochs, learning rate 1e-3); ``vector-ppo-recommended-e3``: the same with
  3 epochs;
- ``imitation-ppo``: the PPO of :func:`dubins_env.integrations.imitation.fine_tune`'s
  settings (16 envs, 256 x 256 MLPs) from an untrained clone.

Each route is trained once per ``--seeds`` seed, for ``--steps`` vehicle-steps or its own
``ROUTE=STEPS``. Prints one row per route (vehicle-steps and seconds a run, vehicle-steps/s
over its runs, ratio to ``sb3-protocol``) and the share of the time spent stepping the env (measured by timing the
env's own ``step`` calls), which tells whether the env or the learner limits a route. With
``--score`` each trained policy is also scored on random-6 (20 episodes, reset seeds 10,000
on, the protocol's minimum arrival time), the row giving the mean over the seeds and each
seed's formation error: a route is only worth its speed if it learns as much from the same
vehicle-steps.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dubins_env.baselines.suites import COMMON
from dubins_env.checks import count_option, positive_int_option
from dubins_env.integrations.vector_ppo import RECOMMENDED  # numpy only: torch and SB3 load when a route runs

TRAIN = dict(n_agents=6, formation="triangle", scenario="random", reward="shaped", feasibility_features=True)
GAMMA = 0.995


class env_time:
    """Within the block, the seconds spent in ``FormationVectorEnv.step`` and ``reset_finished``
    (patched on the class, so the env that a route builds itself is timed too)."""

    def __enter__(self) -> "env_time":
        from dubins_env.envs.formation_vector import FormationVectorEnv

        self.cls, self.seconds, self.saved = FormationVectorEnv, 0.0, {}
        for name in ("step", "reset_finished"):
            inner = self.saved[name] = getattr(FormationVectorEnv, name)

            def timed(env, *a, _inner=inner, **k):
                start = time.perf_counter()
                try:
                    return _inner(env, *a, **k)
                finally:
                    self.seconds += time.perf_counter() - start

            setattr(FormationVectorEnv, name, timed)
        return self

    def __exit__(self, *exc) -> None:
        for name, inner in self.saved.items():
            setattr(self.cls, name, inner)


def sb3_route(steps: int, num_envs: int, n_steps: int, batch_size: int, seed: int = 0):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from dubins_env.envs.formation_vector import FormationVectorEnv
    from dubins_env.integrations.sb3 import SB3Policy, vehicle_vec_env

    with env_time() as timer:
        envs = FormationVectorEnv(num_envs=num_envs, shaping_gamma=GAMMA, **TRAIN, **COMMON)
        venv = VecNormalize(VecMonitor(vehicle_vec_env(envs)), norm_obs=True, norm_reward=False, gamma=GAMMA)
        model = PPO("MlpPolicy", venv, seed=seed, gamma=GAMMA, n_steps=n_steps, batch_size=batch_size, verbose=0)
        start = time.perf_counter()
        model.learn(total_timesteps=steps)
        seconds = time.perf_counter() - start
    return model.num_timesteps, seconds, timer.seconds, SB3Policy(model, normalizer=venv)


def vector_route(steps: int, seed: int = 0, **settings):
    """:func:`dubins_env.integrations.vector_ppo.train` with ``settings`` over its defaults
    (the protocol's)."""
    from dubins_env.integrations import vector_ppo

    with env_time() as timer:
        start = time.perf_counter()
        policy = vector_ppo.train(dict(TRAIN, **COMMON, shaping_gamma=GAMMA), steps, seed=seed, gamma=GAMMA, **settings)
        seconds = time.perf_counter() - start
    return policy.model.num_timesteps, seconds, timer.seconds, policy


def imitation_route(steps: int, seed: int = 0):
    from dubins_env.integrations import imitation
    from dubins_env.integrations.sb3 import ObservationNorm, SB3Policy

    model, _ = imitation.make_ppo(dict(TRAIN, **COMMON), num_envs=1, seed=seed)
    size = model.observation_space.shape[0]
    policy = SB3Policy(model, normalizer=ObservationNorm(np.zeros(size), np.ones(size)))
    with env_time() as timer:
        start = time.perf_counter()
        tuned = imitation.fine_tune(policy, dict(TRAIN, **COMMON), steps, seed=seed, critic_warmup=0)
        seconds = time.perf_counter() - start
    return tuned.model.num_timesteps, seconds, timer.seconds, tuned


ROUTES = {
    "sb3-protocol": lambda steps, seed: sb3_route(steps, 16, 256, 1024, seed),
    "sb3-large": lambda steps, seed: sb3_route(steps, 128, 32, 8192, seed),
    "sb3-xl": lambda steps, seed: sb3_route(steps, 512, 8, 24576, seed),
    "vector-ppo": lambda steps, seed: vector_route(steps, seed, num_envs=16, n_steps=256),
    "vector-ppo-128-e5": lambda steps, seed: vector_route(steps, seed, num_envs=128, n_steps=32, n_epochs=5),
    "vector-ppo-recommended": lambda steps, seed: vector_route(steps, seed, **RECOMMENDED),
    "vector-ppo-recommended-e3": lambda steps, seed: vector_route(steps, seed, **dict(RECOMMENDED, n_epochs=3)),
    "imitation-ppo": imitation_route,
}


def route_option(text: str) -> tuple:
    """``NAME`` or ``NAME=STEPS`` (a route of :data:`ROUTES` and its own budget) for argparse."""
    name, _, steps = text.partition("=")
    if name not in ROUTES:
        raise argparse.ArgumentTypeError(f"unknown route {name!r}; allowed: {', '.join(ROUTES)}")
    return name, positive_int_option(steps) if steps else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=positive_int_option, default=300_000, help="vehicle-steps per route")
    parser.add_argument(
        "--routes",
        nargs="+",
        type=route_option,
        default=[(name, None) for name in ROUTES],
        metavar="ROUTE[=STEPS]",
        help=f"routes to train (of {', '.join(ROUTES)}), each for --steps or its own =STEPS vehicle-steps",
    )
    parser.add_argument("--score", action="store_true", help="score each trained policy on random-6")
    parser.add_argument(
        "--seeds", nargs="+", type=count_option, default=[0], help="training seeds: each route once per seed"
    )
    parser.add_argument(
        "--episodes", type=positive_int_option, default=20, help="episodes --score flies (the protocol: 20)"
    )
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    runs: list = [[] for _ in args.routes]
    for seed in args.seeds:  # seed by seed, every route in turn: a change in the machine's load spreads over all
        for (name, steps), done_runs in zip(args.routes, runs):
            done, seconds, env_seconds, policy = ROUTES[name](steps or args.steps, seed)
            done_runs.append((done, seconds, env_seconds, score(policy, args.episodes) if args.score else None))
            print(f"{name}, seed {seed}: {done} vehicle-steps in {seconds:.1f} s", flush=True)
    print_table([(name, done_runs) for (name, _), done_runs in zip(args.routes, runs)], args.seeds, args.score)


def print_table(rows: list, seeds: list, scored: bool) -> None:
    """The Markdown table: per route its vehicle-steps/s over every seed's run, the ratio to
    ``sb3-protocol``'s and, when scored, the formation error and success rates averaged over
    the seeds (with each seed's formation error)."""
    rates = [sum(r[0] for r in runs) / sum(r[1] for r in runs) for _, runs in rows]
    base = next((rate for (name, _), rate in zip(rows, rates) if name == "sb3-protocol"), None)
    head = " random-6 formation error | per seed | success at 0.5 / 0.25 / 0.1 |" if scored else ""
    print(f"\n| route | seeds | vehicle-steps | seconds | vehicle-steps/s | vs sb3-protocol | env share |{head}")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |" + (" ---: | --- | --- |" if scored else ""))
    for (name, runs), rate in zip(rows, rates):
        done, seconds, env_seconds = (sum(r[k] for r in runs) for k in range(3))
        ratio = f"{rate / base:.2f}x" if base else "-"
        line = (
            f"| {name} | {' '.join(map(str, seeds))} | {done // len(runs):,} | {seconds / len(runs):.1f} | "
            f"{rate:,.0f} | {ratio} | {env_seconds / seconds:.0%} |"
        )
        if scored:
            errors = [r[3][0] for r in runs]
            success = [np.mean([r[3][1][tol] for r in runs]) for tol in runs[0][3][1]]
            line += f" {np.mean(errors):.3f} | {' / '.join(f'{e:.3f}' for e in errors)} |"
            line += f" {' / '.join(f'{v:.2f}' for v in success)} |"
        print(line)


def score(policy, episodes: int = 20) -> tuple:
    """Formation error and success rates of ``policy`` on random-6 (the protocol's scoring)."""
    from dubins_env.baselines.evaluation import evaluate
    from dubins_env.baselines.suites import SUITES

    result = evaluate(policy, episodes=episodes, seed=10_000, feasibility_features=True, **COMMON, **SUITES["random-6"])
    return result["formation_error"], result["success_rates"]


if __name__ == "__main__":
    main()
