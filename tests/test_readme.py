"""The README's Python example runs and says what the code does."""

import math
import pathlib
import re

import pytest

from planners import InfeasibleLengthError

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example_runs_as_written():
    block = _blocks()[0]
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


def _blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def test_every_other_readme_example_runs_and_says_what_it_does():
    blocks = [b for b in _blocks()[1:] if "benchmarl" not in b]  # tests/test_benchmarl.py runs those
    assert len(blocks) >= 4
    seen = set()
    for block in blocks:
        env: dict = {}
        exec(block.replace("print(", "_ = ("), env)  # noqa: S102 - our own README
        if "schedule_arrival" in block:
            seen.add("schedule")
            assert round(env["plan"].arrival_time, 4) == 8.7279 and round(env["plan"].paths[1].length, 4) == 8.7279
            close = env["close"]
            assert close.pair == (2, 3) and (round(close.distance, 4), round(close.time, 4)) == (0.0557, 7.1372)
        if "formation_v0.parallel_env" in block:
            seen.add("env")
            assert round(env["env"].arrival_time, 4) == 9.7219
            assert env["infos"]["vehicle_0"]["formation_error"] > 0
        if "make_vec" in block:
            seen.add("vector")
            assert env["obs"].shape == (8, 114) and env["info"]["_time"].tolist() == [True] * 2 + [False] * 6
            assert env["envs"].unwrapped.__class__.__name__ == "FormationVectorEnv"
        if "class TurnLeft" in block:
            seen.add("policy")
            assert env["result"]["policy"] == "turn-left" and env["result"]["episodes"] == 5
        if "SafetyFilter(" in block:
            seen.add("filter")
            plain = env["evaluate"]("shortest", episodes=3, seed=0, scenario="random", dt=0.1)
            assert env["result"]["policy"] == "shortest+filter"
            assert env["result"]["collisions"] < plain["collisions"]
            assert 0 < env["shielded"].overrides < env["shielded"].commands
    assert seen == {"schedule", "env", "policy", "vector", "filter"}


def test_readme_assign_slots_claim():
    from planners import assign_slots
    from planners.paper import CASES, goals

    assert "7.7359 instead of 9.7219" in README.read_text()
    assert round(assign_slots(CASES["A"], goals()).arrival_time, 4) == 7.7359


def test_quick_start_has_exactly_two_commands():
    text = README.read_text()
    section = text.split("## Quick start", 1)[1]
    commands = re.search(r"```bash\n(.*?)```", section, re.S).group(1).strip().split("\n")
    assert len(commands) == 2
    assert "dubins-env" in commands[0] and "pytest" in commands[1]


