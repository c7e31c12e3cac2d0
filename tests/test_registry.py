"""One registration per task (lsq.registry): the pipeline's tables are derived from the
packages' declarations, a task declared by a package that exists only in this test runs
through the plan, a trial, the statistics and a claim's verdict, and an old judge or
analysis name is refused with its new one.

The test's task is a chain walk in numpy: states 0 .. 4, action 1 steps right and 0 left
(not below 0), reward -1 per step, reaching 4 ends the episode (the goal).
"""

from __future__ import annotations

import importlib.util
import sys
import textwrap

import pandas as pd
import pytest
from hydra.core.config_store import ConfigStore

from lsq import engine, registry
from lsq.analysis import claims, stats, summary
from lsq.report import figures
from lsq.report import html as report
from lsq.run import config, trial
from lsq.run.plan import Plan
from lsq.validation import ConfigError

PACKAGE = "chain_walk_task"
FILES = {
    "__init__.py": '''
        """A chain walk: the test's task (tests/test_registry.py)."""

        from lsq.registry import LEARNING_SUMMARIES, AnalysisSpec, TaskSpec

        TASK = TaskSpec(
            name="chain_walk",
            schema="chain_walk_task.config",
            family="lsq.td.config",
            simulator="lsq.td.learn",
            engine="chain_walk_task.engine",
            analyses=(
                AnalysisSpec(
                    "chain_walk",
                    "episode",
                    ("steps", "reward", "success", "stagnant", "q_change"),
                    (*LEARNING_SUMMARIES, "first_success_episode", "learning_steps"),
                    False,
                    "problem",
                    "episodic",
                    figure_names=("learning_curve",),
                    levelled=True,
                ),
            ),
            deciding={"learns_faster": (("chain_walk", "learning_curve"),)},
        )
    ''',
    "config.py": """
        from dataclasses import dataclass

        from lsq.protocol import evaluated_after


        @dataclass
        class ChainWalkConfig:
            name: str = "chain_walk"
            length: int = 4
            episode_steps: int = 12
            episodes: int = 8
            random_episodes: int = 1
            greedy_evaluations: int = 0
            control_period: float = 1.0

            def evaluated_after(self, episode: int) -> bool:
                return evaluated_after(self, episode)


        SCHEMAS = {"task": {"chain_walk": ChainWalkConfig}}
    """,
    "engine.py": """
        import numpy as np

        from lsq.engine import StepOutcome


        class ChainDomain:
            has_target = True
            terminates = True
            reward_bounds = (-1.0, 0.0)
            dropped_columns = ("forward_rotations", "backward_rotations", "rotations",
                               "first_swing_step", "giant_swing")
            greedy_columns = {"greedy_reward": "total_reward", "greedy_steps": "steps",
                              "greedy_success": "success"}

            def __init__(self, cfg):
                self.cfg = cfg

            def metric_options(self):
                return {"window": 4, "max_period": 2, "success_steps": 1}

            def draw_initial(self, rngs):
                return None

            def observe(self, position, out):
                out.states[...] = position
                out.rewards[...] = -1.0
                out.angle[...] = 0.0
                out.velocity[...] = 0.0
                np.equal(position, self.cfg.length, out=out.at_target)
                np.copyto(out.terminal, out.at_target)


        class LockstepEngine:
            def __init__(self, cfg, n_trials, *, threads=1):
                self.cfg, self.domain, self.n_trials = cfg, ChainDomain(cfg), n_trials
                self.n_states, self.n_actions = cfg.length + 1, 2
                self.position = np.zeros(n_trials, dtype=np.int64)
                self.outcome = self._outcome(n_trials)

            @staticmethod
            def _outcome(n):
                return StepOutcome(
                    states=np.zeros(n, dtype=np.int64), rewards=np.zeros(n),
                    angle=np.zeros(n), velocity=np.zeros(n), at_target=np.zeros(n, bool),
                    terminal=np.zeros(n, bool),
                )

            def reset(self, initial=None):
                self.position[...] = 0
                self.domain.observe(self.position, self.outcome)
                self.outcome.rewards[...] = 0.0
                return self.outcome.states.copy()

            def reset_trials(self, mask, initial=None):
                self.position[mask] = 0
                out = self._outcome(len(self.position))
                self.domain.observe(self.position, out)
                for name in ("states", "angle", "velocity", "at_target", "terminal"):
                    getattr(self.outcome, name)[mask] = getattr(out, name)[mask]
                self.outcome.rewards[mask] = 0.0

            def step(self, actions):
                self.position += np.where(actions == 1, 1, -1)
                np.clip(self.position, 0, self.cfg.length, out=self.position)
                self.domain.observe(self.position, self.outcome)
                return self.outcome

            def __enter__(self):
                return self

            def __exit__(self, *exc):
                pass
    """,
}


