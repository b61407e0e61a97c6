"""The command line: `dubins-env paper` reproduces the paper and exits 0."""
import subprocess
import sys

from dubins_env.cli import main


def test_paper_reproduces_table4(capsys):
    assert main(["paper"]) == 0
    out = capsys.readouterr().out
    assert "case B: 8.7279 | 8.7279" in out and "case A: 9.7219 | 9.7219" in out
    assert "2.7219 | 2.7219" in out and "7.8609 | 7.8609" in out


def test_bad_arguments_are_one_line_and_nonzero():
    proc = subprocess.run([sys.executable, "-m", "dubins_env.cli", "nonsense"], capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
