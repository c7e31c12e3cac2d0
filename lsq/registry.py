"""The tasks: each package declares what the pipeline needs of it, ``PACKAGES`` lists them.

As dm_control's ``suite/__init__.py`` lists its domain modules and derives its tables
from each one's ``SUITE``, every package of ``PACKAGES`` declares ``TASK = TaskSpec(...)``
in its ``__init__.py`` (bandits: ``lsq.bandits``, the giant swing: ``lsq.swing``, ...),
and the pipeline's tables are derived from those declarations: the lockstep domains
(``lsq.engine.DOMAINS``), the config schemas and agent families
(``lsq.run.config.SCHEMA_MODULES``, ``AGENT_FAMILIES``), the simulators
(``lsq.run.trial.SIMULATORS``, ``THREADED``), the analyses (``lsq.analysis.stats.ANALYSES``), the
figures (``lsq.report.figures.FIGURES``, ``NEEDS_TRAJECTORIES``, ``expected_figures``) and the
report's levelled analyses and deciding figures (``lsq.report.html.LEVELLED``, ``DECIDING``).
Adding a task is a package with its ``TASK`` and its name in ``PACKAGES``.

A declaration is data (module names, summary names, figure names), so a domain package
imports only this module: the pipeline (``lsq.analysis.stats``, ``lsq.report.figures``,
...) resolves the names.  The packages are imported on first use (``tasks``), by name.

An analysis of a kind that several tasks have is made by its factory (``goal_analysis``,
``robustness_analysis``, ``sensitivity_analysis``, ``tuning_analysis``: the kind's time
axis, pairing, figures and Holm family, given the name and the summaries), any other as
an ``AnalysisSpec``.  Analyses that apply to any task (``SHARED_ANALYSES``: ``episodic``,
``task_tuning``, ``task_sensitivity``) are declared here; an analysis or judge that was
renamed is refused with its new name (``RENAMED_ANALYSES``; the judges' in ``lsq.analysis.claims``).
"""

from __future__ import annotations

import functools
import importlib
from dataclasses import dataclass, field

# The packages that declare tasks (each one's ``TASK``), in the order the tables list them.
PACKAGES = [
    "lsq.bandits",
    "lsq.swing",
    "lsq.acrobot",
    "lsq.cartpole",
    "lsq.acrobot_v1",
    "lsq.gym_task",
    "lsq.dm_suite",
]

# Per-trial summaries (``lsq.analysis.stats.SUMMARIES``, by name) that tasks share.
# The learning and loop summaries every lockstep domain has: the reward's (first) and the
# values', the late slope's and the greedy evaluations' (last).
LEARNING_SUMMARIES = ("final_reward", "learning_reward", "random_reward", "gain_over_random")
LOOP_SUMMARIES = ("q_change", "late_slope", "greedy_stagnant", "greedy_reward")
# A task with a goal region (dm_control's acrobot): the first success (tip held in the
# target) in place of the giant swing's rotations.
SUCCESS_SUMMARIES = (
    *LEARNING_SUMMARIES,
    "first_success_episode",
    "stagnant_fraction",
    "success_at_end",
    *LOOP_SUMMARIES,
    "greedy_success",
)
# The standard tasks with a goal (gymnasium's Acrobot-v1, dm_control's cartpole swing-up):
# the acrobot's summaries, and the success rate over the last 10 episodes (the
# learnability criterion's, docs/acrobot_v1.md).
GOAL_SUMMARIES = (*SUCCESS_SUMMARIES, "success_last_10")
# A task whose episodes end early: the goal's summaries and its episodes' lengths.
EPISODIC_SUMMARIES = (*GOAL_SUMMARIES, "learning_steps", "final_steps")
GOAL_CURVES = ("reward", "success", "stagnant", "q_change")
GREEDY_GOAL_CURVES = ("greedy_stagnant", "greedy_success")
GOAL_FIGURES = ("learning_curve", "first_success", "stagnant_loops")
SENSITIVITY_FIGURES = ("sensitivity_final_reward", "sensitivity_learning_reward")
SPECIFICATION_FIGURES = ("specification_curve_learning_reward",)


