"""Tianshou 2.x runs the envs across whole episodes with no NaN in its buffers.

1. PPO (tianshou.algorithm.PPO + OnPolicyTrainer) on ``dubins_env/Arrival-v0``.
2. ``tianshou.env.PettingZooEnv(formation_v0.env(...))`` (AEC) collected with a
   ``MultiAgentPolicy`` of random policies, continuous and discrete actions.

Both check that no NaN (or None) enters Tianshou's replay buffer: the collectors are built
with ``raise_on_nan_in_buffer=True`` and the buffers are also inspected directly. Skipped,
with the reason, when the ``clients`` extra is not installed.
"""

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import numpy as np
import pytest

REASON = "the clients extra is not installed: pip install '.[clients]' (after torch, see the README)"
torch = pytest.importorskip("torch", reason=REASON)
import gymnasium as gym  # noqa: E402

# Tianshou's few numba functions (buffer indices, returns) run as the Python they are written
# in: compiling them took 15 of this file's 17 seconds, for buffers of a few hundred steps.
# Only Tianshou's are affected (numba decides when a function is decorated), and the same
# Tianshou code runs on the same arrays.
numba = pytest.importorskip("numba", reason=REASON)
_jit_was_disabled, numba.config.DISABLE_JIT = numba.config.DISABLE_JIT, True
try:
    pytest.importorskip("tianshou", reason=REASON)
    from tianshou.algorithm import PPO, MARLRandomDiscreteMaskedOffPolicyAlgorithm  # noqa: E402
    from tianshou.algorithm.algorithm_base import Policy  # noqa: E402
    from tianshou.algorithm.modelfree.reinforce import ProbabilisticActorPolicy  # noqa: E402
    from tianshou.algorithm.multiagent.marl import (  # noqa: E402
        MultiAgentOffPolicyAlgorithm,
        MultiAgentPolicy,
    )
    from tianshou.algorithm.optim import AdamOptimizerFactory  # noqa: E402
    from tianshou.data import Batch, Collector, CollectStats, VectorReplayBuffer  # noqa: E402
    from tianshou.env import DummyVectorEnv, PettingZooEnv  # noqa: E402
    from tianshou.trainer import OnPolicyTrainerParams  # noqa: E402
    from tianshou.utils.net.common import Net  # noqa: E402
    from tianshou.utils.net.continuous import ContinuousActorProbabilistic, ContinuousCritic  # noqa: E402
    from tianshou.utils.torch_utils import policy_within_training_step  # noqa: E402
    from torch.distributions import Independent, Normal  # noqa: E402
finally:
    numba.config.DISABLE_JIT = _jit_was_disabled

import dubins_env  # noqa: E402,F401  (registers the Gymnasium ids)
from dubins_env import formation_v0  # noqa: E402

SEED = 0


def _seed_everything(seed: int = SEED) -> None:
    np.random.seed(seed)
    torch.manual_seed(seed)


def _assert_buffer_clean(buffer) -> None:
    """No NaN/None anywhere in the stored transitions (obs, act, rew, obs_next, info, ...)."""
    assert len(buffer) > 0
    assert not buffer.hasnull(), buffer.isnull().apply_values_transform(np.sum)


# --------------------------------------------------------------------------- 1. PPO


def _dist(loc_scale):
    loc, scale = loc_scale
    return Independent(Normal(loc, scale), 1)


