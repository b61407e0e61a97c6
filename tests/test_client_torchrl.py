"""TorchRL (and so BenchMARL, which builds its tasks on it) runs the envs across whole episodes.

Skipped, with the reason, when the ``clients`` extra is not installed.
"""

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

REASON = "the clients extra is not installed: pip install '.[clients]' (after torch, see the README)"
torch = pytest.importorskip("torch", reason=REASON)
pytest.importorskip("torchrl", reason=REASON)

from torchrl.envs import GymEnv, GymWrapper, PettingZooWrapper  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

import dubins_env  # noqa: E402,F401  (registers the ids)
from dubins_env import formation_v0  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore:PettingZoo in TorchRL is tested")


@pytest.mark.parametrize("kw", [{}, {"reward": "shaped", "feasibility_features": True, "action_type": "discrete"}])
def test_pettingzoo_wrapper_rollout_over_whole_episodes_with_the_global_state(kw):
    torch.manual_seed(0)
    env = PettingZooWrapper(formation_v0.parallel_env(scenario="paper-A", dt=0.5, **kw), return_state=True, seed=0)
    check_env_specs(env)
    assert env.group_map == {"vehicle": [f"vehicle_{i}" for i in range(6)]}
    td = env.rollout(70, break_when_any_done=False)  # T = 9.72 at dt 0.5: 20 steps an episode
    done = td["next", "done"].squeeze(-1)
    assert int(done.sum()) >= 3
    info = td["next", "vehicle", "info"]
    # the info spec built from the reset info holds at every step; the last step of an episode scores it
    assert info["episode_end"].squeeze(-1)[:, 0].bool().tolist() == done.tolist()
    assert torch.all(info["formation_error"][done] >= 0) and torch.all(info["formation_error"][~done] == -1)
    assert td["next", "state"].shape == (70, 61) and torch.isfinite(td["next", "state"]).all()
    assert all(torch.isfinite(v.float()).all() for v in info.values(include_nested=True, leaves_only=True))


def test_pettingzoo_wrapper_over_the_aec_env():
    env = PettingZooWrapper(formation_v0.env(n_agents=3, formation="line", dt=0.5), use_mask=True, seed=1)
    check_env_specs(env)
    td = env.rollout(150, break_when_any_done=False)
    assert int(td["next", "done"].sum()) >= 2


@pytest.mark.parametrize("env_id", ["dubins_env/Arrival-v0", "dubins_env/Formation-v0"])
def test_gym_env_on_both_ids(env_id):
    env = GymEnv(env_id, dt=0.5)
    env.set_seed(0)
    check_env_specs(env)
    td = env.rollout(120, break_when_any_done=False)
    assert int(td["next", "done"].sum()) >= 2 and torch.isfinite(td["next", "observation"]).all()


@pytest.mark.parametrize("mode", ["SameStep", "Disabled"])
def test_gym_wrapper_over_the_vector_env(mode):
    # TorchRL takes vector envs that reset in the same step or not at all
    env = GymWrapper(gym.make_vec("dubins_env/Formation-v0", num_envs=4, dt=0.5, autoreset_mode=mode))
    assert env.batch_size == torch.Size([4])
    check_env_specs(env)
    td = env.rollout(60, break_when_any_done=False)
    assert td.shape == (4, 60) and int(td["next", "done"].sum()) >= 8
    assert np.isfinite(td["next", "observation"].numpy()).all()


# FormationTorchEnv: the batched core as one TorchRL env (also BenchMARL's env; the benchmarl
# extra runs these tests at torchrl 0.11, the clients extra at 0.15)
from dubins_env.envs.formation_vector import FormationVectorEnv  # noqa: E402
from dubins_env.envs.torchrl_env import FormationTorchEnv  # noqa: E402


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {
            "action_type": "discrete",
            "reward": "shaped",
            "feasibility_features": True,
            "n_agents": 3,
            "formation": "line",
        },
    ],
)
def test_formation_torch_env_specs_and_whole_episodes(kw):
    env = FormationTorchEnv(num_envs=4, dt=0.5, seed=0, **kw)
    check_env_specs(env)
    n = env.n_agents
    assert env.batch_size == torch.Size([4]) and env.group_map == {"vehicle": [f"vehicle_{i}" for i in range(n)]}
    td = env.rollout(70, break_when_any_done=False)  # episodes of about 20 steps: each env resets 3 times
    done = td["next", "done"].squeeze(-1)
    assert td.shape == (4, 70) and done.sum(1).min() >= 2
    info = td["next", "vehicle", "info"]
    assert torch.equal(info["episode_end"][..., 0].bool(), done)
    assert torch.all(info["formation_error"][done] >= 0) and torch.all(info["formation_error"][~done] == -1)
    assert td["next", "state"].shape == (4, 70, 10 * n + 1) and torch.isfinite(td["next", "state"]).all()
    assert td["next", "vehicle", "reward"].shape == (4, 70, n, 1)
    assert all(torch.isfinite(v.float()).all() for v in td.values(include_nested=True, leaves_only=True))


