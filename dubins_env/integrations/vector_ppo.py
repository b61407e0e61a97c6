"""PPO on the batched core: SB3's PPO update without SB3's per-step and per-minibatch overhead
(the ``rl`` extra).

    from dubins_env.integrations.vector_ppo import train
    from dubins_env.integrations.sb3 import save_policy
    env_kwargs = dict(n_agents=6, scenario="random", reward="shaped", feasibility_features=True, dt=0.1)
    policy = train(env_kwargs, total_steps=2_000_000, seed=0)
    save_policy("out/ppo.zip", policy.model, policy.normalizer, env_kwargs)

Why: the benchmark protocol trains SB3's ``PPO`` through ``VecNormalize`` and
:func:`~dubins_env.integrations.sb3.vehicle_vec_env`, and its learner, not the env, limits it
(``benchmarks/train_speed.py``: the env takes under a quarter of the time). This module runs
the same algorithm on :class:`~dubins_env.envs.formation_vector.FormationVectorEnv` directly:

- the network is an SB3 ``ActorCriticPolicy`` built by ``PPO("MlpPolicy", ...)`` (the same
  layers and initialisation for a seed), so the result is an SB3 model that
  :func:`~dubins_env.integrations.sb3.save_policy` writes and ``dubins-env evaluate --policy``
  scores;
- the update is SB3's: GAE(``gae_lambda``), advantages normalised per minibatch, the clipped
  surrogate, the value loss ``vf_coef * mse``, gradients clipped to ``max_grad_norm``, Adam
  (SB3's: learning rate 3e-4, eps 1e-5), ``n_epochs`` passes over the rollout in shuffled
  minibatches of ``batch_size``; a time limit bootstraps ``gamma * V(last observation)`` into
  the last reward, as SB3 does;
- observations are normalised as ``VecNormalize(norm_obs=True, norm_reward=False)`` does
  (running mean and variance over every vehicle's observations, clip 10, epsilon 1e-8);
- what it does not do: SB3's logging, callbacks and rollout-buffer copies; the Gaussian's log
  density is computed in closed form instead of through ``torch.distributions``.

It is not bit-identical to SB3 (the random streams differ); ``benchmarks/train_speed.py
--score`` compares what both learn from the same vehicle-steps.
"""

from __future__ import annotations

import copy
import math
import time
from typing import Any, Callable, Dict, List, Optional, TextIO

import numpy as np

from .. import checks
from .sb3 import ObservationNorm, SB3Policy, vehicle_vec_env

LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)
GAMMA = 0.995  # the benchmark protocol's discount
# The settings that learn as much as the protocol's PPO from the same vehicle-steps, in far less
# time (benchmarks/train_speed.py --seeds 0 1 2 --score): 64 envs of 64 steps (the protocol's
# 24,576 vehicle-steps a rollout with 6 vehicles, a quarter of its env calls), 4 epochs instead of
# 10, at a learning rate of 1e-3 instead of 3e-4
RECOMMENDED: Dict[str, Any] = dict(num_envs=64, n_steps=64, batch_size=1024, n_epochs=4, learning_rate=1e-3)


class RunningNorm(ObservationNorm):
    """``VecNormalize``'s observation statistics: a running mean and variance over batches
    (Chan's parallel update, started from a count of 1e-4 as SB3's ``RunningMeanStd``)."""

    def __init__(self, size: int, clip: float = 10.0, epsilon: float = 1e-8) -> None:
        super().__init__(np.zeros(size), np.ones(size), clip, epsilon)
        self.count = 1e-4

    def update(self, batch: np.ndarray) -> None:
        batch = np.asarray(batch, dtype=np.float64)
        mean, var, n = batch.mean(axis=0), batch.var(axis=0), batch.shape[0]
        delta, total = mean - self.mean, self.count + n
        m2 = self.var * self.count + var * n + delta * delta * self.count * n / total
        self.mean, self.var, self.count = self.mean + delta * n / total, m2 / total, total

    def frozen(self) -> ObservationNorm:
        """A copy of today's statistics that further updates do not change."""
        return ObservationNorm(self.mean.copy(), self.var.copy(), self.clip, self.epsilon)