def test_the_floors_ci_installs_are_the_lower_bounds_of_pyproject():
    root = README.parent
    pins = {}
    for line in (root / ".ci" / "floors.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, version = line.split("==")
            pins[name.strip().lower()] = version.strip()
    bounds = dict(re.findall(r'"([A-Za-z0-9_.\-]+)(?:\[[^\]]*\])?>=([0-9.]+)"', (root / "pyproject.toml").read_text()))
    bounds = {k.lower(): v for k, v in bounds.items()}
    for name, version in pins.items():
        assert bounds.get(name) == version, (name, version, bounds.get(name))
    for core in ("numpy", "gymnasium", "pettingzoo", "pymunk"):
        assert core in pins
    text = README.read_text()
    section = text.split("### At the dependency floors", 1)[1]
    command = re.search(r"```bash\n(.*?)```", section, re.S).group(1).strip()
    assert command.count("\n") == 0 and "-c .ci/floors.txt" in command and "pytest" in command
    for name, version in pins.items():
        assert version in text, f"the README does not name the floor {name} {version}"


def test_the_architecture_table_lists_every_module_and_the_layers_hold():
    root = pathlib.Path(__file__).resolve().parents[1]
    section = (root / "docs" / "architecture.md").read_text()
    listed = set(re.findall(r"^\| `((?:planners|dubins_env)(?:\.\w+)+)` \|", section, flags=re.M))
    modules = {
        ".".join(p.relative_to(root).with_suffix("").parts)
        for pkg in ("planners", "dubins_env")
        for p in (root / pkg).rglob("*.py")
        if p.stem != "__init__"
    }
    assert listed == modules
    for path in (root / "planners").glob("*.py"):
        assert not re.search(r"^\s*(from|import) dubins_env", path.read_text(), flags=re.M), path.name


ROOM_MAY_IMPORT = {  # each room of dubins_env and the rooms it may import (the README's layers)
    "checks": set(),
    "sim": {"checks"},
    "task": {"checks", "sim"},
    "envs": {"checks", "sim", "task"},
    "formation_v0": {"envs"},
    "baselines": {"checks", "sim", "task", "envs", "formation_v0"},
    "integrations": {"checks", "sim", "task", "envs", "formation_v0", "baselines"},
}


def _imported_rooms(path: pathlib.Path, package: list) -> set:
    import ast

    rooms = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the module's package
                base = package[: len(package) - node.level + 1] + (node.module.split(".") if node.module else [])
            else:
                base = (node.module or "").split(".")
            names = [base + [alias.name] for alias in node.names] if len(base) == 1 else [base]
        elif isinstance(node, ast.Import):
            names = [alias.name.split(".") for alias in node.names]
        else:
            continue
        rooms |= {name[1] for name in names if name[0] == "dubins_env" and len(name) > 1}
    return rooms


def test_the_rooms_of_dubins_env_import_only_the_rooms_below_them():
    root = pathlib.Path(__file__).resolve().parents[1]
    seen = {}
    for path in (root / "dubins_env").rglob("*.py"):
        parts = list(path.relative_to(root).with_suffix("").parts)  # ["dubins_env", room, ...]
        room = parts[1]
        if room in ("cli", "figures", "__init__"):  # the command line may use everything
            continue
        package = parts[:-1] if path.stem != "__init__" else parts[:-1]
        imported = _imported_rooms(path, package) - {room}
        seen[room] = seen.get(room, set()) | imported
        assert imported <= ROOM_MAY_IMPORT[room], (
            f"{path.relative_to(root)} imports {sorted(imported - ROOM_MAY_IMPORT[room])}"
        )
    assert set(seen) == set(ROOM_MAY_IMPORT)  # every room is checked, and no room is missing from the table


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _pages():
    root = README.parent
    return [README, *sorted((root / "docs").glob("*.md")), root / "examples" / "pretrained" / "README.md"]


def test_every_link_of_the_readme_and_the_docs_resolves():
    checked = 0
    for page in _pages():
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)  # no links inside code
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if target.startswith(("http://", "https://")):
                continue
            path, _, anchor = target.partition("#")
            linked = (page.parent / path).resolve() if path else page
            assert linked.exists(), f"{page.name} links to {target}, which does not exist"
            if anchor:
                headings = re.findall(r"^#+ (.*)$", linked.read_text(), flags=re.M)
                assert anchor in {_slug(h) for h in headings}, f"{page.name} links to {target}: no such heading"
            checked += 1
    assert checked >= 20


def test_every_docs_page_is_linked_from_the_readme():
    text = README.read_text()
    for page in (README.parent / "docs").glob("*.md"):
        assert f"](docs/{page.name}" in text, f"docs/{page.name} is not linked from the README"


def test_the_python_examples_of_the_docs_run():
    blocks = [
        b
        for page in _pages()[1:]
        for b in re.findall(r"```python\n(.*?)```", page.read_text(), re.S)
        if "benchmarl" not in b  # tests/test_benchmarl.py runs those, in the venv that has BenchMARL
    ]
    assert blocks
    for block in blocks:
        exec(block.replace("print(", "_ = ("), {})  # noqa: S102 - our own docs
