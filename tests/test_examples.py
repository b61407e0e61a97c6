"""The examples run as documented."""

import pathlib
import runpy
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _run_in_process(monkeypatch, capsys, script, *args):
    """``python script args`` from the repository's root, in this process (no fresh interpreter
    to start and no numpy or matplotlib to import again); returns what it printed."""
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(sys, "argv", [str(script), *map(str, args)])
    capsys.readouterr()
    runpy.run_path(str(script), run_name="__main__")
    return capsys.readouterr().out


def test_plot_elongation_writes_a_png(tmp_path, monkeypatch, capsys):
    out = tmp_path / "fig.png"
    _run_in_process(monkeypatch, capsys, ROOT / "examples" / "plot_elongation.py", "--out", out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20000


def test_bench_planners_runs_on_a_small_budget(monkeypatch, capsys):
    out = _run_in_process(
        monkeypatch, capsys, ROOT / "benchmarks" / "bench_planners.py", "--queries", "200", "--batch", "2000"
    )
    assert "planners.shortest_path" in out and "queries/s" in out


def test_bench_env_runs_on_a_small_budget():
    # every row runs (the peers that are not installed are named with their install command),
    # each compared stepper in its own worker process
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "bench_env.py"), "--seconds", "0.05"],
        check=True,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    out = proc.stdout
    assert "FormationVectorEnv(1024, 6), autoresets included" in out and "1000 vehicles" in out
    for peer in ("mpe2", "jaxmarl", "vmas"):
        assert peer in out.lower()


def test_train_benchmarl_names_the_missing_extra():
    import importlib.util

    import pytest

    if importlib.util.find_spec("benchmarl") is not None:
        pytest.skip("benchmarl is installed: tests/test_benchmarl.py runs the script")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "train_benchmarl.py"), "--help"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert proc.returncode != 0 and "needs the benchmarl extra" in proc.stderr and "'.[benchmarl]'" in proc.stderr


def test_ladder_and_imitation_run_on_a_small_budget(tmp_path, monkeypatch, capsys):
    # both scripts in this process, as `python benchmarks/X.py ...` from the repository's root
    import json

    import pytest

    out = _run_in_process(
        monkeypatch,
        capsys,
        ROOT / "benchmarks" / "ladder.py",
        *["--policies", "shortest", "--levels", "easy", "--episodes", "1", "--out-dir", tmp_path / "ladder"],
    )
    assert "| easy (random-3 at 0.5) | shortest |" in out
    rows = json.loads((tmp_path / "ladder" / "ladder.json").read_text())["rows"]
    assert [(r["level"], r["policy"], r["tolerance"]) for r in rows] == [("easy", "shortest", 0.5)]
    torch = pytest.importorskip("torch", reason="the rl extra is not installed: pip install '.[rl]'")
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed: pip install '.[rl]'")
    pytest.importorskip("minari", reason="the offline extra is not installed: pip install '.[offline]'")
    from dubins_env.cli import main

    demos = str(tmp_path / "demos")
    assert main(["demonstrations", "--scenario", "random-3", "--episodes", "2", "--out", demos]) == 0
    out = tmp_path / "imitation"
    threads = torch.get_num_threads()  # the script sets torch's threads to 1
    try:
        _run_in_process(
            monkeypatch,
            capsys,
            ROOT / "benchmarks" / "imitation.py",
            *["--demos", demos, "--dataset-id", "dubins_env/random-3-oracle-v0", "--epochs", "1", "--rounds", "1"],
            *["--episodes", "1", "--round-epochs", "1", "--fine-tune", "64", "--fine-tune-arrival", "min"],
            *["--eval-episodes", "1", "--fine-tune-envs", "1", "--collision-penalty", "2", "--out-dir", out],
        )
    finally:
        torch.set_num_threads(threads)
    result = json.loads((out / "results-seed0.json").read_text())
    assert [r["stage"] for r in result["rows"]] == ["bc", "dagger-1", "bc+ppo"]
    assert result["rows"][1]["oracle_labels"] > result["rows"][0]["oracle_labels"]
    assert sorted(p.name for p in out.glob("*.zip")) == ["bc+ppo-seed0.zip", "bc-seed0.zip", "dagger-seed0.zip"]
    # PPO stepped the env the options asked for (read off the env it trained on)
    tuned = result["rows"][2]
    assert (tuned["ppo_num_envs"], tuned["ppo_collision_penalty"], tuned["ppo_arrival_time"]) == (1, 2.0, "min")


