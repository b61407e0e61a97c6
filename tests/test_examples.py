"""The examples run as documented."""
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_plot_elongation_writes_a_png(tmp_path):
    out = tmp_path / "fig.png"
    subprocess.run([sys.executable, str(ROOT / "examples" / "plot_elongation.py"), "--out", str(out)],
                   check=True, cwd=ROOT)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20000


def test_bench_planners_runs_on_a_small_budget():
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_planners.py"), "--queries", "200", "--batch", "2000"],
                          check=True, cwd=ROOT, capture_output=True, text=True)
    assert "planners.shortest_path" in proc.stdout and "queries/s" in proc.stdout


def test_bench_env_runs_on_a_small_budget():
    # every row runs (the peers that are not installed are named with their install command),
    # each compared stepper in its own worker process
    proc = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_env.py"), "--seconds", "0.05"],
                          check=True, cwd=ROOT, capture_output=True, text=True, timeout=600)
    out = proc.stdout
    assert "FormationVectorEnv(1024, 6), autoresets included" in out and "1000 vehicles" in out
    for peer in ("mpe2", "jaxmarl", "vmas"):
        assert peer in out.lower()


def test_train_benchmarl_names_the_missing_extra():
    import importlib.util

    import pytest

    if importlib.util.find_spec("benchmarl") is not None:
        pytest.skip("benchmarl is installed: tests/test_benchmarl.py runs the script")
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "train_benchmarl.py"), "--help"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0 and "needs the benchmarl extra" in proc.stderr and "'.[benchmarl]'" in proc.stderr
