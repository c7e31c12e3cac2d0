# Input functions shared by the rules.


def trajectories_of(wildcards):
    """The chosen trials' recorded motion, for the experiments whose figures show it."""
    if wildcards.experiment in RECORDING:
        return {"trajectories": [f"results/trajectories/{wildcards.experiment}.parquet"]}
    return {}


def robustness_of(wildcards):
    """A robustness experiment's figures draw its specification curves (lsq.analysis.robustness)."""
    if wildcards.experiment in PLAN.robustness_experiments():
        return {"robustness": f"results/stats/{wildcards.experiment}/robustness.csv"}
    return {}


def chain_priority(wildcards):
    """Longest first, as each analysis declares (``lsq.registry.AnalysisSpec.priority``):
    the tunings' short jobs gate every tuned condition (2); the main experiments' and the
    robustness studies' long jobs and chains after their trials (table, stats, the
    trajectories' re-simulation, figures) start before the short ones (1), which fill the
    two cores at the end instead of a long job trailing alone (docs/performance.md)."""
    return PLAN.analysis_spec(wildcards.experiment).priority


def _tuned_selection_file(wildcards):
    """The selection file a chunk's tuned condition waits for, or None if not tuned."""
    chunk = PLAN.chunk(
        wildcards.experiment, wildcards.problem, wildcards.condition, wildcards.chunk
    )
    tuning = PLAN.tuning_of(chunk)
    return None if tuning is None else checkpoints.tuning.get(experiment=tuning).output[0]


def tuning_input(wildcards):
    """A tuned condition's chunk needs its tuning experiment's selection (a checkpoint)."""
    path = _tuned_selection_file(wildcards)
    return {} if path is None else {"tuning": path}


def chunk_selection(wildcards):
    """The tuning's choice (group -> overrides) for a tuned condition's chunk, else None.

    Evaluated only once the checkpoint is done: until then ``tuning_input`` defers the job.
    """
    path = _tuned_selection_file(wildcards)
    return None if path is None else read_selection(path)


def _calibration_selection_file(wildcards):
    """The selection file criterion 5's agent takes (its calibration_agent is tuned), or None."""
    tuning = PLAN.calibration_tuning(wildcards.experiment)
    return None if tuning is None else checkpoints.tuning.get(experiment=tuning).output[0]


def calibration_input(wildcards):
    """The calibration waits for the selection its criterion-5 agent takes, if tuned."""
    path = _calibration_selection_file(wildcards)
    return {} if path is None else {"tuning": path}


def calibration_trials_file(wildcards):
    """The per-trial summaries criterion 5 is judged on (the experiment's own, if it names
    a calibration_agent), else none."""
    if PLAN.calibration_trials(wildcards.experiment) is None:
        return []
    return f"results/stats/{wildcards.experiment}/trials.csv"


def calibration_agent(wildcards):
    """``--agent JSON`` for criterion 5 (the experiment's calibration_agent), or nothing."""
    path = _calibration_selection_file(wildcards)
    selection = None if path is None else read_selection(path)
    fields = PLAN.calibration_agent(wildcards.experiment, selection)
    return [] if fields is None else ["--agent", json.dumps(fields)]


def calibration_trials(wildcards):
    """``--trials CSV --experiment E --condition C --seed N``: criterion 5 from the
    experiment's own trials of its calibration_agent; without one, ``--skip-learnable``
    (the DAG does not simulate criterion 5's trials)."""
    source = PLAN.calibration_trials(wildcards.experiment)
    if source is None:
        return ["--skip-learnable"]
    trials = ["--trials", calibration_trials_file(wildcards)]
    return [*trials, *(f"--{key}={value}" for key, value in source.items())]