def _curriculum(monkeypatch, capsys, *args):
    """``python benchmarks/penalty_curriculum.py args`` in this process (the rl extra), with
    torch's threads as they were after it (the script sets them to 1)."""
    torch = pytest.importorskip("torch", reason="the rl extra is not installed: pip install '.[rl]'")
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed: pip install '.[rl]'")
    threads = torch.get_num_threads()
    try:
        return _run_in_process(monkeypatch, capsys, ROOT / "benchmarks" / "penalty_curriculum.py", *args)
    finally:
        torch.set_num_threads(threads)


def test_penalty_curriculum_runs_on_a_small_budget(tmp_path, monkeypatch, capsys):
    import json

    start = ROOT / "examples" / "pretrained" / "ppo-random6.zip"
    _curriculum(
        monkeypatch,
        capsys,
        *["--start", start, "--steps", "3000", "--penalty", "4", "--ramp", "0.5", "--arrival-time", "min"],
        *["--eval-every", "1500", "--eval-episodes", "1", "--num-envs", "4", "--log-std", "-1"],
        *["--out-dir", tmp_path],
    )
    result = json.loads((tmp_path / "results.json").read_text())
    # the start, after the first of two rollouts of 4 envs x 64 steps x 6 vehicles, the end
    assert [(r["vehicle_steps"], r["penalty"]) for r in result["rows"]] == [(0, 0.0), (1536, 4.0), (3072, 4.0)]
    assert result["train_kwargs"]["arrival_time"] == "min" and result["log_std"] == -1.0
    from dubins_env.integrations.sb3 import load_policy

    # trained on from the exploration it was given (the file's own is -2.7)
    assert abs(float(load_policy(str(tmp_path / "policy.zip")).model.policy.log_std) + 1.0) < 0.1


def test_penalty_curriculum_trains_a_new_policy_with_the_filter_a_proximity_cost_and_contacts_that_end(
    tmp_path, monkeypatch, capsys
):
    import json

    _curriculum(
        monkeypatch,
        capsys,
        *["--steps", "1500", "--penalty", "0", "--arrival-time", "min", "--terminate", "--proximity", "2"],
        *["--filter", "--filter-horizon", "0.5", "--intervention-penalty", "0.1"],
        *["--eval-every", "1500", "--eval-episodes", "1", "--num-envs", "4", "--out-dir", tmp_path],
        *["--name", "shielded", "--neighbour-intent"],
    )
    from dubins_env.integrations.sb3 import load_policy, observed_with

    assert load_policy(str(tmp_path / "policy.zip")).name == "shielded"
    assert observed_with(load_policy(str(tmp_path / "policy.zip")))["neighbour_intent"] is True
    result = json.loads((tmp_path / "results.json").read_text())
    # no start to score first: one row, at the end, scored alone and through the filter
    assert [r["vehicle_steps"] for r in result["rows"]] == [1536]
    filtered = result["rows"][0]["filtered"]
    assert 0.0 <= filtered["override_share"] < 1.0 and "safe_success_rates" in filtered
    assert result["start"] is None and result["train_kwargs"]["on_collision"] == "terminate"
    assert result["safety_filter"].startswith("SafetyFilter(horizon=0.5, clearance=0.55,")
    assert result["proximity"] == {"penalty": 2.0, "radius": 1.0} and result["intervention_penalty"] == 0.1
    code, err = _refused(
        monkeypatch, capsys, ROOT / "benchmarks" / "penalty_curriculum.py", "--intervention-penalty", "1"
    )
    assert code == 2 and "give --filter" in err
    code, err = _refused(monkeypatch, capsys, ROOT / "benchmarks" / "penalty_curriculum.py", "--filter-horizon", "2")
    assert code == 2 and "--filter-horizon sets the safety filter: give --filter" in err  # not dropped
    start = ROOT / "examples" / "pretrained" / "ppo-random6.zip"
    code, err = _refused(
        monkeypatch, capsys, ROOT / "benchmarks" / "penalty_curriculum.py", "--start", start, "--neighbour-intent"
    )
    assert code == 2 and "--start observes as it was trained" in err


