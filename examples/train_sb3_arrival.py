"""PPO (Stable-Baselines3) on ``dubins_env/Arrival-v0``: one vehicle, one goal, one arrival time.

    pip install torch==2.13.0 && pip install ".[rl]"     # torch first: the CPU build
    python examples/train_sb3_arrival.py --timesteps 200000 --seed 0 [--reward shaped] [--feasibility-features]

Observations are normalised by SB3's ``VecNormalize``. Saves the model, the normaliser's
statistics and the learning curve (CSV and PNG) in ``--out-dir``, then scores the trained
policy with the evaluation code of ``dubins-env evaluate`` on a one-vehicle formation task
(random start in ``(-5, 5)^2``, slot at the origin, arrival time ``(1 + slack)`` times the
shortest).
"""

import argparse
import json
import os
import sys

import gymnasium as gym
import numpy as np

import dubins_env  # noqa: F401  (registers the ids)
from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.checks import count_option, nonnegative_float_option, positive_float_option, positive_int_option
from dubins_env.integrations.sb3 import SB3Policy, learning_curve_callback, save_curve


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timesteps", type=positive_int_option, default=200_000)
    parser.add_argument("--seed", type=count_option, default=0)
    parser.add_argument("--reward", choices=("sparse", "shaped"), default="shaped")
    parser.add_argument("--feasibility-features", action="store_true")
    parser.add_argument("--dt", type=positive_float_option, default=0.1)
    parser.add_argument("--episodes", type=positive_int_option, default=20, help="evaluation episodes")
    parser.add_argument("--slack", type=nonnegative_float_option, default=0.3, help="evaluation: arrival_slack")
    parser.add_argument("--out-dir", default="out/sb3_arrival")
    args = parser.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    os.makedirs(args.out_dir, exist_ok=True)
    kw = dict(dt=args.dt, reward=args.reward, feasibility_features=args.feasibility_features)
    env = VecNormalize(
        DummyVecEnv([lambda: Monitor(gym.make("dubins_env/Arrival-v0", **kw))]), norm_obs=True, norm_reward=False
    )  # observations normalised, as in benchmarks/rl_benchmark.py
    model = PPO("MlpPolicy", env, seed=args.seed, verbose=0, n_steps=min(1024, max(64, args.timesteps)), batch_size=64)
    curve = learning_curve_callback(progress=sys.stderr, total=args.timesteps)  # a line per rollout
    model.learn(total_timesteps=args.timesteps, callback=curve)
    model.save(os.path.join(args.out_dir, "model"))
    env.save(os.path.join(args.out_dir, "vecnormalize.pkl"))
    save_curve(
        curve.rows,
        os.path.join(args.out_dir, "learning_curve.csv"),
        os.path.join(args.out_dir, "learning_curve.png"),
        f"PPO on Arrival-v0 ({args.reward} reward)",
    )

    result = evaluate(
        SB3Policy(model, name="ppo", normalizer=env),
        episodes=args.episodes,
        seed=1000 + args.seed,
        n_agents=1,
        formation=np.zeros((1, 3)),
        scenario="random",
        dt=args.dt,
        arrival_slack=args.slack,
        feasibility_features=args.feasibility_features,
        reward=args.reward,
    )
    result.pop("per_episode")
    print(json.dumps(json_ready(result)))


if __name__ == "__main__":
    main()
