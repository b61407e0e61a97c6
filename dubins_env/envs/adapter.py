"""What every single-environment adapter shares: read-only state, episode start, rendering."""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np
from gymnasium import logger

from planners import Path

from .. import checks
from ..task.config import TaskConfig
from ..task.formation_task import FormationTask
from .rendering import Renderer

RENDER_MODES = ["human", "rgb_array"]
RESET_OPTIONS = ("starts", "slots", "arrival_time")


def check_render_mode(render_mode: Optional[str]) -> Optional[str]:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode must be None or one of {RENDER_MODES}; got {render_mode!r}")
    return render_mode


def readonly(arr: np.ndarray) -> np.ndarray:
    """A read-only view: baselines may look at the state, not change it."""
    view = arr.view()
    view.flags.writeable = False
    return view


class SingleEnvAdapter:
    """Mixin over ``self.task`` (a one-env :class:`FormationTask`) and ``self._renderer``.

    Exposes the read-only state that baselines and tests use: ``poses`` (N, 3), ``slots``
    (N, 3), ``speeds``, ``radii`` (N,), ``dt``, ``time``, ``arrival_time``,
    ``min_common_time``.
    """

    task: FormationTask
    config: TaskConfig
    render_mode: Optional[str]
    render_fps = 20

    def _setup(self, render_mode: Optional[str], config: TaskConfig) -> None:
        self.render_mode = check_render_mode(render_mode)
        self.config = config
        self.task = FormationTask(config, num_envs=1)
        self._renderer = Renderer(render_mode, self.render_fps) if render_mode else None

    @property
    def poses(self) -> np.ndarray:
        return readonly(self.task.fleet.poses[0])

    @property
    def slots(self) -> np.ndarray:
        return readonly(self.task.fleet.slots[0])

    @property
    def speeds(self) -> np.ndarray:
        return readonly(self.task.fleet.speeds[0])

    @property
    def radii(self) -> np.ndarray:
        return readonly(self.task.fleet.radii[0])

    @property
    def dt(self) -> float:
        return self.config.dt

    @property
    def time(self) -> float:
        return float(self.task.fleet.time[0])

    @property
    def arrival_time(self) -> float:
        return float(self.task.fleet.arrival_time[0])

    def remaining_durations(self) -> np.ndarray:
        """The durations of the steps left in the episode, as the env will fly them."""
        return self.task.fleet.remaining_durations(0)

    @property
    def separated_plan(self) -> Any:
        """The :class:`planners.Schedule` this episode's ``T`` came from with
        ``arrival_time="separated"`` (paths kept apart, or as far apart as found), else None."""
        return self.task.plans[0]

    @property
    def min_common_time(self) -> float:
        return float(self.task.min_common_time[0])

    def _atomically(self, body):
        """``body()``, which seeds and begins an episode; when it raises, the generator (the
        object and its state) is put back, so a refused reset changes nothing, not even the
        episodes after it (a seed given with bad options used to be applied all the same)."""
        saved, saved_seed = self._np_random, getattr(self, "_np_random_seed", None)
        state = None if saved is None else saved.bit_generator.state
        try:
            return body()
        except BaseException:
            self._np_random, self._np_random_seed = saved, saved_seed
            if saved is not None:
                saved.bit_generator.state = state
            raise

    def _begin(
        self, rng: np.random.Generator, options: Optional[Dict[str, Any]], known=RESET_OPTIONS, **overrides
    ) -> None:
        """Reset the task from ``options`` (keys in ``known``) or ``overrides``; set up the view."""
        options = checks.options(options, f"keys {', '.join(known) or 'none'}")
        given = {k: options.pop(k) for k in known if k in options}
        if options:  # other keys are not ours (API checkers pass some): say so, do not fail
            logger.warn(f"reset ignores unknown options {sorted(options)}; known: {', '.join(known)}")
        given.update(overrides)
        self.task.reset(0, rng, **given)
        if self._renderer is not None:
            f = self.task.fleet
            self._renderer.start_episode(f.poses[0], f.slots[0], self.config.obstacles, float(self.config.radii.max()))
        if self.render_mode == "human":
            self.render()

    def _after_step(self) -> None:
        if self._renderer is not None:
            self._renderer.record(self.task.fleet.poses[0])
        if self.render_mode == "human":
            self.render()

    def set_planned_paths(self, paths: Dict[int, Any]) -> None:
        """Show planned paths (vehicle index -> ``planners.Path``) in renders. Refuses other
        keys and values with a ``ValueError``, rendering or not."""
        if not isinstance(paths, dict):
            raise ValueError(f"paths must be a dict from vehicle index to planners.Path; got {type(paths).__name__}")
        n = self.config.n_agents
        for key, path in paths.items():
            if not (checks.is_integer(key) and 0 <= key < n):
                raise ValueError(f"paths must be keyed by vehicle index 0 to {n - 1}; got {key!r}")
            if not isinstance(path, Path):
                raise ValueError(f"the path of vehicle {key} must be a planners.Path; got {type(path).__name__}")
        if self._renderer is not None:
            self._renderer.set_planned_paths(paths)

    def render(self) -> Optional[np.ndarray]:
        if self._renderer is None:
            return None
        f = self.task.fleet
        return self._renderer.draw(
            f.poses[0],
            f.slots[0],
            self.config.obstacles,
            self.config.collision_radius,
            float(f.time[0]),
            float(f.arrival_time[0] - f.time[0]),
            f"collisions = {int(self.task.collisions.counts[0])}",
        )

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