def test_the_ladder_and_the_filter_sweep_fly_policies_through_the_safety_filter(tmp_path, monkeypatch, capsys):
    import json

    _run_in_process(
        monkeypatch,
        capsys,
        ROOT / "benchmarks" / "ladder.py",
        *["--policies", "shortest", "--levels", "easy", "--episodes", "1", "--safety-filter"],
        *["--out-dir", tmp_path / "ladder"],
    )
    record = json.loads((tmp_path / "ladder" / "ladder.json").read_text())
    assert [r["policy"] for r in record["rows"]] == ["shortest+filter"]
    assert record["safety_filter"].startswith("SafetyFilter(")
    out = tmp_path / "sweep.json"
    _run_in_process(
        monkeypatch,
        capsys,
        ROOT / "benchmarks" / "safety_filter.py",
        *["--policy", "shortest", "--horizons", "0.6", "1.0", "--orders", "spare", "index"],
        *["--episodes", "1", "--out", out],
    )
    out_contacts = _run_in_process(
        monkeypatch, capsys, ROOT / "benchmarks" / "contacts.py", "--policy", "shortest", "--episodes", "2"
    )
    assert out_contacts.strip().splitlines()[-1].split()[0] != "0"  # the shortest paths touch
    assert "contacts in 2 episodes; the more spare of each pair: min " in out_contacts
    rows = json.loads(out.read_text())["rows"]
    assert [(r["filter"] is None, r.get("order")) for r in rows] == [(True, None)] + [
        (False, "spare"),
        (False, "index"),
    ] * 2
    assert rows[0]["collisions"] > 0 and all(r["collisions"] < rows[0]["collisions"] for r in rows[1:])


def _refused(monkeypatch, capsys, script, *args):
    """Runs ``script args`` from a fresh folder and returns (exit status, what it wrote to stderr)."""
    import pytest

    monkeypatch.setattr(sys, "argv", [str(script), *map(str, args)])
    capsys.readouterr()
    with pytest.raises(SystemExit) as stop:
        runpy.run_path(str(script), run_name="__main__")
    code = stop.value.code
    err = capsys.readouterr().err + (code if isinstance(code, str) else "")
    return (1 if isinstance(code, str) else code), err


NONSENSE = [
    ("train_sb3_formation.py", "--timesteps", "0"),
    ("train_sb3_formation.py", "--num-envs", "0"),
    ("train_sb3_formation.py", "--n-agents", "-1"),
    ("train_sb3_formation.py", "--dt", "nan"),
    ("train_sb3_arrival.py", "--timesteps", "0"),
    ("train_sb3_arrival.py", "--slack", "-1"),
    ("train_vector_ppo.py", "--timesteps", "0"),
    ("train_vector_ppo.py", "--seed", "-1"),
    ("train_rllib_formation.py", "--timesteps", "0"),
    ("train_rllib_formation.py", "--batch-size", "two"),
    ("../benchmarks/penalty_curriculum.py", "--ramp", "1.5"),
    ("../benchmarks/imitation.py", "--epochs", "0"),
    ("../benchmarks/imitation.py", "--collision-penalty", "-1"),
    ("../benchmarks/imitation.py", "--fine-tune-arrival", "late"),
    ("../benchmarks/rl_benchmark.py", "--seeds", "-1"),
    ("../benchmarks/rl_benchmark.py", "--timesteps", "0"),
    ("../benchmarks/penalty_curriculum.py", "--penalty", "-1"),
    ("../benchmarks/penalty_curriculum.py", "--log-std", "nan"),
    ("../benchmarks/penalty_curriculum.py", "--proximity", "-1"),
    ("../benchmarks/penalty_curriculum.py", "--filter-clearance", "0"),
    ("../benchmarks/safety_filter.py", "--episodes", "0"),
    ("../benchmarks/safety_filter.py", "--horizons", "nan"),
    ("../benchmarks/contacts.py", "--episodes", "0"),
    ("baseline_table.py", "--episodes", "0"),
    ("baseline_table.py", "--seed", "-3"),
]


@pytest.mark.parametrize("script, option, value", NONSENSE)
def test_every_example_refuses_a_nonsense_budget_in_one_line(tmp_path, monkeypatch, capsys, script, option, value):
    monkeypatch.chdir(tmp_path)  # from any folder
    code, err = _refused(monkeypatch, capsys, ROOT / "examples" / script, option, value)
    last = err.strip().splitlines()[-1]
    assert code == 2 and f"argument {option}:" in last and repr(value) in last and "Traceback" not in err
    assert not any(tmp_path.iterdir())  # refused before anything is written


