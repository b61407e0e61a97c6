"""The ``dubins-env`` command line.

    dubins-env paper [--out-dir out]
    dubins-env evaluate --policy oracle --scenario paper-A --episodes 5 --dt 0.05 --seed 0 [--json] [--safety-filter]
    dubins-env plan --start 0 0 0 --goal 4 3 1.57 --length 9 [--radius 1] [--plot path.png] [--json]
    dubins-env feasible --start 0 0 0 --goal 0.5 0.2 3 [--radius 1] [--json]
    dubins-env render --scenario paper-A --policy oracle --out episode.gif
    dubins-env demonstrations --scenario random-6 --episodes 100 --out out/demos

Bad arguments give one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import sys
import tempfile
from typing import Any, Dict, List, Optional, Tuple

from planners import InfeasibleLengthError, elongate, feasible_lengths
from planners.paper import CASES, MIN_COMMON, RADIUS, TABLE4, goals
from planners.schedule import earliest_arrival

from . import checks
from .baselines.safety import CLEARANCE, HORIZON
from .baselines.suites import SUITES
from .task.scenarios import SCENARIOS

FLEET_SUITES = tuple(name for name in SUITES if name.startswith("random-"))  # --scenario random-6 and the like

MAX_GIF_FRAMES = 2000  # a 640 x 640 GIF frame is 0.4 MB in the writer, which holds them all
MAX_GIF_FRAME_MS = 655_350  # a GIF frame's delay is 16 bits of hundredths of a second


class UsageError(Exception):
    """A bad command line: reported as one line, exit code 2."""


class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """--help shows every default that is a value (not the None and False of unset options)."""

    def _get_help_string(self, action):
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Help)
        super().__init__(*args, **kwargs)
        # argparse takes "-1e-3" for an option; a negative number in any float spelling is a value
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

    def error(self, message: str):  # one line, no usage dump, exit 2
        raise UsageError(message)


def _fmt(value: float) -> str:
    return "+inf" if value == math.inf else f"{value:.4f}"


def cmd_paper(args: argparse.Namespace) -> int:
    """Table 4 and the minimum common lengths as computed, with the printed values, and figures."""
    worst = 0.0
    print("Table 4: lm, l1, l2 of UAV i (computed | paper)")
    print(f"{'item':<6}" + "".join(f"{'case ' + c:>24}" for c in CASES))
    sets = {c: [feasible_lengths(s, g, RADIUS) for s, g in zip(CASES[c], goals())] for c in CASES}
    for i in range(6):
        for k, name in enumerate(("lm", "l1", "l2")):
            cells = []
            for c in CASES:
                got = (sets[c][i].lm, sets[c][i].l1, sets[c][i].l2)[k]
                want = TABLE4[c][i][k]
                if want != math.inf:
                    worst = max(worst, abs(got - want))
                cells.append(f"{_fmt(got)} | {_fmt(want)}")
            print(f"{name}^{i + 1:<3}" + "".join(f"{cell:>24}" for cell in cells))
    print()
    print("Minimum common length (computed | paper), and who flies a gap-bounded set:")
    for c in CASES:
        t = earliest_arrival(sets[c], 1.0)
        worst = max(worst, abs(t - MIN_COMMON[c]))
        gaps = [
            f"UAV {i + 1} ({fs.region}, gap ({fs.l1:.4f}, {fs.l2:.4f}))" for i, fs in enumerate(sets[c]) if fs.has_gap
        ]
        print(f"  case {c}: {t:.4f} | {MIN_COMMON[c]:.4f}   " + ("; ".join(gaps) or "no gaps"))
    print(f"\nlargest difference from the printed values: {worst:.2e} (the paper prints 4 decimals)")
    if not args.no_figures:
        from .figures import plot_paper_case, plot_separation

        os.makedirs(args.out_dir, exist_ok=True)
        for c in CASES:
            out = os.path.join(args.out_dir, f"paper_case_{c}.png")
            plot_paper_case(c, out)
            print(f"wrote {out} (elongated paths solid, shortest paths dashed)")
        out = os.path.join(args.out_dir, "separation_case_B.png")
        blind, kept = plot_separation("B", out)
        print(f"wrote {out} (case B planned alone, closest approach {blind:.4f}, and kept 0.55 apart, {kept:.4f})")
    return 0 if worst <= 5e-5 else 1


def _table(result: dict) -> str:
    spread = result["spread"]
    lines = [
        f"policy {result['policy']}, scenario {result['scenario']}, {result['episodes']} episodes, "
        f"dt {result['dt']}, seed {result['seed']}",
        f"arrival time T (mean) {result['arrival_time']:.4f}, "
        f"minimum common time (mean) {result['min_common_time']:.4f}",
        f"{'metric':<18}{'mean':>12}{'std':>12}{'min':>12}{'max':>12}",
    ]
    for key in ("formation_error", "heading_rmse", "shape_error", "arrival_spread", "collisions"):
        s = spread[key]
        cells = ["n/a" if s[k] is None else f"{s[k]:.3e}" for k in ("mean", "std", "min", "max")]
        lines.append(f"{key:<18}" + "".join(f"{c:>12}" for c in cells))
    for key in ("success_rate", "collision_free_rate", "safe_success_rate"):
        lines.append(f"{key:<18}{result[key]:>12.3f}")
    graded = "  ".join(f"{tol}: {rate:.3f}" for tol, rate in result["success_rates"].items())
    lines.append(f"success within tol turning radii and tol rad, by tol: {graded}")
    safe = "  ".join(f"{tol}: {rate:.3f}" for tol, rate in result["safe_success_rates"].items())
    lines.append(f"the same without a contact (safe success), by tol: {safe}")
    if "safety_filter" in result:
        share = result["filter_override_share"]
        lines.append(f"flown through {result['safety_filter']}: it overrode {share:.2%} of the commands")
    return "\n".join(lines)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from .baselines.evaluation import evaluate, json_ready

    policy, observe = _policy(args)
    kwargs = dict(arrival_time=args.arrival_time, **observe, **_fleet(args))
    shielded = None
    given = [f"--filter-{k}" for k in ("horizon", "clearance") if getattr(args, f"filter_{k}") is not None]
    if given and not args.safety_filter:
        raise UsageError(f"{' and '.join(given)} set the safety filter: give --safety-filter too")
    if args.safety_filter:
        from .baselines.policies import make_policy
        from .baselines.safety import FilteredPolicy, SafetyFilter

        flown = make_policy(policy, seed=args.seed) if isinstance(policy, str) else policy
        shield = SafetyFilter(
            horizon=HORIZON if args.filter_horizon is None else args.filter_horizon,
            clearance=CLEARANCE if args.filter_clearance is None else args.filter_clearance,
        )
        policy = shielded = FilteredPolicy(flown, shield)
    result = evaluate(policy, episodes=args.episodes, seed=args.seed, progress=True, **kwargs)
    if shielded is not None:
        result["safety_filter"] = repr(shielded.safety_filter)
        result["filter_override_share"] = shielded.overrides / max(shielded.commands, 1)
    if args.json:
        result.pop("per_episode")
        print(json.dumps(json_ready(result), allow_nan=False))
    else:
        print(_table(result))
    return 0


BASELINES = ("oracle", "shortest", "random")


def _policy_name(text: str) -> str:
    if text in BASELINES or text.endswith(".zip"):
        return text
    raise argparse.ArgumentTypeError(f"a baseline ({', '.join(BASELINES)}) or a policy file FILE.zip; got {text!r}")


def _policy(args) -> Tuple[Any, Dict[str, Any]]:
    """The policy of ``--policy`` and the env arguments it observes with: a baseline at
    ``--dt``, or a policy file (``save_policy``) with its own observation arguments and,
    unless ``--dt`` is given, its training step."""
    if args.policy in BASELINES:
        return args.policy, {"dt": args.dt if args.dt is not None else args.dt_default}
    from .integrations.sb3 import load_policy, observed_with

    try:
        policy = load_policy(args.policy)
    except ImportError as exc:
        raise UsageError(str(exc)) from None
    observe = observed_with(policy)
    if args.dt is not None:
        observe["dt"] = args.dt
    return policy, observe


def _fleet(args) -> dict:
    """``scenario``, ``n_agents`` and ``formation``: the paper's fixed six, a protocol suite
    (``random-6``: its vehicles and formation), or ``random`` with the options."""
    if args.scenario in FLEET_SUITES:
        suite = dict(SUITES[args.scenario])
        if args.n_agents is not None and args.n_agents != suite["n_agents"]:
            raise UsageError(
                f"--scenario {args.scenario} has {suite['n_agents']} vehicles; --n-agents is {args.n_agents}"
            )
        if args.formation is not None:
            suite["formation"] = args.formation
        return suite if args.start_region is None else {**suite, "start_region": tuple(args.start_region)}
    if args.scenario.startswith("paper-"):
        named = ("n_agents", "formation", "start_region")
        given = [f"--{k.replace('_', '-')}" for k in named if getattr(args, k) is not None]
        if given:
            raise UsageError(
                f"{' and '.join(given)} {'go' if len(given) > 1 else 'goes'} with a random scenario; "
                f"{args.scenario} has the paper's "
                "6 vehicles in the triangle formation"
            )
        return {"scenario": args.scenario}
    fleet = {"scenario": args.scenario, "n_agents": args.n_agents or 6, "formation": args.formation or "triangle"}
    return fleet if args.start_region is None else {**fleet, "start_region": tuple(args.start_region)}


def _pose(values, name):
    if values is None:
        raise UsageError(f"--{name} X Y THETA is required")
    return tuple(values)


PLOT_FORMATS = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def _plot_target(name: str) -> str:
    """The file ``--plot`` writes: ``name``, or ``name.png`` without a suffix (as matplotlib
    would write it); refused before anything is planned if it cannot be written."""
    if not name.strip():
        raise UsageError("--plot needs a file name, such as path.png; got an empty one")
    if os.path.isdir(name):
        raise UsageError(f"--plot {name!r} is a folder; give a file name, such as {os.path.join(name, 'path.png')}")
    suffix = os.path.splitext(name)[1].lower()
    if not suffix:
        name, suffix = name + ".png", ".png"
    if suffix not in PLOT_FORMATS:
        raise UsageError(f"--plot {name!r}: the picture must be one of {', '.join(PLOT_FORMATS)}")
    _check_folder("--plot", name, os.path.dirname(os.path.abspath(name)))
    return name


def _check_folder(option: str, name: str, folder: str) -> None:
    """Refuses, before any work, an output whose folder is missing, is a file or cannot be written."""
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise UsageError(f"{option} {name!r}: {folder!r} is a file, not a folder")
    if not os.path.isdir(folder):
        raise UsageError(f"{option} {name!r}: the folder {folder!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise UsageError(f"{option} {name!r}: the folder {folder!r} is not writable")


def cmd_plan(args: argparse.Namespace) -> int:
    start, goal = _pose(args.start, "start"), _pose(args.goal, "goal")
    plot = _plot_target(args.plot) if args.plot is not None else None
    path = elongate(start, goal, args.length, args.radius)
    if plot:
        from .figures import plot_path

        plot_path(path, plot, goal)
    if args.json:
        print(json.dumps(path.to_dict()))
    else:
        word = path.word or "(empty: no segment, the start is the goal)"
        print(f"path {word} of length {path.length:.12g} (radius {path.radius:g})")
        for seg in path.segments:
            radius = "" if seg.kind == "S" else f"  radius {seg.radius:g}"
            print(f"  {seg.kind}  {seg.length:.12g}{radius}")
        if plot:
            print(f"wrote {plot}")
    return 0


def cmd_feasible(args: argparse.Namespace) -> int:
    fs = feasible_lengths(_pose(args.start, "start"), _pose(args.goal, "goal"), args.radius)
    if args.json:
        print(
            json.dumps(
                {
                    "lm": fs.lm,
                    "l1": None if fs.l1 == math.inf else fs.l1,
                    "l2": None if fs.l2 == math.inf else fs.l2,
                    "region": fs.region,
                    "intervals": [[lo, None if hi == math.inf else hi] for lo, hi in fs.intervals],
                }
            )
        )
    else:
        spans = " U ".join(f"[{lo:.12g}, {'inf' if hi == math.inf else f'{hi:.12g}'}]" for lo, hi in fs.intervals)
        print(f"region {fs.region}: lm = {fs.lm:.12g}, l1 = {fs.l1:.12g}, l2 = {fs.l2:.12g}")
        print(f"feasible lengths: {spans}")
    return 0


def cmd_demonstrations(args: argparse.Namespace) -> int:
    from .baselines.demonstrations import record, write_minari

    policy, observe = _policy(args)  # a policy file observes as it was trained to
    kwargs = dict(
        arrival_time=args.arrival_time,
        n_neighbours=args.n_neighbours,
        reward=args.reward,
        feasibility_features=not args.no_feasibility_features,
        **{**_fleet(args), **observe},
    )
    name = os.path.splitext(os.path.basename(args.policy))[0]
    dataset_id = args.dataset_id or f"dubins_env/{args.scenario}-{name}-v0"
    target = os.path.join(os.path.abspath(args.out), *dataset_id.split("/"))
    if os.path.exists(target):
        raise UsageError(f"{target} exists: remove it or give another --dataset-id")
    from .formation_v0 import parallel_env

    parallel_env(**kwargs).close()  # bad arguments are refused before any episode flies
    episodes = record(policy, episodes=args.episodes, seed=args.seed, progress=True, **kwargs)
    dataset = write_minari(episodes, args.out, dataset_id, kwargs, algorithm_name=name)
    print(
        f"wrote {target}: {dataset.total_episodes} vehicle episodes ({args.episodes} fleet episodes), "
        f"{dataset.total_steps} steps"
    )
    return 0


def cmd_render(args: argparse.Namespace) -> int:

    from . import formation_v0
    from .baselines.policies import make_policy

    out = args.out
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".gif", ".png"):
        raise UsageError(f"--out must end in .gif (an animation) or .png (numbered frames); got {out!r}")
    policy, observe = _policy(args)
    args.dt = observe["dt"]
    kwargs = dict(arrival_time=args.arrival_time, render_mode="rgb_array", **observe, **_fleet(args))
    try:
        from PIL import Image
    except ImportError:
        raise UsageError(
            "render needs Pillow (it comes with the render extra): pip install 'dubins-env[render]'"
        ) from None
    env = formation_v0.parallel_env(**kwargs)
    if isinstance(policy, str):
        policy = make_policy(policy, seed=args.seed)
    obs, _ = env.reset(seed=args.seed)
    frames = -(-len(env.remaining_durations()) // args.every) + 1
    if ext == ".gif" and frames > MAX_GIF_FRAMES:
        raise UsageError(
            f"the GIF would have {frames} frames (at most {MAX_GIF_FRAMES}, which the writer keeps in "
            f"memory): raise --every to {-(-frames * args.every // MAX_GIF_FRAMES)} or more, or write "
            ".png frames, which are written one at a time"
        )
    frame_ms = int(1000 * args.dt * args.every)
    if ext == ".gif" and frame_ms > MAX_GIF_FRAME_MS:
        raise UsageError(
            f"each GIF frame would last {frame_ms / 1000:g} s (--dt {args.dt:g} x --every {args.every}); a GIF "
            f"frame lasts at most {MAX_GIF_FRAME_MS / 1000:g} s: lower --every, or write .png frames"
        )
    stem = out[:-4]
    folder, base = os.path.split(os.path.abspath(stem))
    _check_folder("--out", out, folder)
    # frames go to a fresh folder beside the output and are moved into place only when all are
    # written: an interrupted or failed run leaves no partial set and no earlier frame changed
    work = tempfile.mkdtemp(prefix=f".{base}-frames-", dir=folder)
    try:
        written, info = _render_frames(env, policy, obs, args, ext, Image, work)
        if ext == ".gif":
            os.replace(os.path.join(work, "out.gif"), out)
            print(f"wrote {out} ({written} frames)")
        else:
            stale = _frames_of(folder, base)
            for name in stale:
                os.remove(os.path.join(folder, name))
            for k in range(written):
                os.replace(os.path.join(work, f"{k:04d}.png"), f"{stem}_{k:04d}.png")
            gone = [n for n in stale if n not in {f"{base}_{k:04d}.png" for k in range(written)}]
            removed = f"; removed {len(gone)} frames of an earlier run beyond these" if gone else ""
            print(f"wrote {written} frames {stem}_0000.png ... {stem}_{written - 1:04d}.png{removed}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"formation error {info['formation_error']:.3e} at T = {info['arrival_time']:.4f}")
    return 0


def _frames_of(folder: str, base: str) -> List[str]:
    """The numbered frames ``base_NNNN.png`` in ``folder`` (an earlier run's, before a new one)."""
    pattern = re.compile(re.escape(base) + r"_\d{4,}\.png")
    return sorted(name for name in os.listdir(folder) if pattern.fullmatch(name))


def _render_frames(
    env: Any, policy: Any, obs: Any, args: argparse.Namespace, ext: str, image_type: Any, work: str
) -> Tuple[int, Dict[str, Any]]:
    """Fly one episode and write its frames into ``work`` (``NNNN.png``, or ``out.gif``):
    their count and the last step's info."""
    import numpy as np

    kept = []  # GIF frames, palette-compressed (one byte a pixel); PNG frames go to disk at once
    written = 0

    def keep(frame: Any) -> None:
        nonlocal written
        image = image_type.fromarray(np.asarray(frame))
        if ext == ".gif":
            kept.append(image.convert("P", palette=image_type.Palette.ADAPTIVE))
        else:
            image.save(os.path.join(work, f"{written:04d}.png"))
        written += 1

    policy.reset(env)
    plans = getattr(policy, "plans", None)
    if plans:  # the oracle's paths, drawn under the vehicles
        env.set_planned_paths(plans)
    keep(env.render())
    step = 0
    while env.agents:
        obs, _, _, _, infos = env.step(policy.act(env, obs))
        step += 1
        if step % args.every == 0 or not env.agents:
            keep(env.render())
    if ext == ".gif":
        duration = int(1000 * args.dt * args.every)
        kept[0].save(os.path.join(work, "out.gif"), save_all=True, append_images=kept[1:], duration=duration, loop=0)
    return written, next(iter(infos.values()))


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="dubins-env", description="Exact planning and environments for Dubins fleets.")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"dubins-env {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("paper", help="reproduce the elongation paper's Table 4, minimum times and figures")
    p.add_argument("--out-dir", default="out", help="where the figures go")
    p.add_argument("--no-figures", action="store_true", help="print the tables only")
    p.set_defaults(run=cmd_paper)

    def episode_args(q, policy_default="oracle", scenario_default="paper-A", dt_default=0.05, arrival_default="min"):
        q.add_argument(
            "--policy",
            type=_policy_name,
            default=policy_default,
            metavar="{oracle,shortest,random,FILE.zip}",
            help="the baseline that flies, or a policy file saved by dubins_env.integrations.sb3.save_policy",
        )
        q.add_argument(
            "--scenario",
            choices=SCENARIOS + FLEET_SUITES,
            default=scenario_default,
            help="start configurations (random-3, random-6, random-12: the protocol's random fleets)",
        )
        q.add_argument(
            "--dt",
            type=checks.positive_float_option,
            default=None,
            help=f"step duration (default: {dt_default} for a baseline, a policy file's own for a file)",
        )
        q.set_defaults(dt_default=dt_default)
        q.add_argument("--seed", type=checks.count_option, default=0, help="episode k is reset with seed + k")
        q.add_argument(
            "--n-agents",
            type=checks.positive_int_option,
            default=None,
            help="vehicles, with --scenario random only (6 when not given)",
        )
        q.add_argument(
            "--formation",
            choices=("triangle", "line", "wedge", "circle", "grid"),
            default=None,
            help="slots, with --scenario random only (triangle when not given)",
        )
        q.add_argument(
            "--start-region",
            type=float,
            nargs=4,
            metavar=("XMIN", "XMAX", "YMIN", "YMAX"),
            default=None,
            help="where random starts are drawn (default (-5, 5, -5, 5), grown to hold a fleet of more than 42)",
        )
        q.add_argument(
            "--arrival-time",
            choices=("min", "separated"),
            default=arrival_default,
            help="T: the collision-blind minimum, or the earliest of a plan that keeps the vehicles apart",
        )

    p = sub.add_parser("evaluate", help="run episodes of formation_v0 with a baseline policy and score them")
    episode_args(p)
    p.add_argument("--episodes", type=checks.positive_int_option, default=10, help="episodes to score")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--safety-filter",
        action="store_true",
        help="fly the policy through dubins_env.baselines.safety.SafetyFilter (it overrides the turns that "
        "would bring two vehicles near within the horizon)",
    )
    p.add_argument(
        "--filter-horizon",
        type=checks.positive_float_option,
        default=None,
        help=f"its horizon (time units; default {HORIZON:g})",
    )
    p.add_argument(
        "--filter-clearance",
        type=checks.positive_float_option,
        default=None,
        help=f"the distance it keeps between centres (distance units; default {CLEARANCE:g})",
    )
    p.set_defaults(run=cmd_evaluate)

    def pose_args(q):
        q.add_argument(
            "--start", type=float, nargs=3, metavar=("X", "Y", "THETA"), required=True, help="start pose (radians)"
        )
        q.add_argument(
            "--goal", type=float, nargs=3, metavar=("X", "Y", "THETA"), required=True, help="goal pose (radians)"
        )
        q.add_argument("--radius", type=checks.positive_float_option, default=1.0, help="minimum turning radius")
        q.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("plan", help="a path of exactly --length between two poses")
    pose_args(p)
    p.add_argument("--length", type=float, required=True, help="the exact path length wanted")
    p.add_argument("--plot", metavar="FILE", help="save a picture of the path (needs matplotlib)")
    p.set_defaults(run=cmd_plan)

    p = sub.add_parser("feasible", help="the feasible path lengths between two poses")
    pose_args(p)
    p.set_defaults(run=cmd_feasible)

    p = sub.add_parser("render", help="render an episode to a GIF (or numbered PNG frames)")
    episode_args(p)
    p.add_argument("--out", required=True, metavar="FILE.gif", help="a .gif animation or .png frames")
    p.add_argument("--every", type=checks.positive_int_option, default=2, help="keep every n-th frame")
    p.set_defaults(run=cmd_render)

    p = sub.add_parser(
        "demonstrations", help="record episodes of a baseline as a Minari dataset, one episode per vehicle"
    )
    episode_args(p, scenario_default="random-6", dt_default=0.1, arrival_default="separated")
    p.add_argument("--episodes", type=checks.positive_int_option, default=100, help="fleet episodes to record")
    p.add_argument("--out", required=True, metavar="DIR", help="the datasets folder (Minari's MINARI_DATASETS_PATH)")
    p.add_argument("--dataset-id", default=None, help="the dataset's id (default: dubins_env/SCENARIO-POLICY-v0)")
    p.add_argument("--n-neighbours", type=checks.count_option, default=2, help="neighbours each vehicle observes")
    p.add_argument("--reward", choices=("sparse", "shaped"), default="shaped", help="the reward recorded")
    p.add_argument(
        "--no-feasibility-features", action="store_true", help="observations without the three feasibility numbers"
    )
    p.set_defaults(run=cmd_demonstrations)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        code = args.run(args)
        sys.stdout.flush()  # a closed pipe is met here, inside the handlers, not at exit
        return code
    except UsageError as exc:
        print(f"dubins-env: error: {exc}", file=sys.stderr)
        return 2
    except InfeasibleLengthError as exc:
        print(f"dubins-env: infeasible: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # bad input reaches the user as one line
        print(f"dubins-env: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (``| head -1``): nothing more to say, not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the interpreter's last flush finds no pipe
        return 0
    except KeyboardInterrupt:  # Ctrl-C: what was being written is not left half-done
        print("dubins-env: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # an output that cannot be written
        print(f"dubins-env: error: cannot write {exc.filename or 'the output'}: {exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
