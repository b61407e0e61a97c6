"""The curves of training runs scored along the way: contacts an episode, success and safe
success at a tolerance, against the vehicle-steps each run trained.

    pip install ".[render]"
    python benchmarks/plot_runs.py docs/results/proximity-ft-seed0.json \\
        docs/results/vector-ppo-24m-seed0.json --labels "cost for coming near" control \\
        --out docs/contact_runs.png

Each file is a ``results.json`` of ``benchmarks/penalty_curriculum.py`` (its ``rows``: one
evaluation each, on the protocol's random-6 episodes at the separated arrival time). A run
that started from a policy file starts at that policy's row; a run from scratch at its
first evaluation. ``A.json,B.json`` is one run in two parts, B started from A's policy: B's
steps follow A's. ``--tolerance`` picks the success columns (0.5, 0.25 or 0.1; default 0.25).
"""

from __future__ import annotations

import argparse
import json
import os

TOLERANCES = ("0.5", "0.25", "0.1")


def curves(path: str, tolerance: str = "0.25") -> dict:
    """The rows of one results file (or of ``A.json,B.json``, a run and its continuation) as
    columns: ``vehicle_steps``, ``collisions``, ``success`` and ``safe_success`` at ``tolerance``."""
    rows: list = []
    for part in path.split(","):
        with open(part) as fh:
            record = json.load(fh)
        more = record.get("rows")
        if not more:
            raise ValueError(f"{part} has no rows of evaluations (a penalty_curriculum.py results.json has)")
        if rows:  # a continuation: its first row is the policy it started from, the last row so far
            if more[0]["vehicle_steps"] != 0:
                raise ValueError(f"{part} does not start from a policy file's row, so it continues no run")
            done = rows[-1]["vehicle_steps"]
            more = [dict(row, vehicle_steps=done + row["vehicle_steps"]) for row in more[1:]]
        rows += more
    return {
        "vehicle_steps": [row["vehicle_steps"] for row in rows],
        "collisions": [row["collisions"] for row in rows],
        "success": [row["success_rates"][tolerance] for row in rows],
        "safe_success": [row["safe_success_rates"][tolerance] for row in rows],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", nargs="+", help="penalty_curriculum.py results.json files")
    parser.add_argument("--labels", nargs="+", default=None, help="one a file (default: the file names)")
    parser.add_argument("--tolerance", choices=TOLERANCES, default="0.25")
    parser.add_argument("--out", default="out/runs.png")
    args = parser.parse_args()
    labels = args.labels or [os.path.splitext(os.path.basename(path))[0] for path in args.files]
    if len(labels) != len(args.files):
        parser.error(f"{len(args.files)} files and {len(labels)} labels: give one label a file")
    runs = [curves(path, args.tolerance) for path in args.files]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    panels = (
        ("collisions", "contacts an episode"),
        ("success", f"success at {args.tolerance}"),
        ("safe_success", f"safe success at {args.tolerance}"),
    )
    for run, label in zip(runs, labels):
        steps = [s / 1e6 for s in run["vehicle_steps"]]
        for ax, (key, _) in zip(axes, panels):
            ax.plot(steps, run[key], "o-", ms=3, label=label)
    for ax, (_, title) in zip(axes, panels):
        ax.set_xlabel("vehicle-steps trained (millions)")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
    axes[2].axhline(0.40, color="k", ls="--", lw=1, label="target 0.40")
    axes[2].legend(fontsize=7)
    fig.suptitle("random-6 at the separated arrival time, the protocol's 20 episodes at each evaluation")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=100)
    plt.close(fig)
    print(args.out)


if __name__ == "__main__":
    main()
