"""The README's Python example runs and says what the code does."""
import math
import pathlib
import re

import pytest

from planners import InfeasibleLengthError

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example_runs_as_written():
    block = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    lines = block.rstrip("\n").split("\n")
    *body, last = lines
    env: dict = {}
    exec("\n".join(body), env)  # noqa: S102 - our own README
    assert env["path"].word == "LSR" and round(env["path"].length, 4) == 2.4540
    fs = env["fs"]
    assert fs.region == "nablaO" and 5.0 not in fs
    assert [round(v, 4) for lo_hi in fs.intervals for v in lo_hi] == [2.4540, 2.7219, 8.7279, math.inf]
    assert env["longer"].length == pytest.approx(8.727894437377259, rel=1e-12)
    with pytest.raises(InfeasibleLengthError, match=r"2\.7218.*8\.7278"):
        exec(last, env)  # noqa: S102


def test_readme_environment_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)[1:]
    assert len(blocks) >= 2
    for block in blocks:
        env: dict = {}
        exec(block, env)  # noqa: S102 - our own README
    # the comments of the first environment example say what it prints
    first: dict = {}
    exec(blocks[0].replace("print(", "_ = ("), first)  # noqa: S102
    assert round(first["env"].arrival_time, 4) == 9.7219
    assert first["infos"]["vehicle_0"]["formation_error"] > 0


def test_quick_start_has_exactly_two_commands():
    text = README.read_text()
    section = text.split("## Quick start", 1)[1]
    commands = re.search(r"```bash\n(.*?)```", section, re.S).group(1).strip().split("\n")
    assert len(commands) == 2
    assert "dubins-env" in commands[0] and "pytest" in commands[1]
