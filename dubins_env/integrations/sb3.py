"""Glue for Stable-Baselines3 (the ``rl`` extra); the core package never imports it.

- :class:`SB3Policy` turns a trained SB3 model into a :mod:`dubins_env.baselines.policies` policy, so
  that :func:`dubins_env.baselines.evaluation.evaluate` scores it like the baselines.
- :func:`save_policy` and :func:`load_policy` keep a trained model, its observation
  normalisation and the env arguments it observes in one SB3 ``.zip``
  (``dubins-env evaluate --policy FILE.zip`` scores it);
- :func:`vehicle_vec_env` presents a :class:`~dubins_env.envs.formation_vector.FormationVectorEnv` to SB3
  as a ``VecEnv`` with one entry per vehicle (``num_envs * n_agents``), for parameter-shared
  training on the batched core.
"""

from __future__ import annotations

import json
import os
import time
from typing import Any, Dict, List, Optional, Sequence, TextIO

import numpy as np

from .. import checks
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
        self.env_kwargs: Dict[str, Any] = {}  # the env arguments it observes with (set by load_policy)
        self.about: Dict[str, Any] = {}

    def act(self, env: Any, observations: Dict[str, np.ndarray]) -> Dict[str, Any]:
        agents = list(observations)
        obs = np.stack([observations[a] for a in agents])
        if self.normalizer is not None:
            obs = self.normalizer.normalize_obs(obs)
        actions, _ = self.model.predict(obs, deterministic=self.deterministic)
        return {a: actions[k] for k, a in enumerate(agents)}


# the env arguments that set what a vehicle observes and does: a policy file keeps them, and is scored with them
OBSERVATION_KWARGS = ("n_neighbours", "feasibility_features", "neighbour_intent", "action_type", "dt")


class ObservationNorm:
    """``clip((obs - mean) / sqrt(var + epsilon), -clip, clip)``, as SB3's ``VecNormalize``
    normalises (fixed statistics: acting does not update them)."""

    def __init__(self, mean: Any, var: Any, clip: float = 10.0, epsilon: float = 1e-8) -> None:
        self.mean, self.var = np.asarray(mean, dtype=np.float64), np.asarray(var, dtype=np.float64)
        self.clip, self.epsilon = float(clip), float(epsilon)

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        out = (np.asarray(obs, dtype=np.float64) - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(out, -self.clip, self.clip).astype(np.float32)

    @classmethod
    def of(cls, normalizer: Any) -> Optional["ObservationNorm"]:
        """The statistics of a ``VecNormalize`` (or an ObservationNorm, or None)."""
        if normalizer is None or isinstance(normalizer, ObservationNorm):
            return normalizer
        rms = normalizer.obs_rms
        return cls(rms.mean, rms.var, normalizer.clip_obs, normalizer.epsilon)

    def to_dict(self) -> Dict[str, Any]:
        return {"mean": self.mean.tolist(), "var": self.var.tolist(), "clip": self.clip, "epsilon": self.epsilon}


def save_policy(
    path: str, model: Any, normalizer: Any, env_kwargs: Dict[str, Any], about: Optional[Dict[str, Any]] = None
) -> str:
    """Save ``model`` (an SB3 model) with its observation normalisation (a ``VecNormalize``,
    an :class:`ObservationNorm` or None), the env arguments it was trained on and ``about``
    (free JSON: the command that made it, its seed) as one ``.zip``, without the optimizer's
    state; returns the path."""
    norm = ObservationNorm.of(normalizer)
    meta = {
        "format": 1,
        "env_kwargs": json.loads(json.dumps(env_kwargs)),
        "normalization": None if norm is None else norm.to_dict(),
        "about": json.loads(json.dumps(about or {})),
    }
    model.dubins_env = meta
    path = path if path.endswith(".zip") else path + ".zip"
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    # a policy file is for acting: the optimizer's moments (twice the weights) are left out, and
    # training from the file starts a fresh optimizer
    trained = model.policy.optimizer
    model.policy.optimizer = type(trained)(model.policy.parameters(), **trained.defaults)
    try:
        model.save(path, include=["dubins_env"], exclude=list(RUNTIME_STATE))
    finally:
        model.policy.optimizer = trained
        del model.dubins_env
    return path


# what SB3 pickles of a model's training run (numpy arrays and deques): left out of a policy file
RUNTIME_STATE = ("_last_obs", "_last_episode_starts", "_last_original_obs", "ep_info_buffer", "ep_success_buffer")


def _record(path: str) -> Dict[str, Any]:
    """The ``dubins_env`` record of a policy file, read as JSON from the zip (before SB3 loads it)."""
    import zipfile

    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, ValueError) as exc:
        raise ValueError(f"{path} is not a policy saved by dubins_env.integrations.sb3.save_policy: {exc}") from None
    meta = data.get("dubins_env")
    if not isinstance(meta, dict) or meta.get("format") != 1:
        raise ValueError(f"{path} is an SB3 model without the dubins_env record of save_policy")
    return meta


def _unpickled(env_kwargs: Dict[str, Any]) -> Dict[str, Any]:
    """What SB3 would unpickle from a policy file, made here instead: pickles of numpy 2 arrays
    do not load under numpy 1 (and a schedule class of one SB3 release is not in another).
    The spaces come from the env arguments the file records; acting needs no schedule."""
    from ..task.config import TaskConfig

    config = TaskConfig.from_kwargs("a policy file's env_kwargs", **env_kwargs)

    def constant(_: float) -> float:
        return 0.0

    return {
        "observation_space": config.observation_space(),
        "action_space": config.action_space(),
        "lr_schedule": constant,
        "clip_range": constant,
        **{key: None for key in RUNTIME_STATE},
    }


