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
