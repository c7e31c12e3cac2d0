"""Structured configs of a trial chunk, registered in Hydra's ConfigStore.

The config tree lives in ``config/hydra``: ``trial.yaml`` (the primary config) and the
groups ``task/`` and ``agent/``.  Each option's YAML extends a dataclass schema stored
here as ``base_<option>``, so a mistyped key is an error and ``__post_init__`` range
checks run when the composed config becomes objects (:func:`to_trial`).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import logging
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from lsq import registry
from lsq.validation import ConfigError, check_range

CONFIG_DIR = Path(__file__).resolve().parents[2] / "config" / "hydra"


def schema_modules() -> tuple[str, ...]:
    """Return the modules that each expose SCHEMAS = {group: {option: dataclass}}: every
    task's config module, then its agent family's (``lsq.registry``; also the module
    attribute ``SCHEMA_MODULES``)."""
    specs = registry.tasks().values()
    return tuple(dict.fromkeys([s.schema for s in specs] + [s.family for s in specs]))


def agent_families() -> dict[str, str]:
    """Return {task name: the schema module of the agents that can run on it} (the agents
    of a family share the task's simulator; also the module attribute ``AGENT_FAMILIES``)."""
    return {name: spec.family for name, spec in registry.tasks().items()}


def __getattr__(name: str):
    if name == "SCHEMA_MODULES":
        return schema_modules()
    if name == "AGENT_FAMILIES":
        return agent_families()
    raise AttributeError(f"module 'lsq.run.config' has no attribute {name!r}")


@dataclass
class ChunkConfig:
    """Which trials of the experiment this process simulates: ``first .. first+count-1``."""

    first: int = 0
    count: int = 1

    def __post_init__(self) -> None:
        check_range("trials.first", self.first, 0)
        check_range("trials.count", self.count, 1)


@dataclass
class TrialConfig:
    """One chunk of trials of one condition: what ``python -m lsq.run.trial`` runs."""

    task: Any = MISSING
    agent: Any = MISSING
    experiment: str = "adhoc"
    problem: str = "default"
    condition: str = "default"
    seed: int = 0
    trials: ChunkConfig = field(default_factory=ChunkConfig)
    threads: int = 1
    output: str = "trial.parquet"
    motion: Optional[str] = None  # noqa: UP045  (OmegaConf 2.3 reads Optional, not "str | None")
    progress: bool = True

    def __post_init__(self) -> None:
        check_range("seed", self.seed, 0)
        check_range("threads", self.threads, 1)
        family = _family_agents(self.task.name)
        if self.agent.name not in family:
            raise ConfigError(
                f"agent={self.agent.name!r} cannot run on task={self.task.name!r}: "
                f"agents for this task are {sorted(family)}"
            )


@contextmanager
def root_logger_kept():
    """Restore the root logger's handlers and level on exit.

    Importing dm_control (absl) and initialising Hydra install a root handler; in a host
    program such as Snakemake every log line would then be printed twice.
    """
    root = logging.getLogger()
    handlers, level = list(root.handlers), root.level
    try:
        yield
    finally:
        root.handlers[:] = handlers
        root.setLevel(level)


def schemas() -> dict[str, dict[str, type]]:
    """Return every registered schema, {group: {option: dataclass}}."""
    merged: dict[str, dict[str, type]] = {}
    for module_name in schema_modules():
        with root_logger_kept():
            module = importlib.import_module(module_name)
        for group, options in module.SCHEMAS.items():
            merged.setdefault(group, {}).update(options)
    return merged


def _family_agents(task_name: str) -> set[str]:
    families = agent_families()
    if task_name not in families:
        raise ConfigError(f"task={task_name!r} is not one of {sorted(families)}")
    module = importlib.import_module(families[task_name])
    return set(module.SCHEMAS.get("agent", {}))


def fingerprint() -> str:
    """Return a hash of everything that decides whether a composed config is valid.

    That is the Hydra config tree and the source of every schema module; a cache of
    validated override lists is only trusted while this is unchanged.
    """
    digest = hashlib.sha256()
    package = Path(__file__).resolve().parents[1]
    sources = [Path(__file__), package / "validation.py", package / "registry.py"]
    modules = [*registry.PACKAGES, *schema_modules()]  # the declarations, the schemas
    sources += [Path(importlib.util.find_spec(m).origin) for m in modules]
    for path in [*sorted(CONFIG_DIR.rglob("*.yaml")), *sources]:
        name = path.relative_to(package.parent) if path.is_relative_to(package.parent) else path
        digest.update(str(name).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def register() -> None:
    """Store the trial schema and every task/agent schema in Hydra's ConfigStore."""
    store = ConfigStore.instance()
    store.store(name="base_trial", node=TrialConfig)
    for group, options in schemas().items():
        for option, schema in options.items():
            store.store(group=group, name=f"base_{option}", node=schema)


def compose(overrides: list[str]) -> DictConfig:
    """Return the composed trial config for Hydra ``overrides`` (outside a Hydra app)."""
    with composer() as compose_one:
        return compose_one(overrides)


# The config groups of config/hydra (``task=...``, ``agent=...`` select an option).
GROUPS = tuple(sorted(p.name for p in CONFIG_DIR.iterdir() if p.is_dir()))


@contextmanager
def composer(*, reuse_groups: bool = False):
    """Yield a function composing the trial config of a list of overrides; Hydra starts once.

    With ``reuse_groups`` (the plan's validation of hundreds of lists), the config of each
    distinct group selection (``task=``, ``agent=`` overrides) is composed once and the
    other overrides are applied to a copy by Hydra's own override step
    (``ConfigLoaderImpl._apply_overrides_to_config``, what ``compose`` runs after the
    defaults): the same config about ten times faster.  Anything the shortcut does not
    accept goes through the full ``compose``, so errors are Hydra's own.
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    def full(overrides) -> DictConfig:
        return hydra_compose(config_name="trial", overrides=list(overrides))

    import copy

    from hydra._internal.config_loader_impl import ConfigLoaderImpl
    from hydra.core.override_parser.overrides_parser import OverridesParser

    bases: dict[tuple[str, ...], DictConfig] = {}
    parser = OverridesParser.create()  # built once, not per list of overrides

    def reusing(overrides) -> DictConfig:
        overrides = list(overrides)
        group = tuple(o for o in overrides if o.split("=", 1)[0] in GROUPS)
        rest = [o for o in overrides if o not in group]
        try:
            parsed = parser.parse_overrides(rest)
            if any(o.is_sweep_override() or o.package is not None for o in parsed):
                return full(overrides)
            if group not in bases:
                bases[group] = full(group)
            cfg = copy.deepcopy(bases[group])
            ConfigLoaderImpl._apply_overrides_to_config(parsed, cfg)
        except Exception:
            return full(overrides)  # Hydra's own error, or its own answer
        return cfg

    with root_logger_kept():
        register()
        GlobalHydra.instance().clear()
        with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
            yield reusing if reuse_groups else full


def to_trial(cfg: DictConfig) -> TrialConfig:
    """Return the validated TrialConfig object of a composed config (runs range checks)."""
    return OmegaConf.to_object(cfg)
