"""Glue for Stable-Baselines3 (the ``rl`` extra); the core package never imports it.

- :class:`SB3Policy` turns a trained SB3 model into a :mod:`dubins_env.baselines.policies` policy, so
  that :func:`dubins_env.baselines.evaluation.evaluate` scores it like the baselines.
- :func:`vehicle_vec_env` presents a :class:`~dubins_env.envs.formation_vector.FormationVectorEnv` to SB3
  as a ``VecEnv`` with one entry per vehicle (``num_envs * n_agents``), for parameter-shared
  training on the batched core.
"""

from __future__ import annotations

from typing import Any, Dict, List, Sequence

import numpy as np

from ..baselines.policies import Policy


class SB3Policy(Policy):
    """Act with an SB3 model (shared by every vehicle), deterministically by default.

    ``normalizer``: the ``VecNormalize`` the model was trained behind, if any; observations
    are normalised with its running statistics (which acting does not update).
    """

    name = "sb3"

    def __init__(self, model: Any, deterministic: bool = True, name: str = "sb3", normalizer: Any = None):
        self.model, self.deterministic, self.name = model, deterministic, name
        self.normalizer = normalizer

    def act(self, env: Any, observations: Dict[str, np.ndarray]) -> Dict[str, Any]:
        agents = list(observations)
        obs = np.stack([observations[a] for a in agents])
        if self.normalizer is not None:
            obs = self.normalizer.normalize_obs(obs)
        actions, _ = self.model.predict(obs, deterministic=self.deterministic)
        return {a: actions[k] for k, a in enumerate(agents)}


def vehicle_vec_env(vector_env: Any) -> Any:
    """A FormationVectorEnv as an SB3 ``VecEnv`` with one entry per vehicle (SB3 imported here)."""
    from stable_baselines3.common.vec_env import VecEnv

    class VehicleVecEnv(VecEnv):
        """Vehicle ``k`` of env ``e`` is SB3 env ``e * N + k``; rewards are per vehicle; the
        vehicles of an env finish together and are reset in the same step (SB3's convention),
        the terminal observation going into ``infos``."""

        def __init__(self, envs):
            self.envs = envs
            self.n = envs.config.n_agents
            super().__init__(envs.num_envs * self.n, envs.config.observation_space(), envs.config.action_space())
            self._actions = None
            self._seed = None

        def reset(self):
            obs, _ = self.envs.reset(seed=self._seed)
            self._seed = None
            return obs.reshape(self.num_envs, -1)

        def seed(self, seed=None):
            self._seed = seed
            return [seed]

        def step_async(self, actions):
            self._actions = np.asarray(actions).reshape(self.envs.num_envs, self.n)

        def step_wait(self):
            obs, _, term, trunc, info = self.envs.step(self._actions)
            flat = obs.reshape(self.num_envs, -1)
            done = np.repeat(term | trunc, self.n)
            truncated = np.repeat(trunc & ~term, self.n)
            rewards = info["agent_rewards"].reshape(-1).astype(np.float32)
            infos: List[dict] = [{} for _ in range(self.num_envs)]
            if done.any():
                for k in np.flatnonzero(done):
                    infos[k] = {"terminal_observation": flat[k].copy(), "TimeLimit.truncated": bool(truncated[k])}
                flat = self.envs.reset_finished().reshape(self.num_envs, -1)
            return flat, rewards, done, infos

        def close(self):
            pass

        def get_attr(self, attr_name, indices=None):
            return [getattr(self.envs, attr_name)] * len(self._indices(indices))

        def set_attr(self, attr_name, value, indices=None):
            setattr(self.envs, attr_name, value)

        def env_method(self, method_name, *args, indices=None, **kwargs):
            return [getattr(self.envs, method_name)(*args, **kwargs)] * len(self._indices(indices))

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * len(self._indices(indices))

        def _indices(self, indices):
            if indices is None:
                return range(self.num_envs)
            return [indices] if isinstance(indices, int) else indices

    return VehicleVecEnv(vector_env)


def learning_curve_callback() -> Any:
    """An SB3 callback that records ``(timesteps, episode return)`` of every finished episode
    (needs a ``Monitor``/``VecMonitor`` underneath); the rows are in ``callback.rows``."""
    from stable_baselines3.common.callbacks import BaseCallback

    class LearningCurve(BaseCallback):
        def __init__(self):
            super().__init__()
            self.rows: List[tuple] = []

        def _on_step(self) -> bool:
            for info in self.locals.get("infos", []):
                if "episode" in info:
                    self.rows.append((int(self.num_timesteps), float(info["episode"]["r"])))
            return True

    return LearningCurve()


def save_curve(rows: Sequence[tuple], csv_path: str, png_path: str, title: str) -> None:
    """Write the learning curve as CSV (timesteps, episode_return) and as a PNG."""
    with open(csv_path, "w") as fh:
        fh.write("timesteps,episode_return\n")
        for t, r in rows:
            fh.write(f"{t},{r}\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    if rows:
        t, r = np.array(rows).T
        ax.plot(t, r, ".", alpha=0.3, ms=3, label="episode return")
        w = max(1, len(r) // 20)
        if len(r) >= w:
            ax.plot(t[w - 1 :], np.convolve(r, np.ones(w) / w, mode="valid"), "-", label=f"mean of {w}")
        ax.legend(fontsize=8)
    ax.set_xlabel("timesteps")
    ax.set_ylabel("episode return")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
