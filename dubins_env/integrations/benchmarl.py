"""``formation_v0`` as a BenchMARL task family (the ``benchmarl`` extra); the core package never imports it.

    pip install torch==2.13.0 && pip install ".[benchmarl]"    # torch first: the CPU build

- :class:`FormationBenchmarlTask` is a BenchMARL ``Task`` enum with one task per fleet:
  ``RANDOM_6``, ``RANDOM_12``, ``PAPER_A``, ``PAPER_B``, ``PAPER_C`` (named ``random-6``,
  ... by :func:`task`). A task's config is the ``formation_v0`` keyword arguments
  (:data:`TASK_CONFIGS`) and ``normalize_observations`` (True: the vehicles' observations
  and the state go through fixed ``ObservationNorm`` transforms, see :func:`observation_statistics`);
  ``get_task(config=...)`` takes any others.
- :class:`FormationTaskClass` builds one batched :class:`~dubins_env.envs.torchrl_env.FormationTorchEnv`
  for BenchMARL's ``num_envs`` (no ``SerialEnv`` of single envs) and gives BenchMARL the
  global ``state()`` as its state spec, so MAPPO's and MASAC's centralised critics read it.
  Continuous and discrete actions are both supported (``action_type``).
- :func:`register` adds the family to BenchMARL's task registry under ``dubins_formation/<name>``.
- :class:`BenchMARLPolicy` turns a trained BenchMARL policy into a :mod:`dubins_env.baselines.policies`
  policy, so that :func:`dubins_env.baselines.evaluation.evaluate` scores it like the baselines, on
  fleets of any size when its parameters are shared.
- :func:`train` runs one BenchMARL experiment (``mappo``, ``ippo`` or ``masac``) and returns
  the experiment and its policy; ``examples/train_benchmarl.py`` is its command line.
  :class:`LearningCurve` is a callback that scores the policy with ``evaluate`` as it trains.

Tested with benchmarl 1.5.2, which needs torchrl 0.11 (``torchrl>=0.10,<0.12``): the
``benchmarl`` extra pins those, so it does not install alongside the ``clients`` extra
(torchrl 0.15); give it its own virtual environment.
"""

from __future__ import annotations

import copy
import dataclasses
import os
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np
from benchmarl.environments import Task, TaskClass
from benchmarl.experiment.callback import Callback

from ..baselines.evaluation import evaluate
from ..baselines.policies import Policy
from ..checks import count
from ..envs.torchrl_env import GROUP, FormationTorchEnv

ENV_NAME = "dubins_formation"
# every task: the RL protocol's observation layout (two neighbours, so one policy fits any N),
# the best PPO variant's reward and features, and a step cap above any episode's T / dt
COMMON = dict(
    dt=0.1,
    n_neighbours=2,
    reward="shaped",
    shaping_gamma=0.995,
    feasibility_features=True,
    max_cycles=300,
    normalize_observations=True,
)
# keys of a task config that are not formation_v0 arguments
TASK_OPTIONS = ("normalize_observations",)
STATS_ENVS, STATS_STEPS, STATS_SEED = 64, 300, 0  # the random-action rollout the normalisation is fitted on
TASK_CONFIGS: Dict[str, Dict[str, Any]] = {
    "random-6": dict(scenario="random", n_agents=6, formation="triangle", **COMMON),
    "random-12": dict(scenario="random", n_agents=12, formation="wedge", **COMMON),
    "paper-A": dict(scenario="paper-A", **COMMON),
    "paper-B": dict(scenario="paper-B", **COMMON),
    "paper-C": dict(scenario="paper-C", **COMMON),
}
ALGORITHMS = ("mappo", "ippo", "masac")


