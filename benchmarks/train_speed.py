"""Training throughput of each route, in vehicle-steps per second, side by side in one run.

    pip install torch==2.13.0 && pip install ".[rl]"
    python benchmarks/train_speed.py [--steps 300000] [--routes sb3-protocol sb3-large]

Routes (one core, ``torch.set_num_threads(1)``, each trained on random 6-vehicle triangles
with the protocol's observations: ``dt`` 0.1, two neighbours, feasibility features, the
shaped reward; arrival at the minimum time):

- ``sb3-protocol``: the benchmark protocol's PPO (``benchmarks/rl_benchmark.py``): 16 envs,
  ``n_steps=256``, ``batch_size=1024``, 10 epochs, SB3's 64 x 64 MLP, ``VecNormalize``;
- ``sb3-large``: the same PPO on 128 envs with ``n_steps=32`` (the same 4,096 env steps of
  rollout) and ``batch_size=8192``: fewer, larger optimizer steps on the same samples;
- ``sb3-xl``: 512 envs, ``n_steps=8`` (the same 4,096 env steps), one minibatch of the whole
  rollout (24,576 vehicle-steps): ten optimizer steps a rollout;
- ``imitation-ppo``: the PPO of :func:`dubins_env.integrations.imitation.fine_tune`'s
  settings (16 envs, 256 x 256 MLPs) from an untrained clone.

Prints one row per route (vehicle-steps, seconds, vehicle-steps/s, ratio to
``sb3-protocol``) and the share of the time spent stepping the env (measured by timing the
env's own ``step`` calls), which tells whether the env or the learner limits a route. With
``--score`` each trained policy is also scored on random-6 (20 episodes, reset seeds 10,000
on, the protocol's minimum arrival time): a route is only worth its speed if it learns as
much from the same vehicle-steps.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dubins_env.baselines.suites import COMMON
from dubins_env.checks import positive_int_option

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
    "sb3-protocol": lambda steps: sb3_route(steps, 16, 256, 1024),
    "sb3-large": lambda steps: sb3_route(steps, 128, 32, 8192),
    "sb3-xl": lambda steps: sb3_route(steps, 512, 8, 24576),
    "imitation-ppo": imitation_route,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=positive_int_option, default=300_000, help="vehicle-steps per route")
    parser.add_argument("--routes", nargs="+", choices=tuple(ROUTES), default=list(ROUTES))
    parser.add_argument("--score", action="store_true", help="score each trained policy on random-6")
    parser.add_argument(
        "--episodes", type=positive_int_option, default=20, help="episodes --score flies (the protocol: 20)"
    )
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    rows = []
    for name in args.routes:
        done, seconds, env_seconds, policy = ROUTES[name](args.steps)
        error = score(policy, args.episodes) if args.score else None
        rows.append((name, done, seconds, env_seconds, error))
        print(f"{name}: {done} vehicle-steps in {seconds:.1f} s", flush=True)
    base = next((done / seconds for name, done, seconds, _, _ in rows if name == "sb3-protocol"), None)
    scored = " random-6 formation error | success at 0.5 / 0.25 / 0.1 |" if args.score else ""
    print(f"\n| route | vehicle-steps | seconds | vehicle-steps/s | vs sb3-protocol | env share |{scored}")
    print("| --- | ---: | ---: | ---: | ---: | ---: |" + (" ---: | --- |" if args.score else ""))
    for name, done, seconds, env_seconds, error in rows:
        rate = done / seconds
        ratio = f"{rate / base:.2f}x" if base else "-"
        line = f"| {name} | {done:,} | {seconds:.1f} | {rate:,.0f} | {ratio} | {env_seconds / seconds:.0%} |"
        if error is not None:
            line += f" {error[0]:.3f} | {' / '.join(f'{v:.2f}' for v in error[1].values())} |"
        print(line)


def score(policy, episodes: int = 20) -> tuple:
    """Formation error and success rates of ``policy`` on random-6 (the protocol's scoring)."""
    from dubins_env.baselines.evaluation import evaluate
    from dubins_env.baselines.suites import SUITES

    result = evaluate(policy, episodes=episodes, seed=10_000, feasibility_features=True, **COMMON, **SUITES["random-6"])
    return result["formation_error"], result["success_rates"]


if __name__ == "__main__":
    main()