def observed_with(policy: Any) -> Dict[str, Any]:
    """The env arguments a loaded policy file observes with (:data:`OBSERVATION_KWARGS` of
    its ``env_kwargs``): what an env must be made with for it to act."""
    return {k: policy.env_kwargs[k] for k in OBSERVATION_KWARGS if k in policy.env_kwargs}


def load_policy(path: str, deterministic: bool = True) -> "SB3Policy":
    """The policy saved by :func:`save_policy` at ``path``; its ``env_kwargs`` and ``about``
    are attributes. Needs the ``rl`` extra (SB3 and torch)."""
    if not os.path.isfile(path):
        raise ValueError(f"no policy file at {path!r}")
    try:
        from stable_baselines3 import PPO
    except ImportError as exc:
        raise ImportError("a policy file needs the rl extra: pip install '.[rl]'") from exc
    meta = _record(path)
    try:
        model = PPO.load(path, device="cpu", custom_objects=_unpickled(meta["env_kwargs"]))
    except Exception as exc:  # not SB3's, or not loadable here
        raise ValueError(f"{path} is not a policy saved by dubins_env.integrations.sb3.save_policy: {exc}") from None
    norm = meta["normalization"]
    policy = SB3Policy(
        model,
        deterministic=deterministic,
        name=meta["about"].get("name", os.path.splitext(os.path.basename(path))[0]),
        normalizer=None if norm is None else ObservationNorm(**norm),
    )
    policy.env_kwargs, policy.about = meta["env_kwargs"], meta["about"]
    return policy


def policy_named(name: str, seed: int = 0) -> tuple:
    """``(policy, observe)``: a baseline (``"oracle"``, ``"shortest"``, ``"random"``; ``seed``
    for the random one) and no env arguments, or the policy file ``name`` (``.zip``,
    :func:`load_policy`) and the env arguments it observes with (:func:`observed_with`)."""
    if not name.endswith(".zip"):
        from ..baselines.policies import make_policy

        return make_policy(name, seed=seed), {}
    policy = load_policy(name)
    return policy, observed_with(policy)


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


def supersuit_vec_env(parallel_env: Any, num_envs: int = 1) -> Any:
    """A PettingZoo parallel env through SuperSuit (``pettingzoo_env_to_vec_env_v1`` then
    ``concat_vec_envs_v1``) as an SB3 ``VecEnv``, one entry per vehicle of ``num_envs`` copies,
    with two of SuperSuit's gaps closed:

    - its ``ConcatVecEnv`` (3.9 to 3.11) has no ``seed``, which ``PPO(seed=...)`` calls: it
      gets one that seeds through ``reset(seed=...)``;
    - its ``dones`` are ``uint8``, which SB3's ``VecNormalize`` uses as an index
      (``returns[dones] = 0``): with one vehicle that raises ``IndexError``, with more it
      clears the wrong returns. They are made ``bool``.
    """
    import supersuit as ss
    from stable_baselines3.common.vec_env import VecEnvWrapper

    num_envs = checks.count(num_envs, "num_envs", 1, allowed="a positive integer")
    venv = ss.concat_vec_envs_v1(
        ss.pettingzoo_env_to_vec_env_v1(parallel_env), num_envs, num_cpus=0, base_class="stable_baselines3"
    )
    concat = venv.venv
    if not hasattr(concat, "seed"):
        concat.seed = lambda seed=None: concat.reset(seed=seed)

    class BoolDones(VecEnvWrapper):
        def reset(self):
            return self.venv.reset()

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            return obs, rewards, np.asarray(dones, dtype=bool), infos

    return BoolDones(venv)


def learning_curve_callback(progress: Optional[TextIO] = None, total: Optional[int] = None) -> Any:
    """An SB3 callback that records ``(timesteps, episode return)`` of every finished episode
    (needs a ``Monitor``/``VecMonitor`` underneath); the rows are in ``callback.rows``.

    With ``progress`` (a text stream, e.g. ``sys.stderr``) it writes one line per rollout:
    the steps done (of ``total``), the mean return of the last 100 episodes and the seconds
    since training began."""
    from stable_baselines3.common.callbacks import BaseCallback

    class LearningCurve(BaseCallback):
        def __init__(self):
            super().__init__()
            self.rows: List[tuple] = []
            self._started = time.monotonic()

        def _on_training_start(self) -> None:
            self._started = time.monotonic()

        def _on_step(self) -> bool:
            for info in self.locals.get("infos", []):
                if "episode" in info:
                    self.rows.append((int(self.num_timesteps), float(info["episode"]["r"])))
            return True

        def _on_rollout_end(self) -> None:
            if progress is None:
                return
            done = f"{self.num_timesteps:,}" + (f" / {total:,}" if total else "")
            last = [r for _, r in self.rows[-100:]]
            mean = f"mean return {np.mean(last):.3f} ({len(last)} episodes)" if last else "no episode ended yet"
            print(f"steps {done}: {mean}, {time.monotonic() - self._started:.0f} s", file=progress, flush=True)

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