def test_train_rllib_names_the_missing_extra_in_one_line(tmp_path, monkeypatch, capsys):
    import importlib.util

    if importlib.util.find_spec("ray") is not None:
        pytest.skip("ray is installed: tests/test_rllib.py runs the script")
    monkeypatch.chdir(tmp_path)
    code, err = _refused(monkeypatch, capsys, ROOT / "examples" / "train_rllib_formation.py", "--timesteps", "10")
    assert code == 1 and err.strip().count("\n") == 0 and "needs the rllib extra, in its own venv" in err
    assert "Traceback" not in err


def test_plot_elongation_writes_under_out_by_default(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # never over the tracked docs/elongation.png
    monkeypatch.setattr(sys, "argv", ["plot_elongation.py"])
    runpy.run_path(str(ROOT / "examples" / "plot_elongation.py"), run_name="__main__")
    assert "wrote out/elongation.png" in capsys.readouterr().out
    assert (tmp_path / "out" / "elongation.png").read_bytes()[:4] == b"\x89PNG"


def test_train_speed_compares_the_routes_and_scores_them(monkeypatch, capsys):
    import pytest

    torch = pytest.importorskip("torch", reason="the rl extra is not installed: pip install '.[rl]'")
    pytest.importorskip("stable_baselines3", reason="the rl extra is not installed: pip install '.[rl]'")
    threads = torch.get_num_threads()  # the script sets torch's threads to 1
    try:
        out = _run_in_process(
            monkeypatch,
            capsys,
            ROOT / "benchmarks" / "train_speed.py",
            *["--steps", "1000", "--routes", "sb3-protocol", "vector-ppo-recommended=2000", "--score"],
            *["--episodes", "1", "--seeds", "0", "1"],
        )
    finally:
        torch.set_num_threads(threads)
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith(("| sb3-", "| vector-"))]
    assert [row[0] for row in rows] == ["| sb3-protocol", "| vector-ppo-recommended"]
    assert all(row[1] == "0 1" and row[2] == "24,576" for row in rows)  # each seed, one whole rollout each
    assert rows[0][5] == "1.00x" and rows[1][5].endswith("x") and len(rows[1]) == 10  # the ratio, then the scores
    errors = [float(e) for e in rows[1][8].split(" / ")]  # each seed's, and their mean
    assert len(errors) == 2 and float(rows[1][7]) == pytest.approx(sum(errors) / 2, abs=1e-3)


def test_plot_runs_draws_the_curves_of_scored_runs(tmp_path, monkeypatch, capsys):
    import json

    import pytest

    def row(steps, contacts, safe):
        rates = {"0.5": 0.9, "0.25": 0.8, "0.1": 0.3}
        return {
            "vehicle_steps": steps,
            "collisions": contacts,
            "success_rates": rates,
            "safe_success_rates": dict(rates, **{"0.25": safe}),
        }

    first, second = tmp_path / "a.json", tmp_path / "b.json"
    first.write_text(json.dumps({"rows": [row(0, 1.6, 0.2), row(10**6, 1.5, 0.25)]}))
    second.write_text(json.dumps({"rows": [row(2 * 10**6, 1.8, 0.1)]}))
    script = ROOT / "benchmarks" / "plot_runs.py"
    out = tmp_path / "runs.png"
    _run_in_process(monkeypatch, capsys, script, first, second, "--labels", "one", "two", "--out", out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20000
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import plot_runs
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    assert plot_runs.curves(str(first), "0.25") == {
        "vehicle_steps": [0, 10**6],
        "collisions": [1.6, 1.5],
        "success": [0.8, 0.8],
        "safe_success": [0.2, 0.25],
    }
    # a run and its continuation: the second part's steps follow the first's, its start row dropped
    third = tmp_path / "d.json"
    third.write_text(json.dumps({"rows": [row(0, 1.5, 0.25), row(5 * 10**5, 1.2, 0.3)]}))
    joined = plot_runs.curves(f"{first},{third}")
    assert joined["vehicle_steps"] == [0, 10**6, 15 * 10**5] and joined["collisions"] == [1.6, 1.5, 1.2]
    with pytest.raises(ValueError, match="continues no run"):
        plot_runs.curves(f"{first},{second}")
    code, err = _refused(monkeypatch, capsys, script, first, second, "--labels", "one", "--out", out)
    assert code == 2 and "2 files and 1 labels" in err
    (tmp_path / "c.json").write_text(json.dumps({"command": "x"}))
    with pytest.raises(ValueError, match="no rows of evaluations"):
        plot_runs.curves(str(tmp_path / "c.json"))
