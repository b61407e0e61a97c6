"""Imitation of the oracle on torch: behaviour cloning into an SB3 PPO policy (the ``rl`` extra).

    from dubins_env.integrations.imitation import clone_dataset
    policy, history = clone_dataset("out/demos", "dubins_env/random-6-oracle-v0", seed=0)
    evaluate(policy, episodes=20, **policy.env_kwargs)

The cloned network is the actor of an SB3 ``PPO`` model (``policy.model``), so that PPO
fine-tunes it without a conversion and :func:`~dubins_env.integrations.sb3.save_policy`
keeps it in the file format ``dubins-env evaluate --policy FILE.zip`` reads.

Why not the ``imitation`` library: its release 1.0.1 pins ``gymnasium~=0.29`` and
``stable-baselines3~=2.2.1``, below this project's floors; the loop below is the few lines
behaviour cloning needs.

**The loss.** The oracle's commands are bang-bang: most are saturated at +-1 (full turn),
the rest are the turns between. A plain squared error pulls the mean towards the
saturated label from both sides and blurs the switches; :func:`saturated_loss` charges a
saturated label only when the output falls short of it (any output beyond the bound acts
as the bound, since the env clips commands to [-1, 1]).
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .sb3 import ObservationNorm, SB3Policy, vehicle_vec_env

SATURATED = 0.999  # |label| at or above this is a full turn: only falling short of it costs
NET_ARCH = (256, 256)  # the actor's and the critic's hidden layers
LOG_STD_INIT = -2.0  # PPO's exploration around the cloned mean starts narrow (std 0.14)


def saturated_loss(pred: Any, target: Any, bound: float = SATURATED) -> Any:
    """Mean squared error in which a label at or beyond ``+-bound`` costs only the shortfall
    of ``pred`` from it (torch tensors of one shape)."""
    import torch

    high, low = target >= bound, target <= -bound
    diff = torch.where(high, torch.clamp(pred - target, max=0.0), pred - target)
    diff = torch.where(low, torch.clamp(pred - target, min=0.0), diff)
    return (diff * diff).mean()


def make_ppo(
    env_kwargs: Dict[str, Any], num_envs: int = 16, seed: int = 0, gamma: float = 0.995, **ppo_kwargs: Any
) -> Tuple[Any, Any]:
    """An SB3 ``PPO`` on ``FormationVectorEnv(num_envs, **env_kwargs)`` (one entry per vehicle),
    with the actor and critic of :data:`NET_ARCH` and a narrow initial exploration; returns
    ``(model, vec_env)``. Observations are normalised by the policy (its ``ObservationNorm``), not
    by a wrapper, so cloning and fine-tuning see the same numbers."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from ..envs.formation_vector import FormationVectorEnv

    envs = FormationVectorEnv(num_envs=num_envs, **env_kwargs)
    venv = VecMonitor(vehicle_vec_env(envs))
    policy_kwargs = dict(
        net_arch=dict(pi=list(NET_ARCH), vf=list(NET_ARCH)), activation_fn=torch.nn.Tanh, log_std_init=LOG_STD_INIT
    )
    model = PPO("MlpPolicy", venv, seed=seed, gamma=gamma, policy_kwargs=policy_kwargs, verbose=0, **ppo_kwargs)
    return model, venv


def actor_mean(model: Any, obs: Any) -> Any:
    """The deterministic action (before clipping) of an SB3 actor-critic for a batch of
    (normalised) observations, as a differentiable tensor."""
    policy = model.policy
    features = policy.extract_features(obs, policy.pi_features_extractor)
    latent_pi = policy.mlp_extractor.forward_actor(features)
    return policy.action_net(latent_pi)


