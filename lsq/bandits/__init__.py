"""K-armed Bernoulli bandits: LS and its baselines (docs/methods.md section 2).

``config`` holds the structured configs, ``agents`` the vectorised agents,
``simulate.run_chunk`` runs many trials at once, ``loop`` is the plain reference loop.
"""

from lsq.registry import AnalysisSpec, TaskSpec

BANDIT_SUMMARIES = ("regret", "accuracy")
TASK = TaskSpec(
    name="bandit",
    schema="lsq.bandits.config",
    family="lsq.bandits.config",
    simulator="lsq.bandits.simulate",
    analyses=(
        AnalysisSpec(
            "bandit",
            "step",
            ("regret", "accuracy"),
            BANDIT_SUMMARIES,
            True,
            "problem",
            "bandit",
            figure_names=("regret", "regret_log", "accuracy", "final_regret"),
        ),
        AnalysisSpec(
            "bandit_grid",
            "step",
            ("regret", "accuracy"),
            BANDIT_SUMMARIES,
            True,
            "experiment",
            "bandit_grid",
            figure_names=("grid_heatmap",),
        ),
    ),
    deciding={
        "bandit_target_vs_baseline": (("bandit_grid", "grid_heatmap"), ("bandit", "regret_log"))
    },
)