@dataclass(frozen=True)
class AnalysisSpec:
    """How to read one kind of results table (``lsq.analysis.stats.Analysis``) and draw it.

    ``summaries`` and ``sparse_curves``: as ``lsq.analysis.stats.Analysis``'s, the summaries by
    their names in ``lsq.analysis.stats.SUMMARIES``; ``figures``: the writer in
    ``lsq.report.figures.WRITERS``; ``figure_names``: the PNG stems it must write (the report
    refuses to build without them), ``per_condition``: file name patterns it writes per
    condition (``{}``: the condition); ``trajectories``: its writer reads recorded
    trajectories (``lsq.run.trajectories``); ``levelled``: the report gives the levelling of
    its conditions (``lsq.analysis.claims.levelling``); ``priority``: its experiments' jobs'
    scheduling priority in the DAG (2: a tuning, whose short jobs gate every tuned
    condition; 1: the longest jobs and chains, started first so that their chains overlap
    the other experiments' trials; 0: the rest; docs/performance.md); ``calibration``: the
    study the DAG runs for each of its experiments, whose criteria the report shows (a
    module with ``lsq.studies.swing_calibration``'s command line), or None.
    """

    name: str
    time: str
    curves: tuple[str, ...]
    summaries: tuple[str, ...]
    paired: bool
    holm_family: str
    figures: str
    sparse_curves: tuple[str, ...] = ()
    figure_names: tuple[str, ...] = ()
    per_condition: tuple[str, ...] = ()
    trajectories: bool = False
    levelled: bool = False
    priority: int = 0
    calibration: str | None = None


@dataclass(frozen=True)
class TaskSpec:
    """Everything the pipeline needs of one task (``task.name`` selects it).

    ``schema``: the module whose ``SCHEMAS`` holds the task's config (Hydra's
    ``task=<name>``); ``family``: the module whose ``SCHEMAS['agent']`` are the agents
    that run on it; ``simulator``: the module with ``run_chunk`` (and ``run_chunks``)
    (both by default the tabular TD agents and their learning loop, which every lockstep
    domain shares);
    ``engine``: the module with ``LockstepEngine(cfg, n_trials, threads=)`` (None: no
    lockstep engine); ``threaded``: its simulator takes MuJoCo's thread count;
    ``analyses``: the analyses of its own; ``deciding``: judge -> the (analysis, figure)
    pairs that decide it, in the order the report shows them.
    """

    name: str
    schema: str
    family: str = "lsq.td.config"
    simulator: str = "lsq.td.learn"
    engine: str | None = None
    threaded: bool = False
    analyses: tuple[AnalysisSpec, ...] = ()
    deciding: dict[str, tuple[tuple[str, str], ...]] = field(default_factory=dict)


# The analyses of each kind of experiment, by its name and per-trial summaries: what a
# task package declares (and the shared analyses below are).


def goal_analysis(
    name: str,
    summaries: tuple[str, ...],
    *,
    curves=GOAL_CURVES,
    figures: str = "goal_task",
    priority: int = 1,
) -> AnalysisSpec:
    """Return the main analysis of a task with a goal region: per episode, by problem,
    ``curves`` and the greedy evaluations' success and loops, the goal's figures
    (learning curve, first success, stagnant loops; writer ``figures``), levelled; its
    jobs among the first (``priority``)."""
    return AnalysisSpec(
        name,
        "episode",
        curves,
        summaries,
        False,
        "problem",
        figures,
        sparse_curves=GREEDY_GOAL_CURVES,
        figure_names=GOAL_FIGURES,
        levelled=True,
        priority=priority,
    )


def robustness_analysis(
    name: str, summaries: tuple[str, ...], *, curves=("reward",)
) -> AnalysisSpec:
    """Return a robustness experiment's analysis (``lsq.analysis.robustness``): LS-Q variants x
    domain variants against the tuned baselines, paired by trial there (same seed, same
    random first episode), and its specification curve."""
    return AnalysisSpec(
        name,
        "episode",
        curves,
        summaries,
        True,
        "experiment",
        "robustness",
        figure_names=SPECIFICATION_FIGURES,
        priority=1,
    )