def test_formation_torch_env_steps_exactly_as_the_vector_env():
    # same seeds, same actions: every observation, reward, state and end equals FormationVectorEnv's
    # with same-step autoreset (TorchRL resets an env in the step after it is done; its
    # "next" observation is the last one of the episode, as SAME_STEP's final_obs)
    steps, e = 60, 3
    bank = np.random.default_rng(5).uniform(-1, 1, (steps, e, 6, 1)).astype(np.float32)
    env = FormationTorchEnv(num_envs=e, dt=0.5, seed=7)
    k = iter(range(steps))

    def policy(td):
        td[("vehicle", "action")] = torch.from_numpy(bank[next(k)])
        return td

    td = env.rollout(steps, policy, break_when_any_done=False)
    twin = FormationVectorEnv(e, dt=0.5, autoreset_mode="SameStep")
    obs, _ = twin.reset(seed=7)
    for t in range(steps):
        assert np.array_equal(td["vehicle", "observation"][:, t].numpy(), obs)
        state = twin.state()
        assert np.array_equal(td["state"][:, t].numpy(), state)
        obs, _, term, trunc, info = twin.step(bank[t][..., 0])
        rewards = info["final_info"]["agent_rewards"] if "final_info" in info else info["agent_rewards"]
        rewards = np.where((term | trunc)[:, None], rewards, info["agent_rewards"])
        assert np.array_equal(td["next", "vehicle", "reward"][:, t, :, 0].numpy(), rewards.astype(np.float32))
        assert td["next", "terminated"][:, t, 0].tolist() == term.tolist()
        assert td["next", "truncated"][:, t, 0].tolist() == trunc.tolist()
        ended = term | trunc
        if ended.any():
            for i in np.flatnonzero(ended):
                assert np.array_equal(td["next", "vehicle", "observation"][i, t].numpy(), info["final_obs"][i])
    assert int(td["next", "done"].sum()) >= 6


def test_formation_torch_env_partial_reset_and_seeds():
    env = FormationTorchEnv(num_envs=3, dt=0.5, seed=1)
    first = env.reset()
    moved = env.rand_step(first.clone())
    stepped = env.step_mdp(moved)
    mask = torch.tensor([[False], [True], [False]])
    before = stepped["vehicle", "observation"].clone()
    obs = env.reset(stepped.set("_reset", mask))["vehicle", "observation"]
    assert torch.equal(obs[[0, 2]], before[[0, 2]]) and not torch.equal(obs[1], before[1])
    # a seed fixes every env's episodes; another seed gives others
    a = FormationTorchEnv(num_envs=2, dt=0.5, seed=3).reset()["vehicle", "observation"]
    b = FormationTorchEnv(num_envs=2, dt=0.5, seed=3).reset()["vehicle", "observation"]
    c = FormationTorchEnv(num_envs=2, dt=0.5, seed=4).reset()["vehicle", "observation"]
    assert torch.equal(a, b) and not torch.equal(a, c)
    # seed + i, as FormationVectorEnv: env 1 of seed 3 is env 0 of seed 4
    assert torch.equal(a[1], c[0])


def test_formation_torch_env_refuses_what_it_sets_itself():
    with pytest.raises(ValueError, match="autoreset_mode"):
        FormationTorchEnv(num_envs=2, autoreset_mode="NextStep")
    with pytest.raises(ValueError, match="observation_layout"):
        FormationTorchEnv(num_envs=2, observation_layout="joint")
    with pytest.raises(ValueError, match="num_envs"):
        FormationTorchEnv(num_envs=0)


def test_formation_torch_env_refuses_bad_seeds_masks_and_actions_before_changing_anything():
    env = FormationTorchEnv(num_envs=2, dt=0.5, seed=3)
    td = env.reset()
    before = env.envs.poses.copy()
    for seed in (1.5, "3", True, -1):
        with pytest.raises(ValueError, match="seed must be None or a non-negative integer"):
            env.set_seed(seed)
        assert np.array_equal(env.envs.poses, before)
    with pytest.raises(ValueError, match="seed must be None or a non-negative integer"):
        FormationTorchEnv(num_envs=2, seed=True)
    with pytest.raises(ValueError, match="'_reset' must be a bool mask of one entry per env"):
        env.reset(td.clone().set("_reset", torch.ones(2, 6, dtype=torch.bool)))
    with pytest.raises(ValueError, match=r"must have shape \(2, 6, 1\)"):
        env.step(td.clone().set(("vehicle", "action"), torch.zeros(2, 6, 2)))
    assert np.array_equal(env.envs.poses, before)


def test_formation_torch_env_reset_after_steps_that_followed_a_seed_starts_new_episodes():
    env = FormationTorchEnv(num_envs=2, dt=0.5)
    env.set_seed(3)
    env.rand_step()
    again = env.reset()  # the second episodes of the seeded generators, as FormationVectorEnv's
    twin = FormationVectorEnv(2, dt=0.5, autoreset_mode="Disabled")
    twin.reset(seed=3)
    second, _ = twin.reset()
    assert np.array_equal(again["vehicle", "observation"].numpy(), second)
    assert np.array_equal(again["state"].numpy(), twin.state())


def test_formation_torch_env_says_how_to_reset_an_ended_episode():
    env = FormationTorchEnv(num_envs=1, dt=2.0, seed=0, arrival_time=3.0)
    td = env.reset()
    for _ in range(2):
        td = env.step_mdp(env.rand_step(td))
    assert bool(td["done"].all())
    with pytest.raises(ValueError, match="reset them first \\(a '_reset' mask"):
        env.rand_step(td)
