"""The command line: every subcommand, and one-line errors with exit code 2."""

import json
import pathlib
import subprocess
import sys

import pytest

from dubins_env.cli import build_parser, main

DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"
REQUIRED = {
    "policy",
    "scenario",
    "episodes",
    "dt",
    "arrival_time",
    "min_common_time",
    "formation_error",
    "heading_rmse",
    "arrival_spread",
    "success_rate",
    "success_rates",
    "collisions",
}


def test_paper_reproduces_table4_and_writes_figures(capsys, tmp_path):
    assert main(["paper", "--out-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "case B: 8.7279 | 8.7279" in out and "case A: 9.7219 | 9.7219" in out
    assert "2.7219 | 2.7219" in out and "7.8609 | 7.8609" in out
    # every committed figure comes out again, pixel for pixel, where matplotlib is the release
    # that drew it (each PNG names it; another release may place text a pixel apart)
    import matplotlib
    import numpy as np
    from PIL import Image

    compared = 0
    for name in [f"paper_case_{case}.png" for case in "ABC"] + ["separation_case_B.png"]:
        made = tmp_path / name
        assert made.read_bytes()[:4] == b"\x89PNG"
        committed = Image.open(DOCS / name)
        if committed.info.get("Software", "").split(",")[0] != f"Matplotlib version{matplotlib.__version__}":
            continue
        drawn = np.asarray(Image.open(made).convert("RGB"))
        assert np.array_equal(drawn, np.asarray(committed.convert("RGB"))), f"docs/{name} is not what the code draws"
        compared += 1
    if not compared:
        pytest.skip(f"the committed figures were drawn by another matplotlib than {matplotlib.__version__}")


def test_evaluate_json(capsys):
    assert main(["evaluate", "--policy", "oracle", "--scenario", "paper-C", "--episodes", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert REQUIRED <= set(result)
    assert result["policy"] == "oracle" and result["episodes"] == 1 and result["formation_error"] < 1e-3
    assert result["min_common_time"] == pytest.approx(8.0845, abs=5e-5)
    assert result["success_rates"] == {"0.5": 1.0, "0.25": 1.0, "0.1": 1.0}
    assert set(result["safe_success_rates"]) == {"0.5", "0.25", "0.1"}


def test_evaluate_table_and_random_scenario(capsys):
    assert (
        main(
            [
                "evaluate",
                "--policy",
                "shortest",
                "--scenario",
                "random",
                "--episodes",
                "2",
                "--n-agents",
                "3",
                "--formation",
                "line",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "formation_error" in out and "success_rate" in out and "2 episodes" in out
    assert "by tol: 0.5: 0.000  0.25: 0.000  0.1: 0.000" in out


def test_plan_and_feasible(capsys, tmp_path):
    assert (
        main(
            [
                "plan",
                "--start",
                "0",
                "0",
                "0",
                "--goal",
                "4",
                "3",
                "1.57",
                "--length",
                "9",
                "--json",
                "--plot",
                str(tmp_path / "p.png"),
            ]
        )
        == 0
    )
    path = json.loads(capsys.readouterr().out)
    assert abs(sum(s["length"] for s in path["segments"]) - 9.0) < 1e-9
    assert (tmp_path / "p.png").exists()
    assert main(["feasible", "--start", "-2.3376", "0.27", "0.2919", "--goal", "0", "1", "0", "--json"]) == 0
    fs = json.loads(capsys.readouterr().out)
    assert fs["region"] == "nablaO" and len(fs["intervals"]) == 2 and fs["intervals"][1][1] is None


def test_render_gif(tmp_path, capsys):
    out = tmp_path / "episode.gif"
    assert main(["render", "--scenario", "paper-B", "--policy", "oracle", "--dt", "0.2", "--out", str(out)]) == 0
    assert out.read_bytes()[:3] == b"GIF"


@pytest.mark.parametrize(
    "argv",
    [
        ["nonsense"],
        ["plan", "--start", "0", "0", "--goal", "1", "1", "1", "--length", "3"],
        ["plan", "--start", "-2.3376", "0.27", "0.2919", "--goal", "0", "1", "0", "--length", "5"],
        ["plan", "--start", "0", "0", "0", "--goal", "1", "1", "1", "--length", "nan"],
        ["plan", "--start", "0", "0", "0", "--goal", "4", "3", "1.57", "--length", "1e20"],
        ["evaluate", "--dt", "-1"],
        ["evaluate", "--episodes", "0"],
        ["evaluate", "--policy", "genius"],
        ["feasible", "--start", "0", "0", "0", "--goal", "1", "1", "1", "--radius", "0"],
        ["render", "--out", "x.mp4"],
        ["evaluate", "--n-agents", "4", "--scenario", "paper-A"],
        ["render", "--formation", "line", "--scenario", "paper-B", "--out", "x.gif"],
        ["evaluate", "--seed", "-1"],
        ["paper", "--out-dir", "/proc/no/such/dir"],
        ["plan", "--start", "0", "0", "0", "--goal", "4", "3", "1.57", "--length", "9", "--plot", "/proc/x/p.png"],
        ["render", "--scenario", "paper-B", "--dt", "0.5", "--out", "/proc/no/such/dir/e.gif"],
        ["render", "--scenario", "paper-B", "--dt", "2e-3", "--every", "1", "--out", "too_many_frames.gif"],
        ["render", "--dt", "1.0", "--every", "700", "--out", "long_frames.gif"],  # was PIL's OverflowError
    ],
)
def test_bad_arguments_are_one_line_and_exit_2(argv):
    proc = subprocess.run([sys.executable, "-m", "dubins_env.cli", *argv], capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and proc.stderr.startswith("dubins-env: ")


def test_negative_numbers_in_exponent_form_parse(capsys):
    assert main(["feasible", "--start", "-1e-3", "0", "-2.5E+0", "--goal", "-.5", "1", "0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["lm"] > 0


def test_help_screens_show_the_defaults():
    proc = subprocess.run(
        [sys.executable, "-m", "dubins_env.cli", "evaluate", "--help"], capture_output=True, text=True
    )
    assert proc.returncode == 0 and "(default: paper-A)" in proc.stdout
    assert "(default: 0.05 for a baseline" in proc.stdout


def test_render_png_frames_are_written_one_by_one(tmp_path, capsys):
    out = tmp_path / "frames.png"
    assert (
        main(
            [
                "render",
                "--scenario",
                "paper-A",
                "--policy",
                "shortest",
                "--dt",
                "1.0",
                "--every",
                "3",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    frames = sorted(tmp_path.glob("frames_*.png"))
    assert len(frames) == 1 + 4 and frames[0].read_bytes()[:4] == b"\x89PNG"  # 10 steps: 0, 3, 6, 9 and the last
    assert "wrote 5 frames" in capsys.readouterr().out


def test_evaluate_reports_safety_and_takes_the_separated_arrival_time(capsys):
    assert (
        main(
            [
                "evaluate",
                "--policy",
                "oracle",
                "--scenario",
                "random",
                "--episodes",
                "2",
                "--arrival-time",
                "separated",
                "--json",
            ]
        )
        == 0
    )
    result = json.loads(capsys.readouterr().out)
    assert result["collision_free_rate"] == result["safe_success_rate"] == 1.0 and result["collisions"] == 0
    assert result["arrival_time"] >= result["min_common_time"]
    assert main(["evaluate", "--policy", "shortest", "--scenario", "paper-B", "--episodes", "1"]) == 0
    out = capsys.readouterr().out
    assert "collision_free_rate" in out and "safe_success_rate" in out


def test_png_frames_of_an_earlier_run_do_not_stay_beside_the_new_ones(tmp_path, capsys):
    out = str(tmp_path / "f.png")
    assert main(["render", "--policy", "shortest", "--dt", "1.0", "--every", "2", "--out", out]) == 0
    first = sorted(p.name for p in tmp_path.iterdir())
    assert main(["render", "--policy", "shortest", "--dt", "1.0", "--every", "4", "--out", out]) == 0
    second = sorted(p.name for p in tmp_path.iterdir())
    assert len(second) < len(first) and second == [f"f_{k:04d}.png" for k in range(len(second))]
    assert f"removed {len(first) - len(second)} frames of an earlier run" in capsys.readouterr().out


def test_ctrl_c_leaves_no_partial_frames_and_exits_130(tmp_path):
    import signal
    import time

    (tmp_path / "f_0000.png").write_bytes(b"an earlier frame")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "dubins_env.cli",
            "render",
            "--dt",
            "0.01",
            "--every",
            "1",
            "--out",
            str(tmp_path / "f.png"),
        ],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        # a shell that runs the suite in the background starts it with Ctrl-C ignored, which the
        # child would inherit (and rightly keep): the child gets the terminal's default
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(".f-frames-") and any(p.iterdir()) for p in tmp_path.iterdir()):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err.strip() == "dubins-env: interrupted"
    assert [p.name for p in tmp_path.iterdir()] == ["f_0000.png"]  # no partial set, no temporary folder
    assert (tmp_path / "f_0000.png").read_bytes() == b"an earlier frame"


def test_version_prints_the_package_version():
    import dubins_env

    proc = subprocess.run([sys.executable, "-m", "dubins_env.cli", "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.strip() == f"dubins-env {dubins_env.__version__}"
    import pathlib
    import re

    pyproject = (pathlib.Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    assert re.search(r'^version = "([^"]+)"', pyproject, re.M).group(1) == dubins_env.__version__


def test_a_closed_pipe_ends_quietly_with_status_0():
    # the reader has gone before anything is written (as ``| head -1`` once it has its line)
    import os

    read, write = os.pipe()
    os.close(read)
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "dubins_env.cli", "paper", "--no-figures"], stdout=write, stderr=subprocess.PIPE
        )
    finally:
        os.close(write)
    assert proc.returncode == 0 and proc.stderr == b""


def test_plot_names_the_file_it_wrote_and_refuses_what_it_cannot_write(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    base = ["plan", "--start", "0", "0", "0", "--goal", "4", "3", "1.57", "--length", "9"]
    assert main(base + ["--plot", str(tmp_path / "p")]) == 0
    assert f"wrote {tmp_path / 'p.png'}" in capsys.readouterr().out
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"
    for bad, says in [
        (str(tmp_path), "is a folder"),
        ("", "needs a file name"),
        (str(tmp_path / "none" / "p.png"), "does not exist"),
        (str(tmp_path / "p.gif"), "must be one of"),
    ]:
        assert main(base + ["--plot", bad]) == 2
        assert says in capsys.readouterr().err


def test_an_empty_path_says_so_and_required_options_show_as_required(capsys):
    assert main(["plan", "--start", "0", "0", "0", "--goal", "0", "0", "0", "--length", "0"]) == 0
    assert "path (empty: no segment, the start is the goal) of length 0" in capsys.readouterr().out
    usage = build_parser()._subparsers._group_actions[0].choices["plan"].format_usage()
    assert "--start X Y THETA --goal X Y THETA" in usage and "--length LENGTH" in usage
    assert "[--start" not in usage and "[--length" not in usage
    assert main(["plan", "--goal", "0", "0", "0", "--length", "1"]) == 2
    assert "the following arguments are required: --start" in capsys.readouterr().err


def test_an_output_that_cannot_be_written_is_refused_before_the_episode_flies(tmp_path, capsys, monkeypatch):
    import dubins_env.cli as cli

    def never(*args, **kwargs):
        raise AssertionError("the episode flew before its output was checked")

    monkeypatch.setattr(cli, "_render_frames", never)
    a_file = tmp_path / "notes.txt"
    a_file.write_text("x")
    render = ["render", "--scenario", "paper-C", "--policy", "oracle", "--out"]
    assert main(render + [str(a_file / "episode.gif")]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    assert main(render + [str(tmp_path / "none" / "episode.gif")]) == 2
    assert "does not exist" in capsys.readouterr().err
    monkeypatch.setattr(cli.os, "access", lambda path, mode: False)  # as a read-only folder is to a user
    assert main(render + [str(tmp_path / "episode.gif")]) == 2
    assert "is not writable" in capsys.readouterr().err
    base = ["plan", "--start", "0", "0", "0", "--goal", "4", "3", "1.57", "--length", "9", "--plot"]
    assert main(base + [str(tmp_path / "p.png")]) == 2
    assert "is not writable" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]  # nothing written, no frames folder


def test_evaluate_flies_a_policy_through_the_safety_filter(capsys):
    common = ["evaluate", "--policy", "shortest", "--scenario", "random-6", "--episodes", "2", "--json"]
    assert main(common) == 0
    plain = json.loads(capsys.readouterr().out)
    assert "safety_filter" not in plain and plain["collisions"] > 0
    assert main(common + ["--safety-filter", "--filter-horizon", "1.5", "--filter-clearance", "0.6"]) == 0
    shielded = json.loads(capsys.readouterr().out)
    assert shielded["policy"] == "shortest+filter" and shielded["collisions"] < plain["collisions"]
    assert shielded["safety_filter"].startswith("SafetyFilter(horizon=1.5, clearance=0.6,")
    assert 0 < shielded["filter_override_share"] < 1
    assert main(common[:-1] + ["--safety-filter"]) == 0
    assert "it overrode" in capsys.readouterr().out
    assert main(common + ["--safety-filter", "--filter-clearance", "-1"]) == 2
    assert main(common + ["--filter-horizon", "2"]) == 2  # a filter setting without the filter is not dropped
    assert "give --safety-filter too" in capsys.readouterr().err