@pytest.fixture
def chain_walk(tmp_path, monkeypatch):
    """The chain walk's package on sys.path and in lsq.registry.PACKAGES; its Hydra option
    ``task=chain_walk`` (what a task YAML under config/hydra/task gives a real task)."""
    package = tmp_path / PACKAGE
    package.mkdir()
    for name, source in FILES.items():
        (package / name).write_text(textwrap.dedent(source).lstrip())
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(registry, "PACKAGES", [*registry.PACKAGES, PACKAGE])
    from chain_walk_task.config import ChainWalkConfig

    ConfigStore.instance().store(group="task", name="chain_walk", node=ChainWalkConfig)
    yield
    for name in [m for m in sys.modules if m == PACKAGE or m.startswith(PACKAGE + ".")]:
        del sys.modules[name]


EXPERIMENT = {
    "analysis": "chain_walk",
    "seed": 7,
    "target": "ls_q",
    "trial": ["task=chain_walk"],
    "conditions": {
        "ls_q": ["agent=ls_q", "agent.gamma=0.9"],
        "q_egreedy": ["agent=q_egreedy", "agent.epsilon=0.3", "agent.gamma=0.9"],
    },
    "scales": {"smoke": {"trials": 6, "chunk": 3}},
}
CLAIM = {
    "statement": "LS-Q learns the chain walk faster than epsilon-greedy Q-learning.",
    "judge": "learns_faster",
    "experiments": ["chain"],
    "target": "ls_q",
    "baseline": "q_egreedy",
    "first": "first_success_episode",
}


def test_a_package_only_this_test_has_runs_through_plan_trial_stats_and_claim(chain_walk):
    # every table is derived from the declarations, the new task's entries included
    assert engine.DOMAINS["chain_walk"] == "chain_walk_task.engine"
    assert "chain_walk_task.config" in config.SCHEMA_MODULES
    assert config.AGENT_FAMILIES["chain_walk"] == "lsq.td.config"
    assert trial.SIMULATORS["chain_walk"] == "lsq.td.learn"
    assert "chain_walk" not in trial.THREADED
    assert "chain_walk" in stats.ANALYSES and "chain_walk" in report.LEVELLED
    assert figures.FIGURES["chain_walk"] is figures.episodic_figures
    assert figures.expected_figures("chain_walk", ["ls_q"]) == ["learning_curve.png"]
    assert ("chain_walk", "learning_curve") in report.DECIDING["learns_faster"]

    # the plan: validated (every condition composed by Hydra), its chunks
    plan = Plan({"experiments": {"chain": EXPERIMENT}, "claims": {"c": CLAIM}}, scale="smoke")
    chunks = plan.experiments["chain"].chunks()
    assert len(chunks) == 4  # two conditions x two chunks of three trials

    # the trials: lsq.run.trial's dispatch to the task's simulator and engine
    cfgs = [config.compose([*plan.trial_overrides(chunk), "progress=false"]) for chunk in chunks]
    table = pd.concat(trial.run_many(cfgs), ignore_index=True)
    assert len(table) == 2 * 6 * 8  # conditions x trials x episodes
    assert set(table["condition"]) == {"ls_q", "q_egreedy"}
    assert table["steps"].between(4, 12).all()  # the goal is 4 steps away, 12 the limit

    # the statistics of its analysis, and a claim's verdict and headline from them
    out = stats.analyse(table, "chain_walk", "ls_q")
    assert set(out["final"]["metric"]) >= {"learning_reward", "first_success_episode"}
    assert not out["tests"].empty
    evidence = {
        "chain": claims.Evidence(
            "chain", "chain_walk", out["tests"], out["final"], out["curves"], trials=out["trials"]
        )
    }
    verdict = claims.judge(CLAIM, evidence)
    judged = (claims.REPLICATES, claims.PARTLY, claims.FAILS, claims.NOT_TESTABLE)
    assert verdict.verdict in judged, verdict.summary
    view = summary.summarise(CLAIM, verdict, claims.on_problem(CLAIM, evidence))
    assert view.headline
    assert summary.claim_title("c", CLAIM).startswith("ls_q learns faster")


def test_the_declarations_give_the_tables_the_pipeline_had():
    assert engine.DOMAINS == {
        "giant_swing": "lsq.swing.engine",
        "acrobot": "lsq.acrobot.engine",
        "cartpole": "lsq.cartpole.engine",
        "acrobot_v1": "lsq.acrobot_v1.engine",
        "gymnasium": "lsq.gym_task.engine",
        "dm_suite": "lsq.dm_suite.engine",
    }
    assert config.SCHEMA_MODULES == (
        "lsq.bandits.config", "lsq.swing.config", "lsq.acrobot.config", "lsq.cartpole.config",
        "lsq.acrobot_v1.config", "lsq.gym_task.config", "lsq.dm_suite.config", "lsq.td.config",
    )  # fmt: skip
    assert config.AGENT_FAMILIES["bandit"] == "lsq.bandits.config"
    assert trial.SIMULATORS["bandit"] == "lsq.bandits.simulate"
    assert trial.THREADED == ("giant_swing", "acrobot", "cartpole")
    assert figures.needs_trajectories() == {"swing"} == set(figures.NEEDS_TRAJECTORIES)
    assert set(stats.ANALYSES) == set(figures.FIGURES)
    assert report.DECIDING["bandit_target_vs_baseline"] == (
        ("bandit_grid", "grid_heatmap"),
        ("bandit", "regret_log"),
    )