def train(
    env_kwargs: Dict[str, Any],
    total_steps: int,
    *,
    num_envs: int = 16,
    n_steps: int = 256,
    batch_size: int = 1024,
    n_epochs: int = 10,
    learning_rate: float = 3e-4,
    gamma: float = 0.995,
    gae_lambda: float = 0.95,
    clip_range: float = 0.2,
    vf_coef: float = 0.5,
    ent_coef: float = 0.0,
    max_grad_norm: float = 0.5,
    seed: int = 0,
    start: Optional[SB3Policy] = None,
    collision_penalty: Optional[Callable[[float], float]] = None,
    proximity_penalty: float = 0.0,
    proximity_radius: float = 1.0,
    safety_filter: Optional[Any] = None,
    intervention_penalty: float = 0.0,
    on_rollout: Optional[Callable[[int, SB3Policy, List[float]], None]] = None,
    progress: Optional[TextIO] = None,
) -> SB3Policy:
    """Train a parameter-shared PPO policy on ``FormationVectorEnv(num_envs, **env_kwargs)``
    for at least ``total_steps`` vehicle-steps (whole rollouts of ``num_envs * n_agents *
    n_steps``); returns an :class:`~dubins_env.integrations.sb3.SB3Policy` whose ``model`` is
    an SB3 ``PPO`` and whose ``normalizer`` holds the final observation statistics.

    The defaults are the benchmark protocol's (``benchmarks/rl_benchmark.py``: 16 envs,
    ``n_steps=256``, ``batch_size=1024``, 10 epochs, ``gamma=0.995``, the rest SB3's).
    ``on_rollout(vehicle_steps, policy, returns)`` is called after every update with the
    returns of the vehicle episodes that ended in that rollout (for learning curves; the
    policy acts with the observation statistics of that moment); ``progress`` (a text stream) gets one
    line per rollout: steps done, the mean return of the last 100 vehicle episodes, seconds.
    Deterministic per ``seed`` on the CPU.

    ``start``: a policy to train on (an SB3 PPO policy, e.g. from
    :func:`~dubins_env.integrations.sb3.load_policy`) instead of a new network: a copy of it
    is trained, ``start`` is left as it was; the copy keeps its observation statistics as
    they are (a file holds no count to continue them from).
    ``collision_penalty``: a schedule, the contact penalty as a function of the share of
    ``total_steps`` done (0 to 1), set before each rollout (instead of a fixed
    ``env_kwargs["collision_penalty"]``), e.g. ``lambda done: 2.0 * done``.
    ``proximity_penalty``: a cost for coming near another vehicle, before a contact, that
    only training sees (the env's rewards and every score are unchanged): each step takes
    ``proximity_penalty * dt * sum_j clip((proximity_radius - d_j) / (proximity_radius - 2
    collision_radius), 0, 1)`` off a vehicle's reward, over the neighbours it observes
    (``d_j``: the distance between centres, distance units): nothing from
    ``proximity_radius`` out, ``proximity_penalty`` a time unit at contact distance and
    nearer. It needs neighbours in the observations (``n_neighbours`` >= 1) and
    ``proximity_radius`` beyond the contact distance ``2 collision_radius``.
    ``safety_filter``: a :class:`~dubins_env.baselines.safety.SafetyFilter` put inside the
    env: the policy's turn commands are flown through it (PPO learns the policy's own
    actions, the filter being part of the env's dynamics), and every command it overrides
    costs ``intervention_penalty``, so that the policy learns to fly where the filter need
    not act (each env's vehicles are taken by their spare length, the most first, when the
    observations hold the feasibility features: :func:`~dubins_env.baselines.safety.slack_order`);
    the progress line gives the share it overrode.
    """
    import gymnasium
    import torch
    from stable_baselines3 import PPO

    from ..baselines.safety import slack_order
    from ..envs.formation_vector import FormationVectorEnv

    total_steps = checks.count(total_steps, "total_steps", 1, allowed="a positive integer")
    for name, value in (("num_envs", num_envs), ("n_steps", n_steps), ("batch_size", batch_size)):
        checks.count(value, name, 1, allowed="a positive integer")
    checks.count(n_epochs, "n_epochs", 1, allowed="a positive integer")
    for name, number in (
        ("learning_rate", learning_rate),
        ("clip_range", clip_range),
        ("max_grad_norm", max_grad_norm),
    ):
        checks.positive(number, name)
    for name, number in (("vf_coef", vf_coef), ("ent_coef", ent_coef)):
        checks.positive(number, name, allow_zero=True)
    for name, number in (("gamma", gamma), ("gae_lambda", gae_lambda)):
        if not 0.0 <= checks.real(number, name) <= 1.0:
            raise ValueError(f"{name} must be in [0, 1]; got {number!r}")
    proximity_penalty = checks.positive(proximity_penalty, "proximity_penalty", allow_zero=True)
    proximity_radius = checks.positive(proximity_radius, "proximity_radius")
    intervention_penalty = checks.positive(intervention_penalty, "intervention_penalty", allow_zero=True)
    if safety_filter is not None and not callable(getattr(safety_filter, "filter", None)):
        raise ValueError(f"safety_filter must be a SafetyFilter (or None); got {safety_filter!r}")
    if intervention_penalty and safety_filter is None:
        raise ValueError("intervention_penalty charges the safety filter's overrides: give a safety_filter")
    if collision_penalty is not None:
        # the env counts each vehicle's contacts only when made with a penalty: make it with one
        env_kwargs = dict(env_kwargs, collision_penalty=1.0)
    envs = FormationVectorEnv(num_envs=num_envs, **env_kwargs)
    if not isinstance(envs.config.action_space(), gymnasium.spaces.Box):
        raise ValueError(
            f"vector_ppo trains continuous turn commands: action_type={envs.config.action_type!r} is not "
            "allowed; allowed: action_type='continuous'"
        )
    n_agents = envs.config.n_agents
    vehicles = num_envs * n_agents
    if batch_size > n_steps * vehicles:
        raise ValueError(
            f"batch_size={batch_size} is larger than a rollout ({n_steps} steps x {vehicles} vehicles); "
            f"allowed: at most {n_steps * vehicles}"
        )
    obs_size = int(np.prod(envs.config.observation_space().shape or (1,)))
    nearness = _nearness(envs.config, proximity_radius) if proximity_penalty else None
    if start is None:
        model = PPO(
            "MlpPolicy",
            vehicle_vec_env(envs),
            learning_rate=learning_rate,
            gamma=gamma,
            seed=seed,
            device="cpu",
            verbose=0,
        )
        norm = RunningNorm(obs_size)
    else:
        from stable_baselines3.common.utils import set_random_seed

        model, norm = copy.deepcopy(start.model), start.normalizer  # start itself stays as given
        wanted, given = envs.config.observation_space().shape, model.observation_space.shape
        if wanted != given or norm is None:
            raise ValueError(
                f"start observes {given} numbers{'' if norm is not None else ' without observation statistics'};"
                f" the env of env_kwargs gives {wanted}: allowed: a policy file trained on the same observations"
            )
        set_random_seed(seed)
    policy = model.policy
    params = list(policy.parameters())
    # SB3's Adam (the same learning rate and eps), fused: one kernel for every parameter
    policy.optimizer = optimizer = torch.optim.Adam(params, lr=learning_rate, eps=1e-5, fused=True)
    generator = torch.Generator().manual_seed(seed)
    space = envs.config.action_space()
    assert isinstance(space, gymnasium.spaces.Box)
    act_size = int(space.shape[0])
    low, high = torch.as_tensor(space.low), torch.as_tensor(space.high)
    learns_statistics = isinstance(norm, RunningNorm)
    acting = SB3Policy(model, normalizer=norm)

    def forward(obs: Any) -> tuple:
        mean = policy.action_net(policy.mlp_extractor.forward_actor(obs))
        value = policy.value_net(policy.mlp_extractor.forward_critic(obs)).flatten()
        return mean, value

    def log_density(actions: Any, mean: Any) -> Any:
        log_std = policy.log_std
        z = (actions - mean) * torch.exp(-log_std)
        return (-0.5 * z * z - log_std - LOG_SQRT_2PI).sum(dim=-1)

    def observe(raw: np.ndarray) -> Any:
        flat = raw.reshape(vehicles, obs_size)
        if learns_statistics:
            norm.update(flat)
        return torch.as_tensor(norm.normalize_obs(flat))

    buf_obs = torch.zeros(n_steps, vehicles, obs_size)
    buf_act = torch.zeros(n_steps, vehicles, act_size)
    buf_logp = torch.zeros(n_steps, vehicles)
    buf_val = torch.zeros(n_steps, vehicles)
    buf_rew = torch.zeros(n_steps, vehicles)
    buf_start = torch.zeros(n_steps, vehicles)
    seen, _ = envs.reset(seed=seed)  # the raw observations the policy acts on
    obs = observe(seen)
    starts = torch.ones(vehicles)
    returns_now = np.zeros(vehicles)
    finished: List[float] = []  # the returns of the vehicle episodes that ended
    done_steps, reported, started = 0, 0, time.monotonic()
    overrides = 0  # commands the safety filter changed
    while done_steps < total_steps:
        if collision_penalty is not None:
            share = done_steps / total_steps
            envs.config.collision_penalty = checks.positive(
                collision_penalty(share), f"collision_penalty({share:g})", allow_zero=True
            )
        policy.set_training_mode(False)
        with torch.no_grad():
            for step in range(n_steps):
                mean, value = forward(obs)
                noise = torch.randn(mean.shape, generator=generator)
                actions = mean + noise * torch.exp(policy.log_std)
                buf_obs[step], buf_act[step], buf_val[step], buf_start[step] = obs, actions, value, starts
                buf_logp[step] = log_density(actions, mean)
                clipped = torch.clamp(actions, low, high).numpy()
                commands = clipped.reshape(num_envs, n_agents, act_size).squeeze(-1)
                if safety_filter is not None:
                    fleet = envs.task.fleet
                    turns_first = slack_order(seen, envs.config)
                    commands, overridden = safety_filter.filter(
                        envs.poses, fleet.speeds, fleet.radii, commands, turns_first
                    )
                    overrides += int(overridden.sum())
                raw, _, term, trunc, info = envs.step(commands)
                rewards = info["agent_rewards"].reshape(vehicles).astype(np.float32)
                if intervention_penalty:
                    rewards -= intervention_penalty * overridden.reshape(vehicles)
                if nearness is not None:
                    rewards -= (proximity_penalty * envs.config.dt) * nearness(raw).reshape(vehicles)
                done = np.repeat(term | trunc, n_agents)
                returns_now += rewards
                if done.any():
                    timeout = np.repeat(trunc & ~term, n_agents)
                    last = raw.reshape(vehicles, obs_size)[timeout]  # a copy: the reset overwrites raw's rows
                    seen = envs.reset_finished()
                    obs = observe(seen)
                    if timeout.any():
                        # the last observation, normalised with the statistics after this step (as SB3)
                        _, last_value = forward(torch.as_tensor(norm.normalize_obs(last)))
                        rewards[timeout] += gamma * last_value.numpy()
                    finished.extend(returns_now[done].tolist())
                    returns_now[done] = 0.0
                else:
                    seen = raw
                    obs = observe(raw)
                buf_rew[step] = torch.as_tensor(rewards)
                starts = torch.as_tensor(done, dtype=torch.float32)
            _, last_values = forward(obs)
        advantages = _gae(buf_rew, buf_val, buf_start, last_values, starts, gamma, gae_lambda)
        returns = (advantages + buf_val).reshape(-1)
        flat_obs, flat_act = buf_obs.reshape(-1, obs_size), buf_act.reshape(-1, act_size)
        flat_logp, flat_adv = buf_logp.reshape(-1), advantages.reshape(-1)
        size = flat_obs.shape[0]
        policy.set_training_mode(True)
        for _ in range(n_epochs):
            order = torch.randperm(size, generator=generator)
            for begin in range(0, size, batch_size):
                idx = order[begin : begin + batch_size]
                mean, value = forward(flat_obs[idx])
                adv = flat_adv[idx]
                if len(idx) > 1:
                    adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                ratio = torch.exp(log_density(flat_act[idx], mean) - flat_logp[idx])
                surrogate = torch.min(adv * ratio, adv * torch.clamp(ratio, 1 - clip_range, 1 + clip_range))
                loss = -surrogate.mean() + vf_coef * torch.mean((returns[idx] - value) ** 2)
                if ent_coef:
                    loss = loss - ent_coef * (policy.log_std + 0.5 + LOG_SQRT_2PI).sum()
                optimizer.zero_grad()
                loss.backward()
                torch.nn.utils.clip_grad_norm_(params, max_grad_norm)
                optimizer.step()
        done_steps += n_steps * vehicles
        model.num_timesteps = done_steps
        if on_rollout is not None:
            on_rollout(done_steps, acting, finished[reported:])
        reported = len(finished)
        if progress is not None:
            recent = finished[-100:]
            mean_return = (
                f"mean return {np.mean(recent):.3f} ({len(recent)} episodes)" if recent else "no episode ended yet"
            )
            filtered = f", the filter overrode {overrides / done_steps:.2%}" if safety_filter is not None else ""
            print(
                f"steps {done_steps:,} / {total_steps:,}: {mean_return}{filtered}, {time.monotonic() - started:.0f} s",
                file=progress,
                flush=True,
            )
    policy.set_training_mode(False)
    frozen = norm.frozen() if isinstance(norm, RunningNorm) else norm
    return SB3Policy(model, normalizer=frozen, name="vector-ppo")


