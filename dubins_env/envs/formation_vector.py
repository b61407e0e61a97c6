"""``FormationVectorEnv``: many formation episodes stepped as one array program.

A :class:`gymnasium.vector.VectorEnv` over ``num_envs`` copies of the formation task (the
same :class:`~dubins_env.task.formation_task.FormationTask` core as ``formation_v0`` and
``Formation-v0``, not a loop over env objects). It is also the ``vector_entry_point`` of
``dubins_env/Formation-v0``, so ``gymnasium.make_vec("dubins_env/Formation-v0",
num_envs=8)`` builds it with Formation-v0's single spaces:

| | |
| --- | --- |
| ``single_observation_space`` | ``observation_layout="per_vehicle"`` (the class's default, for parameter-shared training): ``Box(-inf, inf, (N, D), float32)``, the per-vehicle observations of ``formation_v0``; ``"joint"`` (the default of ``make_vec``): ``Box(-inf, inf, (N * D,), float32)``, exactly Formation-v0's |
| ``single_action_space`` | ``Box(-1, 1, (N,), float32)`` turn commands (``action_type="discrete"``: ``MultiDiscrete([3] * N)``), as Formation-v0 |
| reward | (num_envs,) sum over the env's vehicles, as Formation-v0; per-vehicle rewards in ``info["agent_rewards"]`` (num_envs, N) |
| autoreset | ``autoreset_mode``: ``AutoresetMode.NEXT_STEP`` (default): the step after an episode ends resets that env (its action is ignored, reward 0); ``SAME_STEP``: the step in which it ends resets it, its last observation and info in ``info["final_obs"]`` and ``info["final_info"]`` (an env a masked reset left unstarted starts at the next step, as in ``NEXT_STEP``); ``DISABLED``: ``step`` refuses to run while an episode has ended, until ``reset(options={"reset_mask": mask})``. A next episode that is refused (it reaches beyond the supported scale) is drawn anew, with a warning, up to ``AUTORESET_TRIES`` times in a row; the episodes a step may need are drawn before it, so a step that raises changes nothing |
| reset | ``seed``: None, an int (env ``i`` gets ``seed + i``) or a list of ``num_envs`` ints or Nones; ``options={"reset_mask": mask}`` (bool, (num_envs,)) resets only the masked envs and leaves the others running |
| info | Formation-v0's info batched over envs, the same keys at every step, each with its ``_key`` mask (see below) |

Every key is in every info, as an array over envs (``(num_envs,)``, or ``(num_envs, N)`` per
vehicle), finite, with a boolean ``_key`` mask as Gymnasium's vector envs use them:

- running quantities, ``_key`` all True: ``time``, ``time_to_go``, ``collisions``, ``episode_end``
  (the env's episode ended in this step), ``min_common_time``, ``agent_rewards``,
  ``arrived``, ``arrival_times`` (-1.0 where not arrived), ``all_arrived``;
- episode results, ``_key`` True only where ``episode_end``: ``formation_error``,
  ``heading_rmse``, ``shape_error``, ``success``, ``position_errors``, ``heading_errors``
  (elsewhere -1.0, and False for ``success``), ``arrival_spread`` (-1.0 unless all
  arrived), and ``arrival_time`` (the episode's ``T`` everywhere; its mask marks the end,
  as before).

    from dubins_env.envs.formation_vector import FormationVectorEnv
    envs = FormationVectorEnv(num_envs=1024, n_agents=6)
    obs, info = envs.reset(seed=0)               # obs: (1024, 6, D)
    obs, rew, term, trunc, info = envs.step(envs.action_space.sample())

Resets are batched: when an env needs a new episode and has none ready, the next episodes of
up to ``PREPARE_AHEAD`` envs (those that end soonest) are drawn from their own generators
together, with one feasible-set call for all their fleets; each env still gets exactly the
episodes it would get reset by reset (a test replays them against ``formation_v0``).

Every keyword of ``formation_v0`` works here (the table below).
With ``arrival_time="separated"`` every reset of an env plans its separated paths (about
0.1 s for 6 vehicles, 0.3 s for 12; ``benchmarks/bench_separation.py``); the batched
stepping is unchanged.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np
from gymnasium import logger
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import checks
from ..task.arguments import argument_table, with_arguments
from ..task.config import TaskConfig
from ..task.formation_task import FormationTask
from .adapter import readonly

OBSERVATION_LAYOUTS = ("per_vehicle", "joint")
PREPARE_AHEAD = 256  # envs whose next episodes are prepared together (see FormationVectorEnv._next_episodes)
AUTORESET_TRIES = 20  # refused next episodes an env may draw anew in a row before its autoreset fails
# episode results (and, as before, the arrival time): their ``_key`` mask is True only where
# the episode ended in this step
MASKED_BY_FINAL = (
    "formation_error",
    "heading_rmse",
    "shape_error",
    "success",
    "position_errors",
    "heading_errors",
    "arrival_spread",
    "arrival_time",
)


def _seeds(seed, num_envs: int) -> list:
    """One seed (int or None) per env from ``seed``: None, an int, or a list of num_envs."""
    if seed is None:
        return [None] * num_envs
    if checks.is_integer(seed) and seed >= 0:
        return [int(seed) + i for i in range(num_envs)]
    if isinstance(seed, (list, tuple)) or (isinstance(seed, np.ndarray) and seed.ndim == 1):
        seeds = list(seed)
        ok = all(s is None or (checks.is_integer(s) and s >= 0) for s in seeds)
        if len(seeds) == num_envs and ok:
            return [None if s is None else int(s) for s in seeds]
    raise ValueError(
        f"seed must be None, a non-negative int or a list of num_envs={num_envs} non-negative ints or Nones; "
        f"got {seed!r}"
    )


class FormationVectorEnv(VectorEnv):
    """See the module docstring."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        n_agents: int = 6,
        observation_layout: str = "per_vehicle",
        autoreset_mode: Any = AutoresetMode.NEXT_STEP,
        render_mode: Optional[str] = None,
        **kwargs: Any,
    ):
        checks.count(num_envs, "num_envs", 1, allowed="a positive integer")
        if observation_layout not in OBSERVATION_LAYOUTS:
            raise ValueError(f"observation_layout must be one of {OBSERVATION_LAYOUTS}; got {observation_layout!r}")
        if render_mode is not None:
            raise ValueError(f"FormationVectorEnv does not render (render_mode must be None); got {render_mode!r}")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ValueError(
                f"autoreset_mode must be one of {[m.value for m in AutoresetMode]}; got {autoreset_mode!r}"
            ) from None
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.num_envs = int(num_envs)
        self.observation_layout = observation_layout
        self.config = TaskConfig.from_kwargs(
            "FormationVectorEnv",
            ("num_envs", "observation_layout", "autoreset_mode", "render_mode"),
            n_agents=n_agents,
            **kwargs,
        )
        self.task = FormationTask(self.config, num_envs=self.num_envs)
        self.single_observation_space = self.config.fleet_observation_space(
            per_vehicle=observation_layout == "per_vehicle"
        )
        self.single_action_space = self.config.fleet_action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs = [np.random.default_rng() for _ in range(self.num_envs)]
        self._ahead: Dict[int, Any] = {}  # env -> its next episode, prepared from its generator
        self._ones = np.ones(self.num_envs, dtype=bool)
        self._all = np.arange(self.num_envs)
        self.render_mode = None

    def reset(self, *, seed: Any = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Reset every env, or with ``options={"reset_mask": mask}`` only the masked ones.

        ``seed``: None (keep each env's generator), an int (env ``i`` is seeded with
        ``seed + i``) or a list of ``num_envs`` ints or Nones (with a mask, the seeds of
        envs outside it are not used). Returns the observations of every env (the unmasked
        ones as they are) and the info of the reset envs (with a mask, the others' entries
        are 0 and their ``_key`` masks False, as in Gymnasium's vector envs).
        """
        seeds = _seeds(seed, self.num_envs)
        options = checks.options(options, "or None")
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"FormationVectorEnv.reset takes only the option 'reset_mask'; got {sorted(options)}")
        if mask is None:
            mask = self._ones
        elif not (
            isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,) and mask.any()
        ):
            raise ValueError(
                f"options['reset_mask'] must be a numpy bool array of shape ({self.num_envs},) with "
                f"at least one True; got {mask!r}"
            )
        if checks.is_integer(seed):
            self.action_space.seed(int(seed))
        chosen = np.flatnonzero(mask)
        # the new generators take over only once every reset has succeeded
        fresh = {int(e): np.random.default_rng(seeds[e]) for e in chosen if seeds[e] is not None}
        self._reset_envs(chosen, fresh)
        for e, rng in fresh.items():
            self._rngs[e] = rng
        final = np.zeros(self.num_envs, dtype=bool)
        only = None if mask is self._ones else mask  # as Gymnasium: a masked reset informs of the reset envs
        return self._observe(), self._info(np.zeros((self.num_envs, self.config.n_agents)), final, only=only)

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        actions = np.asarray(actions)
        expected = (self.num_envs, self.config.n_agents)
        if actions.shape != expected:
            raise ValueError(f"actions must have shape {expected} (num_envs, n_agents); got {actions.shape}")
        commands = self.task.commands(actions)  # refuse bad actions before any env is reset or stepped
        mode = self.autoreset_mode
        if mode == AutoresetMode.DISABLED and self.task.done.any():
            raise ValueError(
                f"the episodes of envs {np.flatnonzero(self.task.done).tolist()} have ended and "
                "autoreset_mode is DISABLED: reset them first (reset(options={'reset_mask': mask}))"
            )
        # The envs whose episodes ended in the last step (or were never reset) reset now, their
        # actions ignored: NEXT_STEP's rule, and SAME_STEP's for envs a masked reset left
        # unstarted. The episodes every env may need in this step are drawn first (the only
        # part that can raise: then nothing has changed); then every env is stepped at once
        # (views of the arrays, no gathering: the ended envs' flights touch nothing but their
        # own rows, which their new episodes then overwrite); then the new episodes begin.
        resetting = np.flatnonzero(self.task.done)
        if mode == AutoresetMode.SAME_STEP:
            self._claim(np.union1d(resetting, self._may_end()), autoreset=True)
        elif mode == AutoresetMode.NEXT_STEP:
            self._claim(resetting, autoreset=True)
        rewards, terminated, truncated = self.task.step(actions, envs=self._all, commands=commands)
        if len(resetting):
            rewards[resetting], terminated[resetting], truncated[resetting] = 0.0, False, False
            self._start(resetting)
        ended = terminated | truncated
        if mode != AutoresetMode.SAME_STEP or not ended.any():
            return self._observe(), rewards.sum(axis=1), terminated, truncated, self._info(rewards, ended)
        # SAME_STEP, as Gymnasium's SyncVectorEnv: the ended envs' last observation and info go
        # into final_obs and final_info; the returned ones start their next episode
        final_obs = np.full(self.num_envs, None, dtype=object)
        last = self._observe()
        for e in np.flatnonzero(ended):
            final_obs[e] = last[e]
        final_info = self._info(rewards, ended, only=ended)
        total = rewards.sum(axis=1)
        self._start(np.flatnonzero(ended))  # drawn before the step (every env that could end)
        rewards[ended] = 0.0  # the info of a reset env is its reset info
        info = self._info(rewards, np.zeros(self.num_envs, dtype=bool))
        info.update(final_obs=final_obs, _final_obs=ended.copy(), final_info=final_info, _final_info=ended.copy())
        return self._observe(), total, terminated, truncated, info

    def reset_finished(self) -> np.ndarray:
        """Reset now the envs whose episodes ended in the last step (rather than at the next
        step, for libraries that expect same-step autoreset); returns the observations."""
        self._reset_envs(np.flatnonzero(self.task.done), autoreset=True)
        return self._observe()

    def _may_end(self) -> np.ndarray:
        """The envs whose episodes may end in the next step: at their last step, at
        ``max_cycles``, or every env when a contact ends an episode."""
        task, cfg = self.task, self.config
        if cfg.on_collision == "terminate" and cfg.collision_radius > 0.0:
            return self._all
        f = task.fleet
        soon = f.steps + 1 >= f.total_steps
        if cfg.max_cycles is not None:
            soon |= task.cycles + 1 >= cfg.max_cycles
        return np.flatnonzero(soon)

    def _reset_envs(
        self, envs: np.ndarray, fresh: Optional[Dict[int, np.random.Generator]] = None, autoreset: bool = False
    ) -> None:
        """Start new episodes in ``envs`` (:meth:`_claim`, then :meth:`_start`). A call that
        raises changes no env, no generator and nothing prepared."""
        self._claim(envs, fresh, autoreset)
        self._start(envs)

    def _claim(
        self, envs: np.ndarray, fresh: Optional[Dict[int, np.random.Generator]] = None, autoreset: bool = False
    ) -> None:
        """Have the next episode of each of ``envs`` ready (:meth:`_next_episodes`): a call
        that raises changes nothing; otherwise the generators have moved on by what was drawn,
        which is kept until those envs start."""
        self._ahead.update(self._next_episodes(envs, fresh, autoreset))

    def _start(self, envs: np.ndarray) -> None:
        """Begin in ``envs`` the episodes :meth:`_claim` has ready for them."""
        if len(envs):
            self.task.begin(envs, [self._ahead.pop(e) for e in envs.tolist()])

    def _next_episodes(
        self, envs: np.ndarray, fresh: Optional[Dict[int, np.random.Generator]] = None, autoreset: bool = False
    ) -> Dict[int, Any]:
        """The episodes drawn for ``envs`` that have none ready (env -> episode); nothing
        changes but the generators.

        An env's generator serves only its own resets, so an episode drawn from it early is
        the episode its next reset would draw. When some env has none ready and episodes are
        prepared in batches, the next episodes of up to ``PREPARE_AHEAD`` envs (those whose
        episodes end soonest) are drawn together, one feasible-set call for all of them.
        ``fresh`` gives new generators to some of ``envs`` (a reseed): their episodes come
        from those, none prepared before is used, and nothing is prepared ahead from them.
        With ``autoreset``, an episode that is refused (one that reaches beyond the supported
        scale) is drawn anew, with a warning, up to ``AUTORESET_TRIES`` times in a row. A
        call that raises changes no generator."""
        fresh = fresh or {}
        missing = [int(e) for e in envs if e in fresh or e not in self._ahead]
        if not missing:
            return {}
        task = self.task
        mine = [fresh.get(e, self._rngs[e]) for e in missing]
        if not task.prepares_in_batches:
            return dict(zip(missing, self._prepare(missing, mine, autoreset)))
        f = task.fleet
        left = f.total_steps - f.steps
        if self.config.max_cycles is not None:
            left = np.minimum(left, self.config.max_cycles - task.cycles)
        taken = np.zeros(self.num_envs, dtype=bool)
        taken[list(self._ahead)] = True
        taken[envs] = True
        others = np.flatnonzero(~taken)
        soon = others[np.argsort(left[others], kind="stable")[: max(0, PREPARE_AHEAD - len(missing))]].tolist()
        try:
            chosen = missing + soon
            episodes = task.prepare(chosen, mine + [self._rngs[e] for e in soon])
        except ValueError:  # let only an env being reset now raise, and at its own reset
            chosen = missing
            episodes = self._prepare(chosen, mine, autoreset)
        return dict(zip(chosen, episodes))

    def _prepare(self, envs: list, rngs: list, autoreset: bool) -> list:
        """:meth:`FormationTask.prepare`; with ``autoreset``, a refused episode is drawn anew
        (its generator moves past it) rather than drawn again at every step."""
        try:
            return self.task.prepare(envs, rngs)
        except ValueError:
            if not autoreset:
                raise
        saved = [rng.bit_generator.state for rng in rngs]
        try:
            return [self._redraw(e, rng) for e, rng in zip(envs, rngs)]
        except BaseException:
            for rng, state in zip(rngs, saved):
                rng.bit_generator.state = state
            raise

    def _redraw(self, env: int, rng: np.random.Generator) -> Any:
        """The next episode of ``env`` from ``rng``, drawn anew while it is refused."""
        try:  # among several envs, this one's may be fine
            return self.task.prepare([env], [rng])[0]
        except ValueError as err:
            refused = err
        for _ in range(AUTORESET_TRIES):
            logger.warn(f"env {env}: its next episode was refused ({refused}); drawing another")
            rng.random()  # move past the refused draw: the next one differs
            try:
                return self.task.prepare([env], [rng])[0]
            except ValueError as err:
                refused = err
        raise ValueError(
            f"env {env}: its next episode and the {AUTORESET_TRIES} drawn after it were refused (the last: "
            f"{refused}); change the arguments that make its episodes so (start_region, formation_spacing, "
            "speed, arrival_time, arrival_slack), or reset it with another seed"
        )

    def _observe(self) -> np.ndarray:
        obs = self.task.observe()
        return obs if self.observation_layout == "per_vehicle" else obs.reshape(self.num_envs, -1)

    def _info(self, agent_rewards: np.ndarray, final: np.ndarray, only: Optional[np.ndarray] = None) -> Dict[str, Any]:
        info: Dict[str, Any] = self.task.infos(final)
        info["agent_rewards"] = agent_rewards.copy()
        for key in list(info):
            info["_" + key] = final.copy() if key in MASKED_BY_FINAL else self._ones.copy()
        if only is not None:  # the envs in ``only`` have this info, the others zeros
            for key in list(info):
                if not key.startswith("_"):
                    info[key][~only] = 0
                    info["_" + key] &= only
        return info

    def state(self) -> np.ndarray:
        """The global state of every env, (num_envs, state_dim) float32: ``formation_v0``'s ``state()``."""
        return self.task.state()

    @property
    def poses(self) -> np.ndarray:
        """(num_envs, N, 3), read-only."""
        return readonly(self.task.fleet.poses)

    @property
    def slots(self) -> np.ndarray:
        """(num_envs, N, 3), read-only."""
        return readonly(self.task.fleet.slots)

    @property
    def arrival_time(self) -> np.ndarray:
        return self.task.fleet.arrival_time.copy()


def make_vector_env(
    num_envs: int = 1, observation_layout: str = "joint", max_episode_steps: Optional[int] = None, **kwargs: Any
) -> FormationVectorEnv:
    """The ``vector_entry_point`` of ``dubins_env/Formation-v0``: Formation-v0's single spaces
    by default (``observation_layout="per_vehicle"`` for parameter-shared training).
    ``max_episode_steps`` (which ``gymnasium.make_vec`` may pass) is the env's ``max_cycles``."""
    if max_episode_steps is not None:
        if kwargs.get("max_cycles") is not None:
            raise ValueError("give max_episode_steps or max_cycles, not both")
        kwargs["max_cycles"] = max_episode_steps
    return FormationVectorEnv(num_envs, observation_layout=observation_layout, **kwargs)


FormationVectorEnv.__doc__ = with_arguments(
    __doc__,
    argument_table(
        FormationVectorEnv.__init__,
        own={
            "num_envs": "number of envs stepped together (a positive integer)",
            "observation_layout": '``"per_vehicle"``: observations ``(num_envs, N, D)``, for parameter-shared '
            'training; ``"joint"``: ``(num_envs, N * D)``, exactly Formation-v0\'s',
            "autoreset_mode": '``AutoresetMode.NEXT_STEP`` (or ``"NextStep"``), ``AutoresetMode.SAME_STEP`` '
            '(``"SameStep"``) or ``AutoresetMode.DISABLED`` (``"Disabled"``): see autoreset above',
            "render_mode": "``None`` only: the vector env does not render (render one env, ``formation_v0``)",
        },
    ),
)