# Tianshou warns whenever actor.max_action == 1.0, even with unbounded=True (its own test_ppo
# setup); nothing to do with the env.
@pytest.mark.filterwarnings("ignore:action_scaling and action_bound_method are only intended")
def test_ppo_arrival_v0():
    _seed_everything()
    n_envs = 4
    make = lambda: gym.make("dubins_env/Arrival-v0", dt=0.2)  # noqa: E731
    env = make()
    assert env.observation_space.shape == (7,)
    assert env.action_space.shape == (1,)
    training_envs = DummyVectorEnv([make for _ in range(n_envs)])
    training_envs.seed(SEED)  # seeds env i with SEED + i (through reset(seed=...))

    obs_dim = env.observation_space.shape[0]
    actor = ContinuousActorProbabilistic(
        preprocess_net=Net(state_shape=obs_dim, hidden_sizes=[32, 32]),
        action_shape=env.action_space.shape,
        unbounded=True,
    )
    critic = ContinuousCritic(preprocess_net=Net(state_shape=obs_dim, hidden_sizes=[32, 32]))
    policy = ProbabilisticActorPolicy(
        actor=actor,
        dist_fn=_dist,
        action_space=env.action_space,
        observation_space=env.observation_space,
    )
    algorithm = PPO(policy=policy, critic=critic, optim=AdamOptimizerFactory(lr=3e-4), gamma=0.99)
    collector = Collector[CollectStats](
        algorithm,
        training_envs,
        VectorReplayBuffer(2000, n_envs),
        raise_on_nan_in_buffer=True,
    )

    # (a) the on-policy trainer, tiny budget: 1 epoch of 600 env steps in 3 collect+update steps.
    # The trainer itself raises MalformedBufferError("Encountered NaNs in buffer ...") after a
    # collect step whose buffer has NaNs; the buffer is cleared after every update.
    result = algorithm.run_training(
        OnPolicyTrainerParams(
            training_collector=collector,
            test_collector=None,
            max_epochs=1,
            epoch_num_steps=600,
            collection_step_num_env_steps=200,
            batch_size=64,
            update_step_num_repetitions=2,
            verbose=False,
            show_progress=False,
        )
    )
    assert result.train_step >= 600
    assert result.update_step == 3
    assert result.train_episode > 0  # Arrival-v0 episodes at dt=0.2 are ~40-90 steps

    # (b) one more collect + update by hand, to look at the buffer before it is cleared.
    with policy_within_training_step(algorithm.policy):
        stats = collector.collect(n_step=400)
        assert stats.n_collected_steps == 400
        assert stats.n_collected_episodes > 0
        buf = collector.buffer
        _assert_buffer_clean(buf)
        batch = buf[:]
        done = np.asarray(batch.done, dtype=bool)
        assert done.sum() == stats.n_collected_episodes  # the episode-end steps are in the buffer
        assert np.asarray(batch.terminated)[done].all()
        np.testing.assert_array_equal(np.asarray(batch.info.episode_end, dtype=bool), done)
        assert np.all(np.asarray(batch.info.time_to_go)[done] == 0.0)
        # arrays of a per-vehicle info (1 vehicle) are stacked to (n, 1)
        assert np.asarray(batch.info.arrival_times).shape == (len(buf), 1)
        assert np.isfinite(batch.obs).all() and np.isfinite(batch.obs_next).all()
        assert np.isfinite(batch.rew).all()
        assert np.all(np.asarray(batch.rew)[~done] == 0.0)  # sparse reward: only at the end
        training_stats = algorithm.update(buffer=buf, batch_size=64, repeat=1)
    assert training_stats.gradient_steps > 0
    assert np.isfinite(training_stats.loss.mean)
    assert np.isfinite(training_stats.vf_loss.mean)
    assert all(torch.isfinite(p).all() for p in algorithm.parameters())
    training_envs.close()


# ------------------------------------------------------- 2. PettingZoo formation_v0


class UniformRandomPolicy(Policy):
    """Uniform random actions in a Box (Tianshou ships a random policy for masked discrete
    actions only: MARLRandomDiscreteMaskedOffPolicyAlgorithm)."""

    def __init__(self, action_space, seed: int):
        super().__init__(action_space=action_space, action_scaling=False, action_bound_method=None)
        self._rng = np.random.default_rng(seed)

    def forward(self, batch, state=None, **kwargs):
        low, high = self.action_space.low, self.action_space.high
        act = self._rng.uniform(low, high, size=(len(batch.obs), *low.shape)).astype(np.float32)
        return Batch(act=act)