def _nearness(config: Any, radius: float) -> Callable[[np.ndarray], np.ndarray]:
    """``nearness(raw)`` (E, N): for each vehicle, the sum over the neighbours it observes of
    ``clip((radius - d) / (radius - contact), 0, 1)``, from its raw observations (E, N, D)."""
    k, contact = config.k, 2.0 * config.collision_radius
    if k < 1:
        raise ValueError(
            f"proximity_penalty needs neighbours in the observations: n_neighbours={config.n_neighbours} with "
            f"n_agents={config.n_agents} observes none; allowed: n_neighbours >= 1 and n_agents >= 2"
        )
    if radius <= contact:
        raise ValueError(
            f"proximity_radius must be beyond the contact distance 2 * collision_radius = {contact:g}; got {radius!r}"
        )
    at = config.layout.neighbours

    def nearness(raw: np.ndarray) -> np.ndarray:
        near = raw[..., at].reshape(raw.shape[0], raw.shape[1], k, 4)
        distance = np.hypot(near[..., 0], near[..., 1])
        return np.clip((radius - distance) / (radius - contact), 0.0, 1.0).sum(axis=-1)

    return nearness


def _gae(rewards: Any, values: Any, starts: Any, last_values: Any, last_starts: Any, gamma: float, lam: float) -> Any:
    """Generalised advantage estimates over a rollout (steps x vehicles), as SB3's
    ``RolloutBuffer.compute_returns_and_advantage``: ``starts[t]`` marks an observation that
    began an episode, so nothing flows back across it."""
    import torch

    advantages = torch.zeros_like(rewards)
    last_gae = torch.zeros_like(last_values)
    for t in reversed(range(rewards.shape[0])):
        if t == rewards.shape[0] - 1:
            not_done, next_values = 1.0 - last_starts, last_values
        else:
            not_done, next_values = 1.0 - starts[t + 1], values[t + 1]
        delta = rewards[t] + gamma * next_values * not_done - values[t]
        last_gae = delta + gamma * lam * not_done * last_gae
        advantages[t] = last_gae
    return advantages
