# Input functions shared by the rules.


def trajectories_of(wildcards):
    """The recorded motion, for the experiments whose figures show it."""
    if PLAN.analysis(wildcards.experiment) in ("swing",):
        return {"trajectories": f"results/trajectories/{wildcards.experiment}.parquet"}
    return {}


def swing_experiments():
    """The experiments whose domain calibration the report shows."""
    return [e for e in EXPERIMENTS if PLAN.analysis(e) == "swing"]


def trial_priority(wildcards):
    """Trials of the experiments whose results feed the longest chain of later jobs
    (table, stats, trajectories re-simulation, figures) start first."""
    return 1 if PLAN.analysis(wildcards.experiment) == "swing" else 0