class FormationTaskClass(TaskClass):
    """The BenchMARL task class of ``formation_v0``: ``config`` is the env's keyword arguments
    and :data:`TASK_OPTIONS`, checked when the task is made (a ``ValueError`` names what is
    wrong). ``action_type`` may be left out (BenchMARL picks what the algorithm needs); if
    given, it must agree with that choice."""

    def __init__(self, name: str, config: Optional[Dict[str, Any]]):
        super().__init__(name, config)
        check_config(self.config)

    def get_env_fun(
        self, num_envs: int, continuous_actions: bool, seed: Optional[int], device: Any
    ) -> Callable[[], FormationTorchEnv]:
        config = env_kwargs(self.config)
        chosen = "continuous" if continuous_actions else "discrete"
        if config.get("action_type", chosen) != chosen:
            raise ValueError(
                f"the task's action_type is {config['action_type']!r} but BenchMARL asks for {chosen} "
                "actions (the algorithm's or prefer_continuous_actions' choice): leave action_type out "
                "of the task config or make them agree"
            )
        config["action_type"] = chosen
        return lambda: FormationTorchEnv(num_envs=num_envs, device=device, seed=seed, **config)

    def get_env_transforms(self, env: FormationTorchEnv) -> list:
        """With ``normalize_observations`` (True in every :data:`TASK_CONFIGS`; a config that
        leaves it out is not normalised): fixed ``ObservationNorm`` transforms
        of the vehicles' observations and of the global state (what the centralised critics
        read), by :func:`observation_statistics`, so the training and evaluation envs (and
        :class:`BenchMARLPolicy`) normalise alike."""
        if not self.config.get("normalize_observations", False):  # left out: raw, as BenchMARL's tasks
            return []
        import torch
        from torchrl.envs import ObservationNorm

        (obs_loc, obs_scale), (state_loc, state_scale) = observation_statistics(**env_kwargs(self.config))
        return [
            ObservationNorm(
                loc=torch.as_tensor(obs_loc),
                scale=torch.as_tensor(obs_scale),
                in_keys=[(GROUP, "observation")],
                standard_normal=True,
            ),
            ObservationNorm(
                loc=torch.as_tensor(state_loc),
                scale=torch.as_tensor(state_scale),
                in_keys=["state"],
                standard_normal=True,
            ),
        ]

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return True

    def max_steps(self, env: FormationTorchEnv) -> int:
        cycles = env.envs.config.max_cycles
        if cycles is None:
            raise ValueError(
                "a BenchMARL formation task needs max_cycles in its config (evaluation rollouts "
                "run that many steps); set it above the longest episode's T / dt"
            )
        return int(cycles)

    def has_render(self, env: FormationTorchEnv) -> bool:
        return False

    def group_map(self, env: FormationTorchEnv) -> Dict[str, List[str]]:
        return env.group_map

    def observation_spec(self, env: FormationTorchEnv):
        spec = env.full_observation_spec_unbatched.clone()
        del spec["state"]
        del spec[GROUP, "info"]
        return spec

    def info_spec(self, env: FormationTorchEnv):
        spec = env.full_observation_spec_unbatched.clone()
        del spec["state"]
        del spec[GROUP, "observation"]
        return spec

    def state_spec(self, env: FormationTorchEnv):
        from torchrl.data import Composite

        return Composite({"state": env.full_observation_spec_unbatched["state"].clone()})

    def action_spec(self, env: FormationTorchEnv):
        return env.full_action_spec_unbatched

    def action_mask_spec(self, env: FormationTorchEnv):
        return None

    @staticmethod
    def env_name() -> str:
        return ENV_NAME

    @staticmethod
    def log_info(batch) -> Dict[str, float]:
        """Mean formation error, heading RMSE, success and collisions of the episodes that ended in ``batch``."""
        info = batch.get(("next", GROUP, "info"))
        ended = info.get("episode_end")[..., 0].bool()
        if not ended.any():
            return {}
        return {
            f"collection/{GROUP}/episode/{k}": float(info.get(k)[..., 0][ended].mean())
            for k in ("formation_error", "heading_rmse", "success", "collisions")
        }


def check_config(config: Any) -> None:
    """Refuse a task config that ``formation_v0`` would not take, with a ``ValueError``."""
    from ..task.config import TaskConfig

    if not isinstance(config, dict):
        raise ValueError(f"a formation task config must be a mapping of formation_v0 arguments; got {config!r}")
    option = config.get("normalize_observations", False)
    if not isinstance(option, (bool, np.bool_)):
        raise ValueError(f"normalize_observations must be True or False; got {option!r}")
    kwargs = env_kwargs(config)
    allowed = sorted(f.name for f in dataclasses.fields(TaskConfig) if f.init) + list(TASK_OPTIONS)
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise ValueError(f"unknown formation task config keys {unknown}; allowed: {allowed}")
    TaskConfig(**kwargs)  # every value (action_type included) checked as the env checks it (ValueError)


def env_kwargs(config: Dict[str, Any]) -> Dict[str, Any]:
    """The ``formation_v0`` keyword arguments of a task config (without :data:`TASK_OPTIONS`)."""
    return {k: copy.deepcopy(v) for k, v in config.items() if k not in TASK_OPTIONS}


