"""The plan of a run: which trial chunks to simulate, from ``config/config.yaml``.

``config.yaml`` declares experiments as data: each has problems (the settings compared)
and conditions (what is compared on them), each a name and a list of Hydra overrides,
and a size per scale.  :class:`Plan` expands it into trial chunks and validates every
(problem, condition) by composing its Hydra config, so a wrong key or a value out of
range stops the run before any job starts, with a message naming it.  The plan knows
nothing of Snakemake: the workflow asks it for names, overrides and file paths.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import yaml

from lsq import registry
from lsq.validation import ConfigError

# Names become directory names and Hydra override values: keep them to a safe alphabet.
NAME_REGEX = r"[A-Za-z0-9][A-Za-z0-9_.+-]*"
NAME_PATTERN = re.compile(f"^{NAME_REGEX}$")
SCALES = ("smoke", "quick", "paper")
# Keys the plan sets for every job; a problem or condition must not override them.
RESERVED_KEYS = ("experiment", "problem", "condition", "seed", "trials", "output", "threads")
# The agent whose reconstructions a robustness experiment's variants must be.
LS_Q_AGENT = "ls_q"
# The directory of a job that simulates several problems together (``batch`` > 1).
BATCH_REGEX = r"batch-[0-9]+"
BATCH_PATTERN = re.compile(f"^{BATCH_REGEX}$")
# The directory of a job that simulates a tuning group's candidates together
# (``tuning.stack``), in place of a condition's name.
STACK_REGEX = r"stack-[0-9]+"
STACK_PATTERN = re.compile(f"^{STACK_REGEX}$")
# The problem wildcard of a job that runs ``lsq.run.batch``: a batch of problems, or any
# problem whose condition directory is a stack (the lookahead reads the path's next part).
BATCH_JOB_REGEX = rf"{BATCH_REGEX}|[^/]+(?=/{STACK_REGEX}/)"


def check_name(kind: str, name: str) -> None:
    """Raise ConfigError unless ``name`` is a safe problem/condition/experiment name."""
    if not isinstance(name, str) or not NAME_PATTERN.match(name) or ".." in name:
        raise ConfigError(
            f"{kind} name {name!r} is not allowed: use letters, digits and _ . + - "
            "(no spaces, no shell characters, no '..', not starting with a symbol)"
        )


# Names the plan keeps for its job directories: kind -> (pattern, what such a job holds).
JOB_DIRECTORIES = {
    "problem": (BATCH_PATTERN, "batch-<digits>", "several problems"),
    "condition": (STACK_PATTERN, "stack-<digits>", "a tuning group's candidates"),
}


def check_job_name(kind: str, where: str, name: str) -> None:
    """Raise ConfigError unless ``name`` is a safe ``kind`` (problem or condition) name,
    distinct from the directories of jobs that simulate several together."""
    check_name(where, name)
    pattern, form, holds = JOB_DIRECTORIES[kind]
    if pattern.match(name):
        raise ConfigError(
            f"{where} name {name!r} is not allowed: names {form} are the directories "
            f"of jobs that simulate {holds} together"
        )


def check_not_reserved(where: str, override: str) -> None:
    """Raise ConfigError if ``override`` sets a key that the plan owns."""
    key = override.split("=", 1)[0].lstrip("+~")
    if key.split(".")[0] in RESERVED_KEYS:
        raise ConfigError(
            f"{where}: override {override!r} sets {key!r}, which the plan sets for every job "
            f"({', '.join(RESERVED_KEYS)}); set the seed with the experiment's 'seed' key"
        )


class _UniqueKeyLoader(yaml.SafeLoader):
    """A YAML loader that refuses a mapping with a repeated key (PyYAML keeps the last)."""

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise ConfigError(
                    f"{key_node.start_mark.name}, line {key_node.start_mark.line + 1}: key "
                    f"{key!r} is defined twice in the same mapping (first on line "
                    f"{seen[key] + 1}); YAML would silently keep the second"
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


def load_config_file(path: str | Path) -> dict:
    """Return the YAML config at ``path``; raise ConfigError naming any repeated key."""
    path = Path(path)
    try:
        with path.open() as f:
            loaded = yaml.load(f, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as error:
        raise ConfigError(f"{path} is not valid YAML: {error}") from error
    if not isinstance(loaded, dict):
        raise ConfigError(f"{path}: a config file must be a mapping, got {type(loaded).__name__}")
    return loaded


def format_value(value: Any) -> str:
    """Return ``value`` as a Hydra override value (lists as ``[a,b]``)."""
    if isinstance(value, list | tuple):
        return "[" + ",".join(format_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return str(value).lower()
    return str(value)


def sweep_points(sweep: dict[str, list]) -> dict[str, list[str]]:
    """Return the named override lists of the cartesian product of a sweep."""
    keys = list(sweep)
    points = {}
    for values in itertools.product(*(sweep[k] for k in keys)):
        parts = []
        for key, value in zip(keys, values, strict=True):
            shown = "-".join(map(str, value)) if isinstance(value, list) else str(value)
            parts.append(f"{key.split('.')[-1]}{shown}")
        points["_".join(parts)] = [
            f"{k}={format_value(v)}" for k, v in zip(keys, values, strict=True)
        ]
    return points


@dataclass(frozen=True)
class Chunk:
    """One job: trials ``first .. first+count-1`` of one or more conditions on one or more
    problems.

    ``group`` names the job's problem directory: the problem's name when it simulates one,
    and ``batch-NNN`` when it simulates several (an experiment's ``batch`` key).
    ``condition`` names its condition directory: the condition, or ``stack-NNN`` for a
    tuning group's candidates simulated together (``tuning.stack``), listed in ``stacked``.
    """

    experiment: str
    problems: tuple[str, ...]
    group: str
    condition: str
    index: int
    first: int
    count: int
    stacked: tuple[str, ...] = ()

    @property
    def conditions(self) -> tuple[str, ...]:
        """Return the conditions this job simulates."""
        return self.stacked or (self.condition,)

    @property
    def name(self) -> str:
        """Return the chunk's file stem, e.g. ``chunk-003``."""
        return f"chunk-{self.index:03d}"

    @property
    def batched(self) -> bool:
        """Return whether this job simulates several problems or conditions (lsq.run.batch)."""
        return bool(BATCH_PATTERN.match(self.group)) or bool(self.stacked)


@dataclass
class Experiment:
    """One experiment of config.yaml at one scale."""

    name: str
    spec: dict
    scale: str
    problems: dict[str, list[str]] = field(init=False)
    conditions: dict[str, list[str]] = field(init=False)

    def __post_init__(self) -> None:
        check_name("experiment", self.name)
        from lsq.analysis.stats import check_analysis

        check_analysis(self.spec.get("analysis"), f"experiment {self.name!r}")
        problems = dict(self.spec.get("problems") or {})
        if "sweep" in self.spec:
            problems.update(sweep_points(self.spec["sweep"]))
        problems = problems or {"default": []}
        subset = self.spec["scales"].get(self.scale, {}).get("problems")
        if subset:
            unknown = sorted(set(subset) - set(problems))
            if unknown:
                raise ConfigError(
                    f"experiment {self.name!r}, scale {self.scale!r}: "
                    f"problems {unknown} are not among its problems"
                )
            problems = {name: problems[name] for name in subset}
        self.problems = problems
        self.conditions, self.tuned = {}, {}
        for name, value in (self.spec.get("conditions") or {}).items():
            if isinstance(value, dict):  # {tuned: <tuning experiment>, group: <its group>}
                self.tuned[name] = (value["tuned"], value["group"])
                self.conditions[name] = []  # the selection's overrides, known after tuning
            else:
                self.conditions[name] = list(value)
        self.tuning_groups: dict[str, list[str]] = {}
        if "tuning" in self.spec:
            self._expand_tuning()
        if not self.conditions:
            raise ConfigError(f"experiment {self.name!r} has no conditions (nor tuning groups)")
        for kind, named in (("problem", self.problems), ("condition", self.conditions)):
            for name, overrides in named.items():
                check_job_name(kind, f"{self.name}: {kind}", name)
                for override in overrides:
                    check_not_reserved(f"experiment {self.name!r}, {kind} {name!r}", override)
        for override in [*self.spec.get("trial", []), *self.size.get("trial", [])]:
            check_not_reserved(f"experiment {self.name!r}", override)
        if self.scale not in self.spec["scales"]:
            raise ConfigError(f"experiment {self.name!r} has no size for scale {self.scale!r}")
        agent = self.spec.get("calibration_agent")
        if agent is not None and agent not in self.conditions:
            raise ConfigError(
                f"experiment {self.name!r}: calibration_agent={agent!r} is not one of its "
                f"conditions {sorted(self.conditions)}"
            )
        learnable = self.spec.get("learnable", {}).get("agent")
        if learnable is not None and learnable not in self.conditions:
            raise ConfigError(
                f"experiment {self.name!r}: learnable.agent={learnable!r} is not one of its "
                f"conditions {sorted(self.conditions)}"
            )
        batch = self.spec.get("batch", 1)
        if batch != "all" and (isinstance(batch, bool) or not isinstance(batch, int) or batch < 1):
            raise ConfigError(
                f"experiment {self.name!r}: batch={batch!r} must be a whole number >= 1 or 'all'"
            )
        for target in self.targets:
            if target not in self.conditions:
                raise ConfigError(
                    f"experiment {self.name!r}: target={target!r} is not one of its conditions "
                    f"{sorted(self.conditions)}"
                )
        if "robustness" in self.spec:
            self._check_robustness()

    @property
    def targets(self) -> list[str]:
        """Return the conditions compared against every other one: ``target`` is one
        condition or a list of them (tests.csv holds each target's comparisons)."""
        target = self.spec.get("target")
        if target is None:
            return []
        return [target] if isinstance(target, str) else list(target)

    def _check_robustness(self) -> None:
        """Raise ConfigError unless the ``robustness`` block names LS-Q conditions as its
        variants and at least one other condition as its baselines (lsq.analysis.robustness)."""
        robust = self.spec["robustness"]
        where = f"experiment {self.name!r}, robustness"
        baselines = list(robust.get("baselines") or [])
        if not baselines:
            raise ConfigError(f"{where}.baselines: none given (the tuned Q-learning conditions)")
        for key in ("variants", "baselines"):
            for name in robust.get(key) or []:
                if name not in self.conditions:
                    raise ConfigError(
                        f"{where}.{key}: {name!r} is not a condition of the experiment "
                        f"({sorted(self.conditions)})"
                    )
        variants = list(robust.get("variants") or [])
        if not variants:
            raise ConfigError(f"{where}.variants: none given (the LS-Q reconstructions)")
        for name in variants:
            if name in self.tuned or f"agent={LS_Q_AGENT}" not in self.conditions[name]:
                raise ConfigError(
                    f"{where}.variants: {name!r} is not an LS-Q condition (its overrides must "
                    f"include agent={LS_Q_AGENT}: {self.conditions[name] or 'tuned elsewhere'})"
                )
        shared = sorted(set(variants) & set(baselines))
        if shared:
            raise ConfigError(f"{where}: {shared} are both variants and baselines")
        untuned = [name for name in baselines if name not in self.tuned]
        if untuned:
            raise ConfigError(
                f"{where}.baselines: {untuned} are not tuned conditions ({{tuned: <tuning "
                "experiment of this task>, group: ...}): the specifications compare each "
                "reading with Q-learning tuned on the same task"
            )

    def _expand_tuning(self) -> None:
        """Add a condition ``<group>.<candidate>`` for every candidate of every tuning group.

        Every group must try the same number of configurations (equal tuning budget), and
        the selection rule must name a summary of the experiment's analysis.
        """
        from lsq.analysis.stats import ANALYSES

        tuning = self.spec["tuning"]
        summaries = {s.name for s in ANALYSES[self.spec["analysis"]].summaries}
        metric = tuning["select"]["metric"]
        if metric not in summaries:
            raise ConfigError(
                f"experiment {self.name!r}: tuning.select.metric={metric!r} is not a summary of "
                f"analysis {self.spec['analysis']!r} (one of {sorted(summaries)})"
            )
        for group, spec in tuning["groups"].items():
            check_name(f"{self.name}: tuning group", group)
            candidates = dict(spec.get("candidates") or {})
            if "grid" in spec:
                if any(not values for values in spec["grid"].values()):
                    raise ConfigError(
                        f"experiment {self.name!r}, tuning group {group!r}: an empty grid axis"
                    )
                candidates.update(sweep_points(spec["grid"]))
            if not candidates:
                raise ConfigError(
                    f"experiment {self.name!r}, tuning group {group!r} has no candidates "
                    "(give 'grid' or 'candidates')"
                )
            names = []
            for point, overrides in candidates.items():
                name = f"{group}.{point}"
                check_name(f"{self.name}: tuning candidate", name)
                if name in self.conditions:
                    raise ConfigError(f"experiment {self.name!r}: condition {name!r} twice")
                self.conditions[name] = [*spec.get("base", []), *overrides]
                names.append(name)
            self.tuning_groups[group] = names
        sizes = {g: len(c) for g, c in self.tuning_groups.items()}
        if len(set(sizes.values())) > 1:
            raise ConfigError(
                f"experiment {self.name!r}: every tuning group must try the same number of "
                f"configurations (equal budget); got {sizes}"
            )

    @property
    def size(self) -> dict:
        """Return this scale's size entry: trials, chunk, problems subset, extra overrides."""
        return self.spec["scales"][self.scale]

    @property
    def n_trials(self) -> int:
        """Return the number of trials per (problem, condition)."""
        return int(self.size["trials"])

    @property
    def chunk_size(self) -> int:
        """Return the number of trials simulated together in one job."""
        return int(self.size.get("chunk", self.n_trials))

    @property
    def batch(self) -> int:
        """Return how many problems one job simulates together (the ``batch`` key)."""
        batch = self.spec.get("batch", 1)
        return len(self.problems) if batch == "all" else int(batch)

    def problem_groups(self) -> dict[str, tuple[str, ...]]:
        """Return the problems of each job directory: one each, or batches of ``batch``."""
        names = list(self.problems)
        if self.batch == 1:
            return {name: (name,) for name in names}
        starts = range(0, len(names), self.batch)
        return {f"batch-{g:03d}": tuple(names[s : s + self.batch]) for g, s in enumerate(starts)}

    @property
    def stacks_tuning(self) -> bool | str:
        """Return whether each tuning group's candidates run in one job (``tuning.stack``:
        true), or every group's in one (``"all"``)."""
        return self.spec.get("tuning", {}).get("stack", False)

    @property
    def stacks_conditions(self) -> bool | str:
        """Return whether this scale runs the conditions together (the size's ``stack``:
        true, the untuned apart from the tuned; ``"all"``, every one in one job)."""
        return self.size.get("stack", False)

    def condition_groups(self) -> dict[str, tuple[str, ...]]:
        """Return the conditions of each job's condition directory: one each, or stacks
        under ``stack-NNN``.

        With the scale's ``stack``, the conditions run together, one job for the untuned
        ones and one per tuning experiment for the tuned ones (they wait for its
        selection); with ``stack: all``, every condition in one job, which waits for the
        selection (an engine whose per-step overhead outweighs its physics, Acrobot-v1's,
        steps 572 trials at 0.73 x the cost per trial-step of 286: docs/performance.md);
        with ``tuning.stack``, one job per tuning group's candidates, or with ``all`` one
        for every group's (the other conditions keep a job each).  A stack of one
        condition keeps the condition's name.
        """
        if self.stacks_conditions == "all":
            sources = {self.tuned[c][0] for c in self.conditions if c in self.tuned}
            if len(sources) > 1:
                raise ConfigError(
                    f"experiments.{self.name}: stack: all puts every condition in one job, "
                    f"which can wait for one tuning experiment's selection, not {sorted(sources)}"
                )
            groups = [list(self.conditions)]
        elif self.stacks_conditions:
            sources: dict[str | None, list[str]] = {}
            for name in self.conditions:
                sources.setdefault(self.tuned.get(name, (None,))[0], []).append(name)
            groups = [sources.pop(None, []), *sources.values()]
        elif self.stacks_tuning == "all":
            groups = [[c for names in self.tuning_groups.values() for c in names]]
        elif self.stacks_tuning:
            groups = list(self.tuning_groups.values())
        else:
            return {name: () for name in self.conditions}
        stacked = [names for names in groups if len(names) > 1]
        out = {f"stack-{g:03d}": tuple(names) for g, names in enumerate(stacked)}
        grouped = {c for names in stacked for c in names}
        out.update({name: () for name in self.conditions if name not in grouped})
        return out

    def chunks(self) -> list[Chunk]:
        """Return every job: each problem group x condition group x range of trials."""
        n_chunks = math.ceil(self.n_trials / self.chunk_size)
        out = []
        groups = self.problem_groups()
        conditions = self.condition_groups()
        for (group, problems), (condition, stacked) in itertools.product(
            groups.items(), conditions.items()
        ):
            for k in range(n_chunks):
                first = k * self.chunk_size
                count = min(self.chunk_size, self.n_trials - first)
                out.append(Chunk(self.name, problems, group, condition, k, first, count, stacked))
        return out

    def overrides(
        self, problem: str, condition: str, selection: dict[str, list[str]] | None = None
    ) -> list[str]:
        """Return the Hydra overrides of a (problem, condition), without chunk or output.

        A tuned condition takes its overrides from ``selection`` (the tuning experiment's
        choice: group -> overrides, see :mod:`lsq.run.tuning`); it is required for those.
        """
        if condition in self.tuned:
            tuning, group = self.tuned[condition]
            if selection is None or group not in selection:
                raise ValueError(
                    f"condition {condition!r} of {self.name!r} is tuned in {tuning!r}: "
                    f"its overrides need that experiment's selection for group {group!r}"
                )
            chosen = list(selection[group])
        else:
            chosen = self.conditions[condition]
        return [
            *self.spec.get("trial", []),
            *self.size.get("trial", []),
            *self.problems[problem],
            *chosen,
            f"experiment={self.name}",
            f"problem={problem}",
            f"condition={condition}",
            f"seed={self.spec.get('seed', 0)}",
        ]


class Plan:
    """Every experiment of a config at one scale, validated."""

    def __init__(
        self,
        config: dict,
        scale: str | None = None,
        *,
        validate: bool = True,
        cache: str | Path | None = None,
    ):
        self.config = config
        self.scale = scale or config.get("scale", "paper")
        if self.scale not in SCALES:
            raise ConfigError(f"scale={self.scale!r} is not one of {list(SCALES)}")
        # an experiment whose size at this scale is null does not run at it (a worked
        # example the paper scale's budget leaves out)
        self.not_run = sorted(
            name
            for name, spec in config["experiments"].items()
            if self.scale in spec.get("scales", {}) and spec["scales"][self.scale] is None
        )
        self.experiments = {
            name: Experiment(name, spec, self.scale)
            for name, spec in config["experiments"].items()
            if name not in self.not_run
        }
        self.check_not_run()
        self.check_claims()
        self.check_tuning()
        if validate:
            self.validate(cache)

    def check_not_run(self) -> None:
        """Raise ConfigError if a claim or a tuned condition reads an experiment that does
        not run at this scale (its size here is null)."""
        if not self.not_run:
            return

        def named(value) -> set[str]:
            if isinstance(value, dict):
                return set().union(*(named(v) for v in value.values()))
            if isinstance(value, list):
                return set().union(*(named(v) for v in value))
            return {value} & set(self.not_run) if isinstance(value, str) else set()

        readers = [
            (f"claim {name!r}", named(claim))
            for name, claim in (self.config.get("claims") or {}).items()
        ] + [
            (f"experiment {e.name!r}", {t for t, _ in e.tuned.values()} & set(self.not_run))
            for e in self.experiments.values()
        ]
        for where, read in readers:
            if read:
                raise ConfigError(
                    f"{where} reads {sorted(read)}, which do not run at scale "
                    f"{self.scale!r} (experiments.<name>.scales.{self.scale} is null)"
                )

    def check_tuning(self) -> None:
        """Raise ConfigError if a tuned condition names no tuning experiment or group, or if
        a tuning experiment shares its seed with another experiment (its trials must be
        disjoint from every evaluation trial)."""
        for experiment in self.experiments.values():
            for condition, (tuning, group) in experiment.tuned.items():
                where = f"experiment {experiment.name!r}, condition {condition!r}"
                source = self.experiments.get(tuning)
                if source is None or not source.tuning_groups:
                    tuned = sorted(e for e, x in self.experiments.items() if x.tuning_groups)
                    raise ConfigError(
                        f"{where}: tuned={tuning!r} is not a tuning experiment ({tuned})"
                    )
                if group not in source.tuning_groups:
                    raise ConfigError(
                        f"{where}: group={group!r} is not a tuning group of {tuning!r} "
                        f"({sorted(source.tuning_groups)})"
                    )
        seeds = {name: e.spec.get("seed", 0) for name, e in self.experiments.items()}
        for name, experiment in self.experiments.items():
            if experiment.tuning_groups:
                shared = sorted(o for o, seed in seeds.items() if o != name and seed == seeds[name])
                if shared:
                    raise ConfigError(
                        f"experiment {name!r} tunes on seed {seeds[name]}, which {shared} also "
                        "use: tuning trials must be disjoint from evaluation trials"
                    )

    def selection_for_validation(self, experiment: Experiment, condition: str) -> list[dict]:
        """Return the selections a tuned condition may get: one per candidate of its group
        (each is composed at validation, since any may be chosen); [None] otherwise."""
        if condition not in experiment.tuned:
            return [None]
        tuning, group = experiment.tuned[condition]
        source = self.experiments[tuning]
        return [{group: source.conditions[c]} for c in source.tuning_groups[group]]

    def _check_robustness_task(self, where: str, study: str, named: list[str]) -> None:
        """Raise ConfigError unless a claim's robustness study is on the claim's task: its
        baselines are tuned by a tuning experiment that the claim's experiments use too
        (a study of another task would judge the claim on that task's baselines)."""

        def tunings(name: str, conditions=None) -> set[str]:
            tuned = self.experiments[name].tuned
            return {tuned[c][0] for c in (conditions or tuned) if c in tuned}

        baselines = self.experiments[study].spec["robustness"]["baselines"]
        theirs = tunings(study, baselines)
        ours = set().union(*(tunings(name) for name in named)) if named else set()
        if theirs and ours and not theirs & ours:
            raise ConfigError(
                f"{where}: robustness={study!r} compares with baselines tuned by "
                f"{sorted(theirs)}, but the claim's experiments {named} tune on "
                f"{sorted(ours)}: the study is of another task (name the task's own study)"
            )

    def check_claims(self) -> None:
        """Raise ConfigError if a claim names an unknown judge, experiment, condition or
        family (lsq.analysis.claims.check_families)."""
        from lsq.analysis.claims import JUDGES, RENAMED_JUDGES, check_families

        for name, claim in (self.config.get("claims") or {}).items():
            where = f"claim {name!r}"
            renamed = registry.renamed("judge", claim.get("judge"), RENAMED_JUDGES)
            if renamed:
                raise ConfigError(f"{where}: {renamed}")
            if claim.get("judge") not in JUDGES:
                raise ConfigError(
                    f"{where}: judge={claim.get('judge')!r} is not one of {sorted(JUDGES)}"
                )
            named = claim.get("experiments") or []
            unknown = [e for e in named if e not in self.experiments]
            if unknown:
                raise ConfigError(
                    f"{where}: experiments {unknown} are not defined under 'experiments' "
                    f"(defined: {sorted(self.experiments)})"
                )
            robustness = claim.get("robustness")
            if robustness is not None and (
                robustness not in self.experiments
                or "robustness" not in self.experiments[robustness].spec
                and self.experiments[robustness].spec.get("analysis") != "bandit_grid"
            ):
                raise ConfigError(
                    f"{where}: robustness={robustness!r} is not an experiment with a "
                    "'robustness' block (or a bandit_grid experiment, for claim 1)"
                )
            if robustness is not None and "robustness" in self.experiments[robustness].spec:
                self._check_robustness_task(where, robustness, named)
            problem = claim.get("problem")
            for experiment in named if problem is not None else []:
                if problem not in self.experiments[experiment].problems:
                    raise ConfigError(
                        f"{where}: problem={problem!r} is not a problem of experiment "
                        f"{experiment!r} at scale {self.scale!r} "
                        f"({sorted(self.experiments[experiment].problems)})"
                    )
            first = claim.get("first")
            if first is not None:
                from lsq.analysis.stats import ANALYSES

                for experiment in named:
                    analysis = self.experiments[experiment].spec.get("analysis")
                    summaries = {s.name for s in ANALYSES[analysis].summaries}
                    if first not in summaries:
                        raise ConfigError(
                            f"{where}: first={first!r} is not a summary of experiment "
                            f"{experiment!r}'s analysis {analysis!r} ({sorted(summaries)})"
                        )
            gain = claim.get("tuning_gain")
            if gain is not None:
                source = self.experiments.get(gain.get("experiment"))
                if source is None:
                    raise ConfigError(
                        f"{where}: tuning_gain.experiment={gain.get('experiment')!r} is not "
                        f"defined (defined: {sorted(self.experiments)})"
                    )
                for default, tuned in (gain.get("pairs") or {}).items():
                    for role, name in (("default", default), ("tuned", tuned)):
                        if name not in source.conditions:
                            raise ConfigError(
                                f"{where}: tuning_gain.pairs {role} {name!r} is not a condition "
                                f"of experiment {source.name!r} ({sorted(source.conditions)})"
                            )
                    if tuned not in source.tuned:
                        raise ConfigError(
                            f"{where}: tuning_gain.pairs: {tuned!r} is not a tuned condition "
                            f"of {source.name!r} ({{tuned: ..., group: ...}})"
                        )
            roles = [("target", claim.get("target")), ("baseline", claim.get("baseline"))]
            roles += [("baselines", b) for b in claim.get("baselines") or []]
            for role, condition in roles:
                for experiment in named:
                    conditions = self.experiments[experiment].conditions
                    if condition is not None and condition not in conditions:
                        raise ConfigError(
                            f"{where}: {role} {condition!r} is not a condition of experiment "
                            f"{experiment!r} ({sorted(conditions)})"
                        )
        # after each claim's own keys: a mistyped judge is named as such, not as a family
        # whose members' judges differ
        check_families(self.config.get("claims") or {})

    def validate(self, cache: str | Path | None = None) -> None:
        """Compose and check every (problem, condition); raise ConfigError naming the bad one.

        Composing with Hydra costs ~0.1 s per config.  With ``cache`` (a JSON file), lists
        of overrides already found valid against the same config tree and schema code
        (see :func:`lsq.run.config.fingerprint`) are not composed again.
        """
        from lsq.run.config import composer, fingerprint, to_trial

        known = _read_cache(cache, fingerprint()) if cache else set()
        todo = []
        for experiment in self.experiments.values():
            for problem, condition in itertools.product(experiment.problems, experiment.conditions):
                for selection in self.selection_for_validation(experiment, condition):
                    overrides = experiment.overrides(problem, condition, selection)
                    if json.dumps(overrides) not in known:
                        todo.append((experiment.name, problem, condition, overrides))
        with composer(reuse_groups=True) as compose:
            for experiment, problem, condition, overrides in todo:
                try:
                    to_trial(compose(overrides))
                except Exception as error:
                    raise ConfigError(
                        f"experiment {experiment!r}, problem {problem!r}, condition "
                        f"{condition!r}: {error}".strip()
                    ) from error
                known.add(json.dumps(overrides))
        if cache:
            _write_cache(cache, fingerprint(), known)

    @cached_property
    def chunks(self) -> list[Chunk]:
        """Return every chunk of every experiment."""
        return [c for e in self.experiments.values() for c in e.chunks()]

    @cached_property
    def _chunk_index(self) -> dict[tuple[str, str, str, str], Chunk]:
        return {(c.experiment, c.group, c.condition, c.name): c for c in self.chunks}

    def chunk(self, experiment: str, group: str, condition: str, name: str) -> Chunk:
        """Return the chunk with these names (``group``: a problem, or ``batch-NNN``;
        ``condition``: a condition, or ``stack-NNN``).  Snakemake asks for every job's
        chunk at every update of its DAG, so this is a lookup, not a search."""
        try:
            return self._chunk_index[(experiment, group, condition, name)]
        except KeyError:
            raise KeyError(
                f"no chunk {experiment}/{group}/{condition}/{name} in the plan"
            ) from None

    def tuning_of(self, chunk: Chunk) -> str | None:
        """Return the tuning experiment whose selection a chunk's condition takes, or None."""
        tuned = self.experiments[chunk.experiment].tuned
        # a stack holds one tuning experiment's conditions (Experiment.condition_groups)
        return next((tuned[c][0] for c in chunk.conditions if c in tuned), None)

    def problem_overrides(
        self, chunk: Chunk, selection: dict[str, list[str]] | None = None
    ) -> list[list[str]]:
        """Return the complete Hydra overrides (without output) of each (problem, condition)
        of a job, problem by problem (``selection``: the tuning's choice, for a tuned
        condition)."""
        experiment = self.experiments[chunk.experiment]
        return [
            [
                *experiment.overrides(problem, condition, selection),
                f"trials.first={chunk.first}",
                f"trials.count={chunk.count}",
            ]
            for problem in chunk.problems
            for condition in chunk.conditions
        ]

    def trial_overrides(
        self, chunk: Chunk, selection: dict[str, list[str]] | None = None
    ) -> list[str]:
        """Return the complete Hydra overrides of a one-problem job (without output)."""
        if chunk.batched:
            raise ValueError(
                f"{chunk.group}/{chunk.condition} of {chunk.experiment} simulates several "
                "problems or conditions"
            )
        return self.problem_overrides(chunk, selection)[0]

    def trial_files(self, experiment: str, pattern: str) -> list[str]:
        """Return ``pattern`` formatted for every chunk of ``experiment``."""
        return [
            pattern.format(
                experiment=c.experiment, problem=c.group, condition=c.condition, chunk=c.name
            )
            for c in self.experiments[experiment].chunks()
        ]

    def task_chunk(self, experiment: str) -> Chunk:
        """Return the experiment's first chunk of an untuned condition (its overrides are
        known before any job runs: the calibration uses its task)."""
        spec = self.experiments[experiment]
        for chunk in spec.chunks():
            if not any(c in spec.tuned for c in chunk.conditions):
                return chunk
        raise ValueError(f"experiment {experiment!r} has no untuned condition")

    def calibration_agent(
        self, experiment: str, selection: dict[str, list[str]] | None = None
    ) -> dict | None:
        """Return the agent fields (``agent.KEY=VALUE`` overrides, parsed as YAML) of the
        experiment's ``calibration_agent`` condition, for criterion 5 of its calibration
        (``selection``: the tuning's choice, for a tuned condition); None if it names none."""
        spec = self.experiments[experiment]
        name = spec.spec.get("calibration_agent")
        if name is None:
            return None
        if name in spec.tuned:
            tuning, group = spec.tuned[name]
            if selection is None or group not in selection:
                raise ValueError(f"calibration_agent {name!r} needs {tuning!r}'s selection")
            overrides = selection[group]
        else:
            overrides = spec.conditions[name]
        fields = {}
        for override in overrides:
            key, _, value = override.partition("=")
            if key == "agent" and value != "q_egreedy":
                raise ConfigError(
                    f"experiment {experiment!r}: calibration_agent={name!r} runs agent={value}; "
                    "criterion 5 is epsilon-greedy Q-learning's (agent=q_egreedy)"
                )
            if key.startswith("agent."):
                fields[key.removeprefix("agent.")] = yaml.safe_load(value)
        return fields

    def calibration_tuning(self, experiment: str) -> str | None:
        """Return the tuning experiment whose selection the calibration's agent takes."""
        spec = self.experiments[experiment]
        tuned = spec.tuned.get(spec.spec.get("calibration_agent"))
        return tuned[0] if tuned else None

    def calibration_trials(self, experiment: str) -> dict | None:
        """Return where criterion 5 of the experiment's calibration reads its trials: its own
        trials of its ``calibration_agent`` condition (``experiment``, ``condition``, the
        experiment's ``seed``), tuned on its tuning's seed; None if it names none."""
        spec = self.experiments[experiment]
        name = spec.spec.get("calibration_agent")
        if name is None:
            return None
        return {"experiment": experiment, "condition": name, "seed": spec.spec["seed"]}

    def tuning_experiments(self) -> list[str]:
        """Return the experiments that tune (have ``tuning`` groups)."""
        return [name for name, e in self.experiments.items() if e.tuning_groups]

    def tuning_spec(self, experiment: str) -> dict:
        """Return what :mod:`lsq.run.tuning` needs to select: the rule and every candidate."""
        spec = self.experiments[experiment]
        return {
            "experiment": experiment,
            "analysis": spec.spec["analysis"],
            "metric": spec.spec["tuning"]["select"]["metric"],
            "groups": {
                group: {c: spec.conditions[c] for c in names}
                for group, names in spec.tuning_groups.items()
            },
        }

    def recording_experiments(self) -> list[str]:
        """Return the experiments whose trial jobs also record every trial's last episode:
        those whose analysis shows motion (``trajectories``), tuning experiments aside
        (their candidates are summarised in the selection table instead)."""
        tuning = set(self.tuning_experiments())
        return [
            name
            for name in self.experiments
            if self.analysis_spec(name).trajectories and name not in tuning
        ]

    def robustness_experiments(self) -> list[str]:
        """Return the experiments with a ``robustness`` block (lsq.analysis.robustness)."""
        return [name for name, e in self.experiments.items() if "robustness" in e.spec]

    def robustness_spec(self, experiment: str) -> dict:
        """Return what :mod:`lsq.analysis.robustness` needs: the variants, the baselines, the
        analysis whose summaries the trials hold and the effect its power is sized for."""
        from lsq.analysis.robustness import EFFECT

        robust = self.experiments[experiment].spec["robustness"]
        return {
            "variants": list(robust["variants"]),
            "baselines": list(robust["baselines"]),
            "analysis": self.analysis(experiment),
            "effect": float(robust.get("power", {}).get("effect", EFFECT)),
        }

    def analysis(self, experiment: str) -> str:
        """Return the analysis kind of an experiment (bandit, bandit_grid, swing, ...)."""
        return self.experiments[experiment].spec["analysis"]

    def analysis_spec(self, experiment: str) -> registry.AnalysisSpec:
        """Return the declaration of an experiment's analysis (``lsq.registry``)."""
        return registry.analyses()[self.analysis(experiment)]

    def calibrated_experiments(self) -> list[str]:
        """Return the experiments the DAG runs their analysis's calibration study for (not
        a tuning experiment's: it runs the main experiment's task)."""
        tuning = set(self.tuning_experiments())
        return [
            e
            for e in self.experiments
            if self.analysis_spec(e).calibration is not None and e not in tuning
        ]


def _read_cache(path: str | Path, stamp: str) -> set[str]:
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return set()
    return set(data.get("valid", [])) if data.get("fingerprint") == stamp else set()


def _write_cache(path: str | Path, stamp: str, valid: set[str]) -> None:
    from lsq.io import write_text

    write_text(path, json.dumps({"fingerprint": stamp, "valid": sorted(valid)}))
