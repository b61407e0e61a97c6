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
    ax.annotate(
        "",
        xy=(x + size * math.cos(th), y + size * math.sin(th)),
        xytext=(x, y),
        arrowprops=dict(arrowstyle="-|>", color=color, lw=1.5),
    )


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


def plot_separation(case: str, out: str, separation: float = 0.55) -> tuple:
    """Case ``"A"``, ``"B"`` or ``"C"`` twice, side by side: the paper's paths, planned vehicle
    by vehicle, and paths of the same kind planned ``separation`` apart
    (:func:`planners.schedule_arrival`); on each, the two UAVs at the fleet's closest
    approach are drawn where and when it happens. Returns both closest distances."""
    plt = _pyplot()
    starts, slots = CASES[case], goals()
    blind = schedule_arrival(starts, slots, radii=RADIUS)
    kept = schedule_arrival(starts, slots, radii=RADIUS, separation=separation)
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 5.4), sharex=True, sharey=True)
    colors = plt.get_cmap("tab10")
    titles = (f"planned alone: T = {blind.arrival_time:.4f}", f"kept {separation:g} apart: T = {kept.arrival_time:.4f}")
    for ax, plan, title in zip(axes, (blind, kept), titles):
        for i, (start, slot, path) in enumerate(zip(starts, slots, plan.paths)):
            pts = path.sample(0.02)
            ax.plot(pts[:, 0], pts[:, 1], "-", color=colors(i), lw=1.4, label=f"UAV {i + 1}: {path.word}")
            _arrow(ax, start, colors(i))
            ax.plot(slot[0], slot[1], "o", color=colors(i), ms=5)
        near = plan.closest_approach
        for k in near.pair:  # both UAVs where they come closest, with their discs
            x, y, _ = plan.paths[k].pose_at(min(near.time * plan.speeds[k], plan.paths[k].length))
            ax.add_patch(plt.Circle((x, y), 0.5 * separation, fill=False, color="black", lw=1.2))
        ax.set_title(
            f"{title}\nclosest approach {near.distance:.3f} (UAVs {near.pair[0] + 1}, {near.pair[1] + 1}) "
            f"at t = {near.time:.2f}",
            fontsize=9,
        )
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="best")
    fig.suptitle(f"Case {case}: simultaneous arrival; circles of diameter {separation:g} at the closest approach")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return blind.min_separation, kept.min_separation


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
