"""The RLlib training path (the ``rllib`` extra), on a tiny budget.

Skipped, with the reason, when the extra is not installed.
"""

import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("ray.rllib", reason="the rllib extra is not installed: pip install '.[rllib]'")

from dubins_env import formation_v0  # noqa: E402
from dubins_env.integrations.rllib import register  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_registered_env_is_the_parallel_env_behind_rllibs_wrapper():
    from ray.tune.registry import ENV_CREATOR, _global_registry

    name = register("formation_v0_test")
    env = _global_registry.get(ENV_CREATOR, name)({"n_agents": 3, "formation": "line", "dt": 0.5})
    obs, _ = env.reset(seed=0)
    twin = formation_v0.parallel_env(n_agents=3, formation="line", dt=0.5)
    expected, _ = twin.reset(seed=0)
    assert set(obs) == set(expected) == {"vehicle_0", "vehicle_1", "vehicle_2"}
    assert all(np.array_equal(obs[a], expected[a]) for a in obs)
    _, _, terms, truncs, _ = env.step({a: np.zeros(1, np.float32) for a in obs})
    assert terms["__all__"] is False and truncs["__all__"] is False


def test_multi_agent_ppo_end_to_end(tmp_path):
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "examples" / "train_rllib_formation.py"),
            "--timesteps",
            "1000",
            "--batch-size",
            "500",
            "--n-agents",
            "3",
            "--episodes",
            "1",
            "--out-dir",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["policy"] == "ppo-rllib" and result["n_agents"] == 3 and result["episodes"] == 1
    assert (tmp_path / "checkpoint" / "rllib_checkpoint.json").exists()
    assert (tmp_path / "learning_curve.csv").read_text().startswith("timesteps,episode_return")


def test_the_same_script_runs_on_a_multi_node_cluster(tmp_path):
    # three Ray nodes (raylets) on this machine, one CPU each: the two env runners cannot
    # share the driver's node, so sampling really happens on other nodes
    from ray.cluster_utils import Cluster

    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    try:
        for _ in range(2):
            cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        proc = subprocess.run(
            [
                sys.executable,
                str(ROOT / "examples" / "train_rllib_formation.py"),
                "--address",
                cluster.address,
                "--num-env-runners",
                "2",
                "--timesteps",
                "1000",
                "--batch-size",
                "500",
                "--n-agents",
                "3",
                "--episodes",
                "1",
                "--out-dir",
                str(tmp_path),
            ],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=900,
        )
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert "Connecting to existing Ray cluster" in proc.stderr  # it joined, rather than starting its own
        assert json.loads(proc.stdout.strip().splitlines()[-1])["policy"] == "ppo-rllib"
    finally:
        cluster.shutdown()