def sensitivity_analysis(
    name: str, summaries: tuple[str, ...], *, levelled: bool = False
) -> AnalysisSpec:
    """Return the analysis of claim 4's sweeps (the sensitivity figures of the final and
    the learning reward); the random level (random_reward) is its relative range's zero."""
    return AnalysisSpec(
        name,
        "episode",
        ("reward",),
        summaries,
        False,
        "experiment",
        "sensitivity",
        figure_names=SENSITIVITY_FIGURES,
        levelled=levelled,
    )


def tuning_analysis(name: str, summaries: tuple[str, ...]) -> AnalysisSpec:
    """Return an equal tuning's analysis (``lsq.run.tuning``): every candidate's summaries; no
    target, so no tests."""
    return AnalysisSpec(
        name, "episode", ("reward",), summaries, False, "experiment", "tuning", priority=2
    )


# Analyses of any task (declared by no package).
SHARED_ANALYSES = (
    # a task whose episodes end early (Acrobot-v1, any gymnasium environment): the
    # learning curve is steps per episode, as Sutton and Barto plot Acrobot-v1's
    goal_analysis(
        "episodic", EPISODIC_SUMMARIES, curves=("steps", *GOAL_CURVES), figures="episodic"
    ),
    # equal tuning and claim 4's sweeps on any lockstep task: the summaries every
    # domain's table has, the learning ones
    tuning_analysis("task_tuning", LEARNING_SUMMARIES),
    sensitivity_analysis("task_sensitivity", LEARNING_SUMMARIES),
)
SHARED_DECIDING = {
    "learns_faster": (("episodic", "learning_curve"),),
    "avoids_stagnant_loops": (("episodic", "stagnant_loops"), ("episodic", "first_success")),
    "needs_no_tuning": (("task_sensitivity", "sensitivity_final_reward"),),
}
# Old analysis name -> its new one (a config naming the old one is refused with the new).
RENAMED_ANALYSES = {"gymnasium": "episodic", "acrobot_v1": "episodic"}


@functools.lru_cache(maxsize=8)
def _load(packages: tuple[str, ...]) -> tuple[TaskSpec, ...]:
    specs = []
    for package in packages:
        spec = getattr(importlib.import_module(package), "TASK", None)
        if not isinstance(spec, TaskSpec):
            raise TypeError(f"package {package!r} (lsq.registry.PACKAGES) declares no TASK")
        specs.append(spec)
    names = [spec.name for spec in specs]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ValueError(f"tasks {twice} are declared by more than one package")
    return tuple(specs)


def tasks() -> dict[str, TaskSpec]:
    """Return {task name: its TaskSpec} of every package of ``PACKAGES``, in order."""
    return {spec.name: spec for spec in _load(tuple(PACKAGES))}


def task(name: str) -> TaskSpec:
    """Return the TaskSpec of task ``name``; ValueError naming the known tasks if none."""
    known = tasks()
    if name not in known:
        raise ValueError(f"task {name!r} is not one of {sorted(known)}")
    return known[name]


def analyses() -> dict[str, AnalysisSpec]:
    """Return {analysis name: its AnalysisSpec}: every task's, then the shared ones."""
    out: dict[str, AnalysisSpec] = {}
    for spec in [a for t in tasks().values() for a in t.analyses] + list(SHARED_ANALYSES):
        if spec.name in out:
            raise ValueError(f"analysis {spec.name!r} is declared twice")
        out[spec.name] = spec
    return out


def deciding() -> dict[str, tuple[tuple[str, str], ...]]:
    """Return judge -> its deciding (analysis, figure) pairs: every task's, then the
    shared analyses' (each pair once)."""
    out: dict[str, dict[tuple[str, str], None]] = {}
    for table in [t.deciding for t in tasks().values()] + [SHARED_DECIDING]:
        for judge, pairs in table.items():
            out.setdefault(judge, {}).update(dict.fromkeys(pairs))
    return {judge: tuple(pairs) for judge, pairs in out.items()}


def renamed(kind: str, name, renames: dict[str, str]) -> str:
    """Return the sentence that refuses the old ``kind`` name ``name`` ("judge
    'swing_learns_faster' was renamed 'learns_faster'"), or '' if it was not renamed."""
    if isinstance(name, str) and name in renames:
        return f"{kind} {name!r} was renamed {renames[name]!r}"
    return ""