def clone(
    model: Any,
    observations: np.ndarray,
    actions: np.ndarray,
    norm: ObservationNorm,
    epochs: int = 30,
    batch_size: int = 1024,
    lr: float = 1e-3,
    seed: int = 0,
    validation: float = 0.05,
) -> List[Dict[str, float]]:
    """Fit ``model``'s actor to ``(observations, actions)`` by :func:`saturated_loss` (Adam,
    ``lr`` decayed linearly to 0); ``norm`` normalises the observations. A share
    ``validation`` of the pairs is held out. Returns per epoch ``epoch``, ``train_loss``,
    ``validation_loss``."""
    import torch

    rng = np.random.default_rng(seed)
    torch.manual_seed(seed)
    x = torch.as_tensor(norm.normalize_obs(observations), dtype=torch.float32)
    y = torch.as_tensor(np.asarray(actions, dtype=np.float32).reshape(len(x), -1))
    order = rng.permutation(len(x))
    held = order[: int(validation * len(x))]
    train = order[len(held) :]
    params = list(model.policy.mlp_extractor.policy_net.parameters()) + list(model.policy.action_net.parameters())
    optimizer = torch.optim.Adam(params, lr=lr)
    steps = epochs * -(-len(train) // batch_size)
    schedule = torch.optim.lr_scheduler.LambdaLR(optimizer, lambda k: 1.0 - k / steps)
    history = []
    model.policy.set_training_mode(True)
    for epoch in range(epochs):
        total = 0.0
        for start in range(0, len(train), batch_size):
            batch = train[start : start + batch_size]
            loss = saturated_loss(actor_mean(model, x[batch]), y[batch])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            schedule.step()
            total += float(loss.detach()) * len(batch)
        rng.shuffle(train)
        with torch.no_grad():
            val = float(saturated_loss(actor_mean(model, x[held]), y[held])) if len(held) else float("nan")
        history.append({"epoch": epoch + 1, "train_loss": total / len(train), "validation_loss": val})
    model.policy.set_training_mode(False)
    return history


def dataset_pairs(dataset: Any) -> Tuple[np.ndarray, np.ndarray]:
    """Every (observation, action) pair of a Minari dataset: each episode's observations but the last."""
    obs, act = [], []
    for episode in dataset.iterate_episodes():
        obs.append(episode.observations[:-1])
        act.append(episode.actions)
    return np.concatenate(obs), np.concatenate(act)


def clone_dataset(
    out_dir: str,
    dataset_id: str,
    seed: int = 0,
    epochs: int = 30,
    env_overrides: Optional[Dict[str, Any]] = None,
    **clone_kwargs: Any,
) -> Tuple[SB3Policy, List[Dict[str, float]]]:
    """Behaviour cloning on the Minari dataset ``dataset_id`` under ``out_dir`` (written by
    :mod:`dubins_env.baselines.demonstrations`); the policy observes with the dataset's env
    arguments (``env_overrides`` changes the training env, not what is observed). Returns the
    :class:`~dubins_env.integrations.sb3.SB3Policy` (its ``env_kwargs`` set) and the history."""
    from ..baselines.demonstrations import env_kwargs_of, load_minari

    dataset = load_minari(out_dir, dataset_id)
    env_kwargs = env_kwargs_of(dataset)
    observations, actions = dataset_pairs(dataset)
    norm = ObservationNorm(observations.mean(axis=0), observations.var(axis=0))
    model, _ = make_ppo({**env_kwargs, **(env_overrides or {})}, seed=seed)
    history = clone(model, observations, actions, norm, epochs=epochs, seed=seed, **clone_kwargs)
    policy = SB3Policy(model, name="bc", normalizer=norm)
    policy.env_kwargs = env_kwargs
    return policy, history


def observation_kwargs(env_kwargs: Dict[str, Any], keys: Sequence[str]) -> Dict[str, Any]:
    """The entries of ``env_kwargs`` named in ``keys``."""
    return {k: env_kwargs[k] for k in keys if k in env_kwargs}


def visited_states(
    policy: Any, teacher: Any, env_kwargs: Dict[str, Any], episodes: int, seed: int
) -> Tuple[np.ndarray, np.ndarray, List[Dict[str, Any]]]:
    """Fly ``episodes`` episodes of ``formation_v0.parallel_env(**env_kwargs)`` with ``policy``
    (episode ``k`` reset with seed ``seed + k``) and label every vehicle's observation with
    ``teacher``'s command at that state (:class:`~dubins_env.baselines.teacher.OracleTeacher`).
    Returns the observations, the labels and each episode's final info."""
    from .. import formation_v0

    env = formation_v0.parallel_env(**env_kwargs)
    obs_rows, labels, finals = [], [], []
    for k in range(episodes):
        observations, _ = env.reset(seed=seed + k)
        policy.reset(env)
        teacher.reset(env)
        info: Dict[str, Any] = {}
        while env.agents:
            wanted = teacher.commands(env)
            for agent in env.agents:
                obs_rows.append(observations[agent])
                labels.append(wanted[env.possible_agents.index(agent)])
            observations, _, _, _, infos = env.step(policy.act(env, observations))
            info = next(iter(infos.values()))
        finals.append(info)
    env.close()
    return np.asarray(obs_rows, dtype=np.float32), np.asarray(labels, dtype=np.float32)[:, None], finals


def dagger(
    policy: SB3Policy,
    observations: np.ndarray,
    actions: np.ndarray,
    env_kwargs: Dict[str, Any],
    rounds: int = 4,
    episodes: int = 32,
    epochs: int = 10,
    seed: int = 0,
    teacher: Any = None,
    on_round: Any = None,
) -> List[Dict[str, Any]]:
    """DAgger from a cloned ``policy`` (an :class:`SB3Policy` of :func:`make_ppo`'s model with an
    :class:`ObservationNorm`) and the pairs it was cloned on: each round flies ``episodes``
    episodes with the policy, has the teacher (default ``OracleTeacher()``) label every state
    visited, adds them to the pairs and trains the policy ``epochs`` more epochs on all of them.
    Round ``k``'s episodes are reset with seeds ``seed + 1000 k + j``. ``on_round(k, policy,
    row)`` is called after each round. Returns per round ``round``, ``labels`` (the teacher's,
    that round), ``pairs`` (in all), the visited episodes' ``success_at_0.25`` and the loss."""
    from ..baselines.evaluation import graded_success
    from ..baselines.teacher import OracleTeacher

    teacher = teacher if teacher is not None else OracleTeacher()
    obs, act = np.asarray(observations, dtype=np.float32), np.asarray(actions, dtype=np.float32).reshape(-1, 1)
    radii = None
    history = []
    for k in range(1, rounds + 1):
        new_obs, new_act, finals = visited_states(policy, teacher, env_kwargs, episodes, seed + 1000 * k)
        if radii is None:
            from .. import formation_v0

            probe = formation_v0.parallel_env(**env_kwargs)
            radii = probe.config.radii
            probe.close()
        obs, act = np.concatenate([obs, new_obs]), np.concatenate([act, new_act])
        fit = clone(policy.model, obs, act, policy.normalizer, epochs=epochs, seed=seed + k)
        row = {
            "round": k,
            "labels": len(new_obs),
            "pairs": len(obs),
            "visited_success_at_0.25": float(np.mean([graded_success(f, radii)["0.25"] for f in finals])),
            "train_loss": fit[-1]["train_loss"],
            "validation_loss": fit[-1]["validation_loss"],
        }
        history.append(row)
        if on_round is not None:
            on_round(k, policy, row)
    return history


def normalized_vec_env(venv: Any, norm: ObservationNorm) -> Any:
    """``venv`` (an SB3 VecEnv) with its observations normalised by the fixed ``norm``, the
    terminal observations in ``infos`` too, so that PPO trains on what the policy acts on."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class FixedNorm(VecEnvWrapper):
        def reset(self):
            return norm.normalize_obs(self.venv.reset())

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            for info in infos:
                if "terminal_observation" in info:
                    info["terminal_observation"] = norm.normalize_obs(info["terminal_observation"])
            return norm.normalize_obs(obs), rewards, dones, infos

    return FixedNorm(venv)


def fine_tune(
    policy: SB3Policy,
    env_kwargs: Dict[str, Any],
    timesteps: int,
    seed: int = 0,
    num_envs: int = 16,
    critic_warmup: int = 5,
    callback: Any = None,
    name: str = "bc+ppo",
    **ppo_kwargs: Any,
) -> SB3Policy:
    """PPO from a cloned ``policy`` (of :func:`make_ppo`, or any SB3 ``MlpPolicy`` model with an
    :class:`ObservationNorm`, such as a PPO run's policy file) on ``FormationVectorEnv(num_envs,
    **env_kwargs)`` for ``timesteps`` vehicle-steps. The cloned critic has learnt nothing, so
    the first ``critic_warmup`` rollouts train the critic alone (the actor frozen), lest
    its first advantages undo the cloning. ``ppo_kwargs`` override PPO's settings (the
    defaults: ``n_steps=256``, ``batch_size=1024``, learning rate 1e-4, ``clip_range`` 0.1,
    discount 0.995, which is also the shaping discount unless ``env_kwargs`` sets one).
    Returns a new :class:`SB3Policy` called ``name`` on the trained model."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList
    from stable_baselines3.common.vec_env import VecMonitor

    from ..envs.formation_vector import FormationVectorEnv

    norm = policy.normalizer
    settings: Dict[str, Any] = dict(n_steps=256, batch_size=1024, learning_rate=1e-4, clip_range=0.1, gamma=0.995)
    settings.update(ppo_kwargs)
    # the shaping keeps the optimal policy only at the learner's own discount
    envs = FormationVectorEnv(num_envs=num_envs, **{"shaping_gamma": settings["gamma"], **env_kwargs})
    venv = normalized_vec_env(VecMonitor(vehicle_vec_env(envs)), norm)
    # the architecture of the policy given (make_ppo's, or any SB3 MlpPolicy's)
    architecture = dict(getattr(policy.model, "policy_kwargs", None) or {})
    model = PPO("MlpPolicy", venv, seed=seed, verbose=0, policy_kwargs=architecture, **settings)
    model.policy.load_state_dict(policy.model.policy.state_dict())
    actor = list(model.policy.mlp_extractor.policy_net.parameters()) + list(model.policy.action_net.parameters())
    actor.append(model.policy.log_std)

    class Warmup(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.rollouts = 0

        def _on_rollout_end(self) -> None:
            frozen = self.rollouts < critic_warmup
            for p in actor:
                p.requires_grad_(not frozen)
            self.rollouts += 1

        def _on_step(self) -> bool:
            return True

    callbacks = [Warmup()] + ([callback] if callback is not None else [])
    model.learn(total_timesteps=timesteps, callback=CallbackList(callbacks))
    for p in actor:
        p.requires_grad_(True)
    tuned = SB3Policy(model, name=name, normalizer=norm)
    tuned.env_kwargs = dict(getattr(policy, "env_kwargs", {}) or env_kwargs)
    return tuned
