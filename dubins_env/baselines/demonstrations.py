"""Demonstrations: rollouts of a policy (the oracle by default) as a Minari dataset.

    from dubins_env.baselines.demonstrations import record, write_minari, load_minari
    episodes = record("oracle", episodes=100, seed=0, **suite_kwargs("random-6"), arrival_time="separated")
    write_minari(episodes, "out/demos", "dubins_env/random-6-oracle-v0")
    dataset = load_minari("out/demos", "dubins_env/random-6-oracle-v0")   # a minari.MinariDataset

or ``dubins-env demonstrations --scenario random-6 --episodes 100 --out out/demos``.

Every vehicle of a fleet episode is one Minari episode, as a single-agent offline-RL or
imitation library expects: its observations (``T + 1`` of them, the reset's first), its
actions, rewards, terminations and truncations (``T`` each), and the env's info dicts
(``T + 1``). A Minari episode's ``seed`` is the reset seed of its fleet episode and its
``options`` hold ``vehicle`` (the vehicle's index); the env arguments are in the dataset's
``description`` as JSON (:func:`env_kwargs_of`), so :func:`replay` can fly a fleet episode's
actions again. The ``offline`` extra installs Minari (and h5py, its storage).
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np

from .. import checks, formation_v0
from .evaluation import _progress
from .policies import Policy, make_policy

DESCRIPTION_PREFIX = "dubins_env demonstrations; env kwargs: "


def record(
    policy: Union[str, Policy, Any] = "oracle",
    episodes: int = 10,
    seed: int = 0,
    progress: Union[bool, Callable[[int, int], None]] = False,
    **env_kwargs: Any,
) -> List[Dict[str, Any]]:
    """Fly ``episodes`` episodes of ``formation_v0.parallel_env(**env_kwargs)`` with ``policy``
    (episode ``k`` reset with seed ``seed + k``); returns one dict per vehicle and episode:
    ``seed``, ``vehicle``, ``observations`` (T + 1, obs), ``actions`` (T, act), ``rewards``,
    ``terminations``, ``truncations`` (T,), ``infos`` (a dict of arrays over the T + 1 steps)."""
    episodes = checks.count(episodes, "episodes", 1, allowed="a positive integer")
    seed = checks.count(seed, "seed", 0, allowed="an integer >= 0 (episode k is reset with seed + k)")
    if isinstance(policy, str):
        policy = make_policy(policy, seed=seed)
    elif not callable(getattr(policy, "act", None)):
        raise ValueError("policy must be a baseline name or an object with act(env, observations)")
    report = progress if callable(progress) else (lambda d, t: _progress(d, t, sys.stderr)) if progress else None
    env = formation_v0.parallel_env(**env_kwargs)
    out: List[Dict[str, Any]] = []
    for k in range(episodes):
        observations, infos = env.reset(seed=seed + k)
        if hasattr(policy, "reset"):
            policy.reset(env)
        agents = list(env.possible_agents)
        steps: Dict[str, Dict[str, list]] = {
            a: {"obs": [observations[a]], "act": [], "rew": [], "term": [], "trunc": [], "info": [infos[a]]}
            for a in agents
        }
        while env.agents:
            live = list(env.agents)
            actions = policy.act(env, observations)
            observations, rewards, terms, truncs, infos = env.step(actions)
            for a in live:
                s = steps[a]
                s["obs"].append(observations[a])
                s["act"].append(np.asarray(actions[a]))
                s["rew"].append(float(rewards[a]))
                s["term"].append(bool(terms[a]))
                s["trunc"].append(bool(truncs[a]))
                s["info"].append(infos[a])
        for i, a in enumerate(agents):
            s = steps[a]
            out.append(
                {
                    "seed": seed + k,
                    "vehicle": i,
                    "observations": np.asarray(s["obs"], dtype=np.float32),
                    "actions": np.asarray(s["act"], dtype=env.action_space(a).dtype),
                    "rewards": np.asarray(s["rew"], dtype=np.float64),
                    "terminations": np.asarray(s["term"], dtype=bool),
                    "truncations": np.asarray(s["trunc"], dtype=bool),
                    "infos": {key: np.asarray([info[key] for info in s["info"]]) for key in s["info"][0]},
                }
            )
        if report:
            report(k + 1, episodes)
    env.close()
    return out


def _minari():
    try:
        import minari
    except ImportError as exc:  # one line that says what to install
        raise ImportError("demonstrations need the offline extra: pip install '.[offline]' (minari, h5py)") from exc
    return minari


def write_minari(
    episodes: List[Dict[str, Any]],
    out_dir: str,
    dataset_id: str,
    env_kwargs: Optional[Dict[str, Any]] = None,
    algorithm_name: str = "oracle",
) -> Any:
    """Write ``episodes`` (from :func:`record`) as the Minari dataset ``dataset_id`` under
    ``out_dir`` (its ``MINARI_DATASETS_PATH``); returns the ``minari.MinariDataset``.
    ``env_kwargs`` (the arguments the episodes were flown with) go into the description."""
    minari = _minari()
    from minari.data_collector import EpisodeBuffer

    if not episodes:
        raise ValueError("episodes is empty: record at least one episode")
    kwargs = dict(env_kwargs or {})
    env = formation_v0.parallel_env(**kwargs)
    agent = env.possible_agents[0]
    obs_space, act_space = env.observation_space(agent), env.action_space(agent)
    env.close()
    buffers = [
        EpisodeBuffer(
            id=k,
            seed=int(ep["seed"]),
            options={"vehicle": int(ep["vehicle"])},
            observations=ep["observations"],
            actions=ep["actions"],
            rewards=list(ep["rewards"]),
            terminations=list(ep["terminations"]),
            truncations=list(ep["truncations"]),
            infos=ep["infos"],
        )
        for k, ep in enumerate(episodes)
    ]
    with _datasets_path(out_dir), warnings.catch_warnings():
        # Minari asks for an author, an e-mail, a code link and a Gymnasium env; a fleet's vehicle has none
        warnings.filterwarnings("ignore", category=UserWarning, module="minari")
        return minari.create_dataset_from_buffers(
            dataset_id=dataset_id,
            buffer=buffers,
            observation_space=obs_space,
            action_space=act_space,
            algorithm_name=algorithm_name,
            description=DESCRIPTION_PREFIX + json.dumps(kwargs, sort_keys=True),
            data_format="hdf5",
        )


def load_minari(out_dir: str, dataset_id: str) -> Any:
    """The Minari dataset ``dataset_id`` written under ``out_dir``."""
    minari = _minari()
    with _datasets_path(out_dir):
        return minari.load_dataset(dataset_id)


def env_kwargs_of(dataset: Any) -> Dict[str, Any]:
    """The env arguments a dataset written by :func:`write_minari` was flown with."""
    text = dataset.storage.metadata.get("description") or ""
    if not text.startswith(DESCRIPTION_PREFIX):
        raise ValueError(f"{dataset.spec.dataset_id} was not written by dubins_env.baselines.demonstrations")
    return json.loads(text[len(DESCRIPTION_PREFIX) :])


def replay(env_kwargs: Dict[str, Any], seed: int, actions: Dict[int, np.ndarray]) -> Dict[int, np.ndarray]:
    """Fly the recorded ``actions`` (vehicle index -> (T, act) array) of the fleet episode
    reset with ``seed``; returns every vehicle's observations (T + 1, obs), to compare with
    the recorded ones."""
    env = formation_v0.parallel_env(**env_kwargs)
    observations, _ = env.reset(seed=seed)
    agents = list(env.possible_agents)
    if sorted(actions) != list(range(len(agents))):
        raise ValueError(f"actions must hold every vehicle 0..{len(agents) - 1}; got {sorted(actions)}")
    seen = {i: [observations[a]] for i, a in enumerate(agents)}
    t = 0
    while env.agents:
        observations, *_ = env.step({a: actions[agents.index(a)][t] for a in env.agents})
        for a in observations:
            seen[agents.index(a)].append(observations[a])
        t += 1
    env.close()
    return {i: np.asarray(o, dtype=np.float32) for i, o in seen.items()}


class _datasets_path:
    """Point Minari at ``out_dir`` for the duration of a call (it reads the variable then)."""

    def __init__(self, out_dir: str) -> None:
        self.out_dir = os.path.abspath(out_dir)

    def __enter__(self) -> None:
        self.before = os.environ.get("MINARI_DATASETS_PATH")
        os.makedirs(self.out_dir, exist_ok=True)
        os.environ["MINARI_DATASETS_PATH"] = self.out_dir

    def __exit__(self, *exc: Any) -> None:
        if self.before is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = self.before
