"""pygame drawing of one environment: vehicles, slots, trails, obstacles, planned paths.

pygame is imported only when a frame is first drawn. ``"rgb_array"`` draws on an
off-screen surface and needs no display; ``"human"`` opens a window (on a machine without
a screen, set ``SDL_VIDEODRIVER=dummy``).
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, Dict, Optional, Sequence

import numpy as np

COLORS = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
]


class Renderer:
    """Draws frames of one environment of a :class:`~dubins_env.task.formation_task.FormationTask`."""

    def __init__(self, mode: str, fps: int, size: int = 640, trail_length: int = 400):
        self.mode, self.fps, self.size = mode, fps, size
        self.trails: list = []
        self.trail_length = trail_length
        self.planned: Dict[int, np.ndarray] = {}
        self._bounds = (-1.0, 1.0, -1.0, 1.0)
        self._points: list = [np.zeros((1, 2))]
        self._margin = 2.0
        self._screen: Any = None  # pygame objects, made at the first draw
        self._clock: Any = None
        self._font: Any = None

    def _fit(self, points: Sequence[np.ndarray], margin: float) -> None:
        allp = np.vstack(points)
        lo, hi = allp.min(axis=0) - margin, allp.max(axis=0) + margin
        span = max(hi - lo)
        centre = (lo + hi) / 2
        self._bounds = (centre[0] - span / 2, centre[0] + span / 2, centre[1] - span / 2, centre[1] + span / 2)

    def start_episode(
        self, poses: np.ndarray, slots: np.ndarray, obstacles: Sequence[np.ndarray], radius: float
    ) -> None:
        """Fit the view to starts, slots and obstacles (plus two turning radii); clear trails and plans."""
        self._margin = 2.0 * radius
        self._points = [poses[:, :2], slots[:, :2]] + [np.asarray(o) for o in obstacles]
        self._fit(self._points, self._margin)
        self.trails = [deque([tuple(p[:2])], maxlen=self.trail_length) for p in poses]
        self.planned = {}

    def record(self, poses: np.ndarray) -> None:
        for trail, p in zip(self.trails, poses):
            trail.append((float(p[0]), float(p[1])))

    def set_planned_paths(self, paths: Dict[int, Any], step: float = 0.05) -> None:
        """Draw these planned paths (vehicle index -> planners.Path) as thin lines; the view
        grows to hold them."""
        self.planned = {i: p.sample(step)[:, :2] for i, p in paths.items()}
        if self.planned:
            self._fit(self._points + list(self.planned.values()), 0.5 * self._margin)

    def _to_screen(self, x: float, y: float):
        x0, x1, y0, y1 = self._bounds
        s = self.size
        return int((x - x0) / (x1 - x0) * s), int(s - (y - y0) / (y1 - y0) * s)

    def _marker(self, pose, scale: float):
        x, y, th = pose
        pts = [(1.0, 0.0), (-0.6, 0.5), (-0.3, 0.0), (-0.6, -0.5)]
        c, s = math.cos(th), math.sin(th)
        return [self._to_screen(x + scale * (c * a - s * b), y + scale * (s * a + c * b)) for a, b in pts]

    def draw(
        self,
        poses: np.ndarray,
        slots: np.ndarray,
        obstacles: Sequence[np.ndarray],
        collision_radius: float,
        time: float,
        time_to_go: float,
        text: Optional[str] = None,
    ) -> Optional[np.ndarray]:
        import pygame  # lazy: only rendering needs it

        if self._screen is None:
            if self.mode == "human":
                pygame.display.init()
                self._screen = pygame.display.set_mode((self.size, self.size))
                pygame.display.set_caption("dubins-env")
                self._clock = pygame.time.Clock()
            else:
                self._screen = pygame.Surface((self.size, self.size))
            pygame.font.init()
            self._font = pygame.font.Font(None, 20)
        surf = self._screen
        surf.fill((255, 255, 255))
        x0, x1 = self._bounds[0], self._bounds[1]
        scale = 0.35 * (x1 - x0) / 20.0 + 0.15
        for poly in obstacles:
            pygame.draw.polygon(surf, (120, 120, 120), [self._to_screen(*v) for v in poly])
        for path in self.planned.values():
            pts = [self._to_screen(*p) for p in path]
            if len(pts) > 1:
                pygame.draw.lines(surf, (200, 200, 200), False, pts, 1)
        for i, trail in enumerate(self.trails):
            pts = [self._to_screen(*p) for p in trail]
            if len(pts) > 1:
                pygame.draw.lines(surf, COLORS[i % len(COLORS)], False, pts, 2)
        for i, slot in enumerate(slots):
            pygame.draw.polygon(surf, COLORS[i % len(COLORS)], self._marker(slot, scale), 2)
        px = self.size / (x1 - x0)
        for i, pose in enumerate(poses):
            color = COLORS[i % len(COLORS)]
            pygame.draw.polygon(surf, color, self._marker(pose, scale))
            if collision_radius > 0:
                pygame.draw.circle(
                    surf, color, self._to_screen(pose[0], pose[1]), max(1, int(collision_radius * px)), 1
                )
        label = f"t = {time:6.3f}   time to go = {time_to_go:6.3f}" + (f"   {text}" if text else "")
        surf.blit(self._font.render(label, True, (0, 0, 0)), (8, 8))
        if self.mode == "human":
            pygame.event.pump()
            pygame.display.flip()
            self._clock.tick(self.fps)
            return None
        return np.transpose(np.array(pygame.surfarray.pixels3d(surf)), (1, 0, 2)).copy()

    _PYGAME = ("_screen", "_clock", "_font")  # made at the first draw, made again after close or unpickling

    def __getstate__(self) -> Dict[str, Any]:
        # pygame's objects do not pickle: an env that has rendered pickles without them
        state = self.__dict__.copy()
        state.update(dict.fromkeys(self._PYGAME))
        return state

    def close(self) -> None:
        """Release every pygame object this renderer holds (the window too, in ``"human"``)."""
        if self._screen is not None and self.mode == "human":
            import pygame

            pygame.display.quit()
        for name in self._PYGAME:
            setattr(self, name, None)
