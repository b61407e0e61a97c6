"""Fingerprints of what the envs return: for speed-ups that must not change a result.

    python benchmarks/fingerprint_env.py [--baseline DIR]

Steps 11 ``FormationVectorEnv`` configurations (64 envs, 400 steps, a masked reset, seeded
actions) and 12 ``formation_v0.parallel_env`` ones (up to 1000 vehicles) and hashes every
observation, reward, termination, truncation, info and ``state()`` they return. Prints one
SHA-256 per configuration; ``--baseline DIR`` computes them again in another checkout (``git
worktree add DIR <commit>``) and names the configurations whose hashes differ (none: the
change is exact to the bit on these runs).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys

import numpy as np
from gymnasium.vector import AutoresetMode

from dubins_env import formation_v0
from dubins_env.envs.formation_vector import FormationVectorEnv

BOX = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
SHAPED = dict(reward="shaped", feasibility_features=True, n_neighbours=2, dt=0.1, max_cycles=300)
TERMINATE = dict(
    on_collision="terminate",
    collision_penalty=1.0,
    start_region=(-2, 2, -2, 2),
    min_separation=0.3,
    collision_radius=0.4,
)
OBSTACLES = dict(obstacles=[BOX], start_region=(-4, 4, -4, 4), min_separation=0.5, collision_penalty=0.5)
TWELVE = dict(
    n_agents=12, n_neighbours=5, speed=[1.0 + 0.1 * i for i in range(12)], radius=[0.5 + 0.1 * i for i in range(12)]
)
SLACK = dict(n_neighbours=0, arrival_slack=0.5)
VECTOR = {
    "default": {},
    "shaped_feat": SHAPED,
    "discrete": dict(action_type="discrete", n_neighbours=1),
    "terminate": TERMINATE,
    "obstacles": OBSTACLES,
    "paperA": dict(scenario="paper-A", dt=0.2),
    "twelve": TWELVE,
    "k0": SLACK,
    "same_step": dict(autoreset_mode=AutoresetMode.SAME_STEP, n_neighbours=4, max_cycles=50),
    "joint_line": dict(observation_layout="joint", formation="line", n_agents=8, arrival_time=12.0),
    "optimal": dict(assignment="optimal", n_agents=5),
}
PARALLEL = {
    "default": {},
    "shaped_feat": SHAPED,
    "discrete": dict(action_type="discrete"),
    "terminate": TERMINATE,
    "obstacles": OBSTACLES,
    "paperB": dict(scenario="paper-B", dt=0.3),
    "twelve": TWELVE,
    "k0": SLACK,
    "line300": dict(n_agents=300, formation="line", start_region=(-60, 60, -60, 60)),
    "line1000": dict(n_agents=1000, formation="line", start_region=(-100, 100, -100, 100), n_neighbours=4),
    "crowd250": dict(n_agents=250, start_region=(-3, 3, -3, 3), min_separation=0.0, n_neighbours=2),
    "k6": dict(n_agents=20, n_neighbours=6),
}
LARGE = ("line300", "line1000", "crowd250")  # 40 steps each, the others 300


def absorb(h, x) -> None:
    """Feed ``x`` (dicts by sorted key, sequences, arrays with dtype and shape, scalars) into ``h``."""
    if isinstance(x, dict):
        for key in sorted(x):
            h.update(str(key).encode())
            absorb(h, x[key])
    elif isinstance(x, (list, tuple)):
        for value in x:
            absorb(h, value)
    elif isinstance(x, np.ndarray) and x.dtype == object:
        for value in x.ravel():
            absorb(h, value)
    elif isinstance(x, np.ndarray):
        h.update(f"{x.dtype}{x.shape}".encode())
        h.update(np.ascontiguousarray(x).tobytes())
    else:
        h.update(repr(x).encode())


def vector(kw: dict, steps: int = 400, num_envs: int = 64) -> str:
    kw = dict(kw)
    h = hashlib.sha256()
    env = FormationVectorEnv(num_envs, kw.pop("n_agents", 6), **kw)
    absorb(h, env.reset(seed=3))
    rng = np.random.default_rng(1)
    continuous = env.action_space.dtype == np.float32
    for t in range(steps):
        actions = rng.uniform(-1, 1, env.action_space.shape) if continuous and t % 7 == 0 else env.action_space.sample()
        absorb(h, env.step(actions))
        absorb(h, env.state())
        if t == 150:
            mask = np.zeros(num_envs, dtype=bool)
            mask[::3] = True
            absorb(h, env.reset(options={"reset_mask": mask}))
    return h.hexdigest()


def parallel(kw: dict, steps: int) -> str:
    h = hashlib.sha256()
    env = formation_v0.parallel_env(**kw)
    absorb(h, env.reset(seed=5))
    rng = np.random.default_rng(2)
    for _ in range(steps):
        if not env.agents:
            absorb(h, env.reset())
            continue
        space = env.action_space(env.agents[0])
        if hasattr(space, "n"):
            actions = {a: int(rng.integers(0, space.n)) for a in env.agents}
        else:
            actions = {a: rng.uniform(-1, 1, space.shape).astype(np.float32) for a in env.agents}
        absorb(h, env.step(actions))
        absorb(h, env.state())
    return h.hexdigest()


def fingerprints() -> dict:
    out = {}
    for name, kw in VECTOR.items():
        out["vector:" + name] = vector(kw)
    for name, kw in PARALLEL.items():
        out["parallel:" + name] = parallel(kw, 40 if name in LARGE else 300)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="another checkout whose fingerprints to compare")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    mine = fingerprints()
    if args.json:
        print(json.dumps(mine))
        return
    for name, digest in mine.items():
        print(f"{name:<24}{digest}")
    if args.baseline:
        tree = os.path.abspath(args.baseline)
        done = subprocess.run(
            [sys.executable, os.path.abspath(__file__), "--json"],
            capture_output=True,
            text=True,
            env=dict(os.environ, PYTHONPATH=tree),
            cwd=tree,
            check=True,
        )
        theirs = json.loads(done.stdout)
        differ = [name for name in mine if theirs.get(name) != mine[name]]
        print(
            f"against {args.baseline}: " + (f"differ: {', '.join(differ)}" if differ else f"all {len(mine)} the same")
        )


if __name__ == "__main__":
    main()