def observation_statistics(**kwargs: Any):
    """``((obs_loc, obs_scale), (state_loc, state_scale))``: the per-feature mean and standard
    deviation (float32) of the vehicles' observations, (D,), and of the global state, (S,),
    over ``STATS_STEPS`` steps of ``STATS_ENVS`` envs of ``formation_v0(**kwargs)`` under
    uniform random turn commands, seeded (``STATS_SEED``), so the same task always gets the
    same statistics; a feature that does not vary gets scale 1."""
    from ..envs.formation_vector import FormationVectorEnv

    kwargs = {k: v for k, v in kwargs.items() if k != "action_type"}
    key = repr(sorted(kwargs.items()))
    if key not in _STATS:
        envs = FormationVectorEnv(STATS_ENVS, **kwargs)
        obs, _ = envs.reset(seed=STATS_SEED)
        rng = np.random.default_rng(STATS_SEED)
        seen, states = [obs], [envs.state()]
        for _ in range(STATS_STEPS):
            obs = envs.step(rng.uniform(-1.0, 1.0, envs.action_space.shape))[0]
            seen.append(obs)
            states.append(envs.state())
        stats = []
        for rows in (np.concatenate(seen).reshape(-1, obs.shape[-1]), np.concatenate(states)):
            rows = rows.astype(np.float64)
            loc, scale = rows.mean(0), rows.std(0)
            scale[scale < 1e-6] = 1.0
            stats.append((loc.astype(np.float32), scale.astype(np.float32)))
        _STATS[key] = tuple(stats)
    return tuple((loc.copy(), scale.copy()) for loc, scale in _STATS[key])


_STATS: Dict[str, Any] = {}


class FormationBenchmarlTask(Task):
    """BenchMARL's enum of the formation tasks; ``get_task()`` gives the config of :data:`TASK_CONFIGS`."""

    RANDOM_6 = None
    RANDOM_12 = None
    PAPER_A = None
    PAPER_B = None
    PAPER_C = None

    @staticmethod
    def associated_class():
        return FormationTaskClass

    def get_from_yaml(self, path: Optional[str] = None) -> FormationTaskClass:
        """The task with its config from :data:`TASK_CONFIGS`, or from the yaml file at ``path``."""
        if path is None:
            return self.get_task(config=copy.deepcopy(TASK_CONFIGS[task_name(self)]))
        import yaml

        with open(path) as fh:
            config = yaml.safe_load(fh) or {}
        if not isinstance(config, dict):
            raise ValueError(f"{path} must hold a mapping of formation_v0 arguments; it holds {type(config).__name__}")
        config.pop("defaults", None)  # hydra's list, as BenchMARL's own task files have
        return self.get_task(config=config)


def task_name(member: FormationBenchmarlTask) -> str:
    """``FormationBenchmarlTask.RANDOM_6`` -> ``"random-6"``, ``PAPER_A`` -> ``"paper-A"``."""
    head, tail = member.name.split("_")
    return f"{head.lower()}-{tail if head == 'PAPER' else tail.lower()}"


def task(name: str, **overrides: Any) -> FormationTaskClass:
    """The BenchMARL task ``name`` (one of :data:`TASK_CONFIGS`), its config updated with ``overrides``."""
    members = {task_name(m): m for m in FormationBenchmarlTask.__members__.values()}
    if name not in members:
        raise ValueError(f"unknown formation task {name!r}; the tasks are {sorted(members)}")
    config = copy.deepcopy(TASK_CONFIGS[name])
    config.update(overrides)
    return members[name].get_task(config=config)


def register() -> List[str]:
    """Add the family to BenchMARL's registry (``benchmarl.environments.task_config_registry``,
    keys ``dubins_formation/random_6`` ...); returns the keys. Safe to call twice."""
    import benchmarl.environments as registry

    if FormationBenchmarlTask not in registry.tasks:
        registry.tasks.append(FormationBenchmarlTask)
    keys = []
    for member in FormationBenchmarlTask.__members__.values():
        key = f"{ENV_NAME}/{member.name.lower()}"
        registry.task_config_registry[key] = member
        keys.append(key)
    return keys


