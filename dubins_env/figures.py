"""matplotlib figures: the paper's cooperative paths, and a single planned path."""

from __future__ import annotations

import math
from typing import Optional, Sequence

from planners import Path, schedule_arrival, shortest_path
from planners.paper import CASES, RADIUS, goals


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise ValueError("figures need matplotlib: pip install 'dubins-env[render]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _arrow(ax, pose, color, size=0.45):
    x, y, th = pose
    ax.annotate("", xy=(x + size * math.cos(th), y + size * math.sin(th)), xytext=(x, y),
                arrowprops=dict(arrowstyle="-|>", color=color, lw=1.5))


def plot_paper_case(case: str, out: str) -> float:
    """The paper's last figure for case ``"A"``, ``"B"`` or ``"C"``: elongated paths solid,
    shortest paths dashed, all six UAVs arriving at the minimum common time. Returns it."""
    plt = _pyplot()
    starts, slots = CASES[case], goals()
    plan = schedule_arrival(starts, slots, radii=RADIUS)
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    colors = plt.get_cmap("tab10")
    for i, (start, slot, path) in enumerate(zip(starts, slots, plan.paths)):
        c = colors(i)
        base = shortest_path(start, slot, RADIUS).sample(0.02)
        ax.plot(base[:, 0], base[:, 1], "--", color=c, lw=1.0, alpha=0.8)
        pts = path.sample(0.02)
        ax.plot(pts[:, 0], pts[:, 1], "-", color=c, lw=1.6, label=f"UAV {i + 1}: {path.word}")
        _arrow(ax, start, c)
        ax.plot(slot[0], slot[1], "o", color=c, ms=5)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title(f"Case {case}: simultaneous arrival at t = {plan.arrival_time:.4f} (dashed: shortest paths)")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return plan.arrival_time


def plot_path(path: Path, out: str, goal: Optional[Sequence[float]] = None, title: Optional[str] = None) -> None:
    """One path with its start (and goal) pose."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 5.0))
    pts = path.sample(0.01 * max(path.radius, 0.1))
    ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:blue", lw=1.8)
    _arrow(ax, path.start, "tab:green", 0.4 * path.radius)
    _arrow(ax, goal if goal is not None else path.end, "tab:red", 0.4 * path.radius)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title(title or f"{path.word}, length {path.length:.6g}")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
