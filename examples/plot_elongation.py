"""Figure: a shortest path and elongated paths of several lengths, and a feasible set with a gap.

    python examples/plot_elongation.py [--out out/elongation.png]   # the README's: --out docs/elongation.png

Left: a pair in O (every length >= lm is feasible). Middle: the paper's case B, UAV 2,
a pair in nabla-O, at lm, inside [lm, l1], at l1, at l2 and beyond. Right: that pair's
feasible set on the length axis.
"""

import argparse
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from planners import elongate, feasible_lengths, shortest_path  # noqa: E402
from planners.paper import CASES, goals  # noqa: E402


def draw_pose(ax, pose, color):
    x, y, th = pose
    ax.annotate(
        "",
        xy=(x + 0.5 * math.cos(th), y + 0.5 * math.sin(th)),
        xytext=(x, y),
        arrowprops=dict(arrowstyle="->", color=color, lw=2),
    )


def draw_paths(ax, start, goal, lengths, title):
    base = shortest_path(start, goal)
    pts = base.sample(0.02)
    ax.plot(pts[:, 0], pts[:, 1], "k--", lw=1.5, label=f"shortest {base.word}, {base.length:.3f}")
    cmap = plt.get_cmap("viridis")
    for i, s in enumerate(lengths):
        path = elongate(start, goal, s)
        pts = path.sample(0.02)
        ax.plot(
            pts[:, 0],
            pts[:, 1],
            color=cmap(i / max(1, len(lengths) - 1)),
            lw=1.2,
            label=f"length {s:.3f} ({path.word})",
        )
    draw_pose(ax, start, "tab:green")
    draw_pose(ax, goal, "tab:red")
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--out",
        default="out/elongation.png",
        help="the PNG to write (its folder is made); docs/elongation.png is the README's",
    )
    args = parser.parse_args()

    fig, axes = plt.subplots(1, 3, figsize=(17, 5.6), gridspec_kw={"width_ratios": [1, 1, 0.8]})
    start, goal = (0.0, 0.0, 0.0), (4.0, 3.0, math.pi / 2)
    lm = feasible_lengths(start, goal).lm
    draw_paths(
        axes[0],
        start,
        goal,
        [lm + d for d in (1.0, 3.0, 6.0, 10.0)],
        f"a pair in {feasible_lengths(start, goal).region}: every length >= lm",
    )

    b_start, b_goal = CASES["B"][1], goals()[1]
    fs = feasible_lengths(b_start, b_goal)
    inside = 0.5 * (fs.lm + fs.l1)
    draw_paths(axes[1], b_start, b_goal, [inside, fs.l1, fs.l2, fs.l2 + 2.0], "paper case B, UAV 2 (nabla-O)")

    ax = axes[2]
    top = fs.l2 + 4.0
    ax.hlines(0, 0, top, color="0.8", lw=1)
    ax.hlines(0, fs.lm, fs.l1, color="tab:blue", lw=8, label="feasible")
    ax.hlines(0, fs.l2, top, color="tab:blue", lw=8)
    ax.hlines(0, fs.l1, fs.l2, color="tab:red", lw=3, linestyles="dotted", label="gap: no path")
    for value, name in ((fs.lm, "lm"), (fs.l1, "l1"), (fs.l2, "l2")):
        ax.annotate(
            f"{name} = {value:.4f}",
            (value, 0),
            (value, 0.35 if name != "l1" else -0.45),
            ha="center",
            fontsize=9,
            arrowprops=dict(arrowstyle="-", color="0.4"),
        )
    ax.set_ylim(-1, 1)
    ax.set_yticks([])
    ax.set_xlabel("path length (turning radius 1)")
    ax.set_title("its feasible lengths [lm, l1] U [l2, inf)")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    if os.path.dirname(args.out):
        os.makedirs(os.path.dirname(args.out), exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