class BenchMARLPolicy(Policy):
    """Act with a trained BenchMARL policy (a TensorDict module reading ``("vehicle",
    "observation")``), its mode (deterministic) by default.

    ``n_agents`` is the fleet size it was trained on. With shared parameters (BenchMARL's
    default ``share_policy_params``) each vehicle's action depends on its own observation
    only, so a fleet of any size is acted in blocks of ``n_agents`` (the last block padded);
    without, the fleet must have exactly ``n_agents`` vehicles. ``normalization``: ``(loc,
    scale)`` of the task's ``ObservationNorm``, applied to the observations first
    (:meth:`from_experiment` takes it from the experiment's env).
    """

    name = "benchmarl"

    def __init__(
        self,
        module: Any,
        n_agents: int,
        shared: bool = True,
        discrete: bool = False,
        deterministic: bool = True,
        name: str = "benchmarl",
        normalization: Any = None,
        obs_dim: Optional[int] = None,
    ):
        n_agents = count(n_agents, "n_agents", 1)
        obs_dim = None if obs_dim is None else count(obs_dim, "obs_dim", 1)
        for value, what in ((shared, "shared"), (discrete, "discrete"), (deterministic, "deterministic")):
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{what} must be True or False; got {value!r}")
        self.module, self.n_agents, self.shared, self.discrete = module, n_agents, bool(shared), bool(discrete)
        self.deterministic, self.name, self.obs_dim = bool(deterministic), name, obs_dim
        if normalization is not None:
            if len(normalization) != 2:
                raise ValueError("normalization must be (loc, scale)")
            loc, scale = (np.asarray(v, np.float32) for v in normalization)
            if not (np.all(np.isfinite(loc)) and np.all(np.isfinite(scale)) and np.all(scale > 0)):
                raise ValueError("normalization needs finite loc and finite scale > 0")
            normalization = (loc, scale)
        self.normalization = normalization

    @classmethod
    def from_experiment(cls, experiment: Any, name: str = "benchmarl", deterministic: bool = True):
        """The policy of a BenchMARL ``Experiment`` on a formation task."""
        from torchrl.envs import ObservationNorm

        env = experiment.test_env
        while not isinstance(env, FormationTorchEnv):
            if not hasattr(env, "base_env"):
                raise ValueError(f"the experiment's env is not a formation task: {type(experiment.test_env).__name__}")
            env = env.base_env
        norms = [
            t
            for t in getattr(experiment.test_env, "transform", [])
            if isinstance(t, ObservationNorm) and (GROUP, "observation") in t.in_keys
        ]
        normalization = None if not norms else (norms[0].loc.cpu().numpy(), norms[0].scale.cpu().numpy())
        return cls(
            experiment.policy,
            n_agents=env.n_agents,
            shared=experiment.config.share_policy_params,
            discrete=env.discrete,
            deterministic=deterministic,
            name=name,
            normalization=normalization,
            obs_dim=env.envs.config.obs_dim,
        )

    def act(self, env: Any, observations: Dict[str, np.ndarray]) -> Dict[str, Any]:
        import torch
        from tensordict import TensorDict
        from torchrl.envs.utils import ExplorationType, set_exploration_type

        config = getattr(env, "config", None)
        if config is not None and (config.action_type == "discrete") != self.discrete:
            raise ValueError(
                f"this policy gives {'discrete' if self.discrete else 'continuous'} actions and the env "
                f"takes {config.action_type} ones: score it with action_type="
                f"{'discrete' if self.discrete else 'continuous'!r}"
            )
        agents = list(observations)
        n, k = len(agents), self.n_agents
        if not n:
            raise ValueError("no observations to act on")
        if not self.shared:  # one network per trained vehicle: vehicle_i gets network i
            trained = [f"{GROUP}_{i}" for i in range(k)]
            if sorted(agents) != sorted(trained):
                raise ValueError(
                    f"this policy has one network per vehicle for {k} vehicles ({trained[0]} .. "
                    f"{trained[-1]}); the env has {n}: {agents[:3]}... (train with "
                    "share_policy_params=True to act on fleets of any size)"
                )
            agents = trained
        obs = np.stack([np.asarray(observations[a], dtype=np.float32).reshape(-1) for a in agents])
        if self.obs_dim is not None and obs.shape[1] != self.obs_dim:
            raise ValueError(
                f"this policy reads observations of {self.obs_dim} numbers; these have {obs.shape[1]} "
                "(a fleet needs more vehicles than n_neighbours, and the task's layout)"
            )
        if self.normalization is not None:  # as the task's ObservationNorm: (obs - loc) / scale
            obs = (obs - self.normalization[0]) / self.normalization[1]
        blocks = -(-n // k)
        padded = np.zeros((blocks * k, obs.shape[1]), dtype=np.float32)
        padded[:n] = obs
        td = TensorDict(
            {
                GROUP: TensorDict(
                    {"observation": torch.from_numpy(padded).reshape(blocks, k, -1)}, batch_size=(blocks, k)
                )
            },
            batch_size=(blocks,),
        )
        mode = ExplorationType.DETERMINISTIC if self.deterministic else ExplorationType.RANDOM
        with torch.no_grad(), set_exploration_type(mode):
            out = self.module(td)
        actions = out.get((GROUP, "action")).reshape(blocks * k, -1)[:n].cpu().numpy()
        if self.discrete:
            return {a: int(actions[i, 0]) for i, a in enumerate(agents)}
        return {a: actions[i].astype(np.float32) for i, a in enumerate(agents)}


class LearningCurve(Callback):
    """A BenchMARL callback that scores the policy with :func:`~dubins_env.baselines.evaluation.evaluate`
    (``episodes`` episodes of ``formation_v0(**env_kwargs)``, reset seeds ``seed + k``) every
    ``every`` vehicle-steps (frames times the fleet size, from the first collected batch on);
    ``rows`` holds ``(vehicle-steps, formation_error, heading_rmse)``. :meth:`record` adds a
    row, as after training. Plain data only: BenchMARL pickles its callbacks."""

    def __init__(self, every: int, episodes: int, seed: int, env_kwargs: Dict[str, Any], name: str = "benchmarl"):
        super().__init__()
        self.every, self.episodes, self.seed = count(every, "every", 1), count(episodes, "episodes", 1), seed
        self.env_kwargs, self.name = dict(env_kwargs), name
        self.rows: List[tuple] = []  # (vehicle-steps, formation error, heading RMSE) per evaluation

    def on_batch_collected(self, batch) -> None:
        policy = BenchMARLPolicy.from_experiment(self.experiment, name=self.name)
        if self.experiment.total_frames * policy.n_agents >= len(self.rows) * self.every:
            self.record(policy)

    def record(self, policy: Optional["BenchMARLPolicy"] = None) -> None:
        """Score the experiment's policy now and add the row."""
        policy = policy or BenchMARLPolicy.from_experiment(self.experiment, name=self.name)
        r = evaluate(policy, episodes=self.episodes, seed=self.seed, **self.env_kwargs)
        self.rows.append((self.experiment.total_frames * policy.n_agents, r["formation_error"], r["heading_rmse"]))


def _algorithm_config(algorithm: str, overrides: Optional[Dict[str, Any]] = None):
    from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig

    configs = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}
    if not isinstance(algorithm, str) or algorithm not in configs:
        raise ValueError(f"algorithm must be one of {ALGORITHMS}; got {algorithm!r}")
    return _override(configs[algorithm].get_from_yaml(), overrides)


