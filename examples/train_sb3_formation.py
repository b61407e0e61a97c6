"""Parameter-shared PPO (Stable-Baselines3) on the formation task.

    pip install torch==2.13.0 && pip install ".[rl]"     # torch first: the CPU build
    python examples/train_sb3_formation.py --backend supersuit --timesteps 200000 --seed 0
    python examples/train_sb3_formation.py --backend vector --num-envs 64 --timesteps 1000000 --seed 0

``--backend supersuit``: ``formation_v0.parallel_env`` through SuperSuit's
``pettingzoo_env_to_vec_env_v1`` and ``concat_vec_envs_v1`` (every vehicle is one SB3 env
sharing the policy; :func:`dubins_env.integrations.sb3.supersuit_vec_env` adds the ``seed``
that SuperSuit's ``ConcatVecEnv`` lacks and ``PPO(seed=...)`` calls, and makes its
``uint8`` dones ``bool`` for ``VecNormalize``). ``--backend vector``: the batched ``FormationVectorEnv`` seen vehicle
by vehicle (:func:`dubins_env.integrations.sb3.vehicle_vec_env`). Observations are normalised by SB3's
``VecNormalize``, as in ``benchmarks/rl_benchmark.py``. Saves the model, the normaliser's
statistics and the learning curve (CSV and PNG) in ``--out-dir`` (default ``out/sb3_formation``,
under the folder it runs in), with a line per rollout on stderr, then scores the policy
with the evaluation code of ``dubins-env evaluate``.
"""

import argparse
import json
import os
import sys

from dubins_env import formation_v0
from dubins_env.baselines.evaluation import evaluate, json_ready
from dubins_env.checks import count_option, positive_float_option, positive_int_option
from dubins_env.envs.formation_vector import FormationVectorEnv
from dubins_env.integrations.sb3 import (
    SB3Policy,
    learning_curve_callback,
    save_curve,
    supersuit_vec_env,
    vehicle_vec_env,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--backend", choices=("supersuit", "vector"), default="supersuit")
    parser.add_argument("--timesteps", type=positive_int_option, default=200_000)
    parser.add_argument("--seed", type=count_option, default=0)
    parser.add_argument("--n-agents", type=positive_int_option, default=6)
    parser.add_argument("--num-envs", type=positive_int_option, default=8, help="copies of the env (both backends)")
    parser.add_argument("--reward", choices=("sparse", "shaped"), default="shaped")
    parser.add_argument("--feasibility-features", action="store_true")
    parser.add_argument("--dt", type=positive_float_option, default=0.1)
    parser.add_argument("--episodes", type=positive_int_option, default=10, help="evaluation episodes")
    parser.add_argument("--out-dir", default="out/sb3_formation")
    args = parser.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    torch.set_num_threads(1)
    os.makedirs(args.out_dir, exist_ok=True)
    formation = "triangle" if args.n_agents == 6 else "line"
    kw = dict(
        n_agents=args.n_agents,
        formation=formation,
        dt=args.dt,
        reward=args.reward,
        feasibility_features=args.feasibility_features,
    )
    if args.backend == "supersuit":  # with SuperSuit's missing seed() and uint8 dones mended
        venv = supersuit_vec_env(formation_v0.parallel_env(**kw), args.num_envs)
    else:
        venv = vehicle_vec_env(FormationVectorEnv(num_envs=args.num_envs, **kw))
    venv = VecNormalize(VecMonitor(venv), norm_obs=True, norm_reward=False)  # the RL benchmark's setting
    n_steps = max(16, min(256, args.timesteps // max(1, venv.num_envs)))
    model = PPO("MlpPolicy", venv, seed=args.seed, verbose=0, n_steps=n_steps, batch_size=256)
    curve = learning_curve_callback(progress=sys.stderr, total=args.timesteps)  # a line per rollout
    model.learn(total_timesteps=args.timesteps, callback=curve)
    model.save(os.path.join(args.out_dir, f"model_{args.backend}"))
    venv.save(os.path.join(args.out_dir, f"vecnormalize_{args.backend}.pkl"))
    save_curve(
        curve.rows,
        os.path.join(args.out_dir, f"learning_curve_{args.backend}.csv"),
        os.path.join(args.out_dir, f"learning_curve_{args.backend}.png"),
        f"parameter-shared PPO, {args.backend}, {args.reward} reward",
    )
    result = evaluate(
        SB3Policy(model, name=f"ppo-{args.backend}", normalizer=venv),
        episodes=args.episodes,
        seed=1000 + args.seed,
        scenario="random",
        **kw,
    )
    result.pop("per_episode")
    print(json.dumps(json_ready(result)))


if __name__ == "__main__":
    main()