@pytest.mark.parametrize("action_type", ["continuous", "discrete"])
def test_pettingzoo_formation_v0_random_marl(action_type):
    _seed_everything()
    n_envs, n_episode = 2, 4
    make = lambda: PettingZooEnv(formation_v0.env(dt=0.5, action_type=action_type))  # noqa: E731
    env = make()
    agents = env.agents
    n_agents = len(agents)
    envs = DummyVectorEnv([make for _ in range(n_envs)])
    envs.seed(SEED)

    if action_type == "continuous":
        policy = MultiAgentPolicy(
            {a: UniformRandomPolicy(env.action_space, seed=SEED + i) for i, a in enumerate(agents)}
        )
    else:  # Tianshou's own random agents (need obs.mask, which PettingZooEnv adds for Discrete)
        policy = MultiAgentOffPolicyAlgorithm(
            algorithms=[MARLRandomDiscreteMaskedOffPolicyAlgorithm(env.action_space) for _ in agents],
            env=env,
        )
    collector = Collector[CollectStats](
        policy,
        envs,
        VectorReplayBuffer(20000, n_envs),
        raise_on_nan_in_buffer=True,
    )
    stats = collector.collect(n_episode=n_episode, reset_before_collect=True)

    assert stats.n_collected_episodes == n_episode
    lens = np.asarray(stats.lens)
    assert len(lens) == n_episode
    assert np.all(lens % n_agents == 0)  # parallel_to_aec: one AEC step per agent per env step
    assert stats.n_collected_steps == lens.sum()
    assert np.asarray(stats.returns).shape == (n_episode, n_agents)  # one return per agent
    assert np.isfinite(stats.returns).all()

    buf = collector.buffer
    _assert_buffer_clean(buf)
    assert len(buf) == stats.n_collected_steps
    batch = buf[:]
    done = np.asarray(batch.done, dtype=bool)
    assert done.sum() == n_episode
    assert np.asarray(batch.terminated)[done].all()
    np.testing.assert_array_equal(np.asarray(batch.info.episode_end, dtype=bool), done)
    assert set(np.asarray(batch.obs.agent_id)) == set(agents)
    assert np.isfinite(batch.obs.obs).all() and np.isfinite(batch.obs_next.obs).all()
    assert np.asarray(batch.rew).shape == (len(buf), n_agents)
    assert np.isfinite(batch.rew).all()
    # per-vehicle infos are stacked to (steps, n_agents)
    assert np.asarray(batch.info.arrival_times).shape == (len(buf), n_agents)
    assert np.asarray(batch.info.position_errors).shape == (len(buf), n_agents)
    act = np.asarray(batch.act)
    if action_type == "continuous":
        assert act.shape == (len(buf), 1) and np.all(np.abs(act) <= 1.0)
    else:
        assert set(np.unique(act)) <= {0, 1, 2}
    envs.close()


def test_collector_over_whole_formation_v0_episodes():
    """Formation-v0 (the centralized Gymnasium env): per-vehicle info arrays stack to (n, N)."""
    _seed_everything()
    make = lambda: gym.make("dubins_env/Formation-v0", dt=0.5)  # noqa: E731
    envs = DummyVectorEnv([make for _ in range(2)])
    envs.seed(SEED)
    policy = UniformRandomPolicy(make().action_space, seed=SEED)
    collector = Collector[CollectStats](policy, envs, VectorReplayBuffer(5000, 2), raise_on_nan_in_buffer=True)
    stats = collector.collect(n_episode=4, reset_before_collect=True)
    assert stats.n_collected_episodes == 4
    buf = collector.buffer
    _assert_buffer_clean(buf)
    batch = buf[:]
    done = np.asarray(batch.done, dtype=bool)
    np.testing.assert_array_equal(np.asarray(batch.info.episode_end, dtype=bool), done)
    assert np.asarray(batch.info.agent_rewards).shape == (len(buf), 6)
    assert np.all(np.asarray(batch.info.formation_error)[done] >= 0)
    envs.close()