def _override(config: Any, overrides: Optional[Dict[str, Any]]) -> Any:
    """``config`` (a BenchMARL config dataclass) with ``overrides`` set, each a field of it."""
    fields = {f.name for f in dataclasses.fields(config)}
    for key, value in (overrides or {}).items():
        if key not in fields:
            raise ValueError(f"{type(config).__name__} has no field {key!r}; its fields: {sorted(fields)}")
        setattr(config, key, value)
    return config


def experiment(
    algorithm: str,
    task_name_: str = "random-6",
    seed: int = 0,
    frames: int = 333_334,
    out_dir: str = "out/benchmarl",
    experiment_overrides: Optional[Dict[str, Any]] = None,
    task_overrides: Optional[Dict[str, Any]] = None,
    callbacks: Sequence[Any] = (),
    restore: Optional[str] = None,
    algorithm_overrides: Optional[Dict[str, Any]] = None,
):
    """A BenchMARL ``Experiment`` of ``algorithm`` (one of :data:`ALGORITHMS`) on the formation
    task ``task_name_``, for ``frames`` env steps (a frame is one step of one env, all its
    vehicles: 333,334 frames of 6 vehicles are 2M vehicle-steps).

    BenchMARL's default experiment, algorithm and MLP configs, but the discount is the
    task's ``shaping_gamma``, only the csv logger runs, nothing is rendered, and the
    experiment is checkpointed at the end in ``out_dir`` (without an off-policy replay
    buffer); ``experiment_overrides`` sets any other ``ExperimentConfig`` field and
    ``algorithm_overrides`` any field of the algorithm's config (``share_param_critic=False``:
    MAPPO's centralised critic gives each vehicle its own value of the state, where
    BenchMARL's default gives all of them one, though the vehicles' rewards differ).
    ``restore``: a checkpoint file to load (BenchMARL's ``restore_file``), with the
    algorithm, task, seed and overrides it was trained with.
    """
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models.mlp import MlpConfig

    frames, seed = count(frames, "frames", 1), count(seed, "seed", 0)
    for overrides, what in (
        (experiment_overrides, "experiment_overrides"),
        (algorithm_overrides, "algorithm_overrides"),
        (task_overrides, "task_overrides"),
    ):
        if overrides is not None and not isinstance(overrides, dict):
            raise ValueError(f"{what} must be a dict of field names to values; got {overrides!r}")
    if "restore_file" in (experiment_overrides or {}):
        raise ValueError("give a checkpoint as restore=..., not as experiment_overrides['restore_file']")
    if restore is not None:
        _check_checkpoint(restore)
    algorithm_config = _algorithm_config(algorithm, algorithm_overrides)
    the_task = task(task_name_, **(task_overrides or {}))
    config = ExperimentConfig.get_from_yaml()
    config.max_n_frames = frames
    config.gamma = float(the_task.config.get("shaping_gamma", config.gamma))
    config.loggers = ["csv"]
    config.render = False
    config.checkpoint_at_end = True
    config.exclude_buffer_from_checkpoint = True  # an off-policy buffer is ~1.5 kB a frame
    config.save_folder = os.path.abspath(out_dir)
    config.sampling_device = config.train_device = config.buffer_device = "cpu"
    _override(config, experiment_overrides)
    config.restore_file = None if restore is None else os.path.abspath(restore)
    os.makedirs(config.save_folder, exist_ok=True)
    try:
        return Experiment(
            task=the_task,
            algorithm_config=algorithm_config,
            model_config=MlpConfig.get_from_yaml(),
            critic_model_config=MlpConfig.get_from_yaml(),
            seed=seed,
            config=config,
            callbacks=list(callbacks),
        )
    except (AttributeError, KeyError, RuntimeError, TypeError) as err:
        if restore is None:
            raise
        # BenchMARL loads the checkpoint into the experiment it builds: a checkpoint of another
        # algorithm, task or network fails there with an error about its internals
        made = _made_by(restore)
        raise ValueError(
            f"restore: {restore!r} is not a checkpoint of {algorithm} on {task_name_} with these settings"
            f"{f' (its folder says {made})' if made else ''}: loading it failed with {type(err).__name__}: "
            f"{str(err).splitlines()[0] if str(err) else ''}"
        ) from err


