# Input functions shared by the rules.


def trajectories_of(wildcards):
    """The recorded motion (one file per condition), for the experiments whose figures
    show it."""
    experiment = wildcards.experiment
    if PLAN.analysis(experiment) in ("swing",):
        conditions = PLAN.experiments[experiment].conditions
        return {
            "trajectories": [f"results/trajectories/{experiment}/{c}.parquet" for c in conditions]
        }
    return {}


def swing_experiments():
    """The experiments whose domain calibration the report shows."""
    return [e for e in EXPERIMENTS if PLAN.analysis(e) == "swing"]


def chain_priority(wildcards):
    """Jobs of the experiments with the longest chain after their trials (table, stats,
    the trajectories' re-simulation, figures) run first, so the chain overlaps the other
    experiments' trials instead of trailing them."""
    return 1 if PLAN.analysis(wildcards.experiment) == "swing" else 0