def test_a_package_without_a_task_or_a_task_declared_twice_is_refused(tmp_path, monkeypatch):
    (tmp_path / "no_task_here").mkdir()
    (tmp_path / "no_task_here" / "__init__.py").write_text("")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(registry, "PACKAGES", [*registry.PACKAGES, "no_task_here"])
    with pytest.raises(TypeError, match="'no_task_here' .* declares no TASK"):
        registry.tasks()
    monkeypatch.setattr(registry, "PACKAGES", [*registry.PACKAGES[:-1], "lsq.swing"])
    with pytest.raises(ValueError, match=r"tasks \['giant_swing'\] are declared by more"):
        registry.tasks()
    sys.modules.pop("no_task_here", None)


def minimal_config(analysis: str = "bandit", judge: str = "bandit_target_vs_baseline") -> dict:
    return {
        "experiments": {
            "b": {
                "analysis": analysis,
                "seed": 1,
                "target": "ls",
                "trial": ["task=bandit"],
                "conditions": {"ls": ["agent=ls"], "ucb": ["agent=ucb1_tuned"]},
                "scales": {"smoke": {"trials": 2, "chunk": 2}},
            }
        },
        "claims": {
            "c": {
                "statement": "s",
                "judge": judge,
                "experiments": ["b"],
                "target": "ls",
                "baseline": "ucb",
            }  # fmt: skip
        },
    }


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("swing_learns_faster", "learns_faster"),
        ("swing_avoids_stagnant_loops", "avoids_stagnant_loops"),
        ("swing_needs_no_tuning", "needs_no_tuning"),
    ],
)
def test_an_old_judge_name_is_refused_with_its_new_name(old, new):
    with pytest.raises(ConfigError, match=f"claim 'c': judge '{old}' was renamed '{new}'"):
        Plan(minimal_config(judge=old), scale="smoke", validate=False)
    with pytest.raises(ValueError, match=f"judge '{old}' was renamed '{new}'"):
        claims.judge({"judge": old}, {})


@pytest.mark.parametrize("old", ["gymnasium", "acrobot_v1"])
def test_an_old_analysis_name_is_refused_with_its_new_name(old):
    message = f"experiment 'b': analysis '{old}' was renamed 'episodic'"
    with pytest.raises(ConfigError, match=message):
        Plan(minimal_config(analysis=old), scale="smoke", validate=False)
    with pytest.raises(ConfigError, match=f"analysis '{old}' was renamed 'episodic'"):
        stats.analyse(pd.DataFrame(), old, "")


def test_an_unknown_analysis_is_refused_naming_the_known_ones():
    with pytest.raises(ConfigError, match=r"analysis='nope' is not one of \[.*'episodic'"):
        Plan(minimal_config(analysis="nope"), scale="smoke", validate=False)


def test_the_dag_tables_of_the_analyses_are_declared():
    """The workflow's job priorities, its calibration jobs and its trajectory inputs read
    the analyses' declarations (``priority``, ``calibration``, ``trajectories``), not
    their names: the tunings first, then the long main and robustness experiments; the
    giant swing's main analysis alone records trajectories and has a calibration study."""
    known = registry.analyses()
    by_priority = {
        level: {n for n, spec in known.items() if spec.priority == level} for level in (0, 1, 2)
    }
    assert by_priority[2] == {"swing_tuning", "task_tuning"}
    assert by_priority[1] == {
        "swing", "swing_robustness", "acrobot_v1_robustness", "cartpole_robustness",
        "episodic", "cartpole",
    } | ({"dm_suite"} & set(known))  # fmt: skip
    assert {n for n, s in known.items() if s.trajectories} == {"swing"}
    assert {n: s.calibration for n, s in known.items() if s.calibration} == {
        "swing": "lsq.studies.swing_calibration"
    }
    assert importlib.util.find_spec(known["swing"].calibration) is not None


def test_the_plan_names_the_calibrated_experiments(config):
    from lsq.run.plan import Plan

    plan = Plan(config, "smoke", validate=False)
    assert plan.calibrated_experiments() == ["swing"]  # not its tuning, robustness, sweeps
    assert plan.analysis_spec("swing_robustness").priority == 1