def _check_checkpoint(path: str) -> None:
    """A BenchMARL checkpoint file, or a ValueError that says what it is not."""
    import torch

    if not os.path.isfile(path):
        raise ValueError(f"restore must be a checkpoint file; {path!r} is not a file")
    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as err:  # torch.load raises many kinds for a file that is not its own
        raise ValueError(
            f"restore: {path!r} is not a checkpoint torch can read ({type(err).__name__}: "
            f"{str(err).splitlines()[0] if str(err) else ''})"
        ) from None
    if not (isinstance(state, dict) and "state" in state and any(k.startswith("loss_") for k in state)):
        raise ValueError(f"restore: {path!r} is a torch file but not a BenchMARL experiment's checkpoint")


def _made_by(path: str) -> Optional[str]:
    """The algorithm a checkpoint's run folder is named after (BenchMARL names it
    ``{algorithm}_{task}_{model}__...``), if any."""
    for part in reversed(os.path.abspath(path).split(os.sep)):
        for name in ALGORITHMS:
            if part.startswith(f"{name}_"):
                return name
    return None


def train(
    algorithm: str,
    task_name_: str = "random-6",
    seed: int = 0,
    frames: int = 333_334,
    out_dir: str = "out/benchmarl",
    **kwargs: Any,
):
    """Build :func:`experiment` (same arguments), run it, and return ``(experiment, policy)``
    with ``policy`` its :class:`BenchMARLPolicy`."""
    exp = experiment(algorithm, task_name_, seed, frames, out_dir, **kwargs)
    exp.run()
    return exp, BenchMARLPolicy.from_experiment(exp, name=algorithm)


def checkpoint_of(exp: Any) -> str:
    """The newest checkpoint file an experiment saved."""
    folder = os.path.join(str(exp.folder_name), "checkpoints")
    files = sorted(
        (f for f in os.listdir(folder) if f.endswith(".pt")),
        key=lambda f: int("".join(c for c in f if c.isdigit()) or 0),
    )
    if not files:
        raise ValueError(f"no checkpoint in {folder}")
    return os.path.join(folder, files[-1])
