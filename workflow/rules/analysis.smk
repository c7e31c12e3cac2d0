# Statistics with confidence intervals and tests, then the figures, per experiment.
from lsq.report.palette import experiment_colours


rule stats:
    input:
        "results/tables/{experiment}.parquet",
    output:
        curves="results/stats/{experiment}/curves.csv",
        final="results/stats/{experiment}/final.csv",
        tests="results/stats/{experiment}/tests.csv",
        trials="results/stats/{experiment}/trials.csv",
    log:
        "results/logs/stats/{experiment}.log",
    benchmark:
        "results/benchmarks/stats/{experiment}.tsv"
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
        analysis=lambda w: PLAN.analysis(w.experiment),
        # one condition, or several as a,b (names have no commas)
        target=lambda w: ",".join(PLAN.experiments[w.experiment].targets),
    shell:
        "{params.python} -m lsq.analysis.stats --analysis {params.analysis:q} --target={params.target:q} "
        "--outdir results/stats/{wildcards.experiment} {input:q} > {log:q} 2>&1"


rule robustness:
    input:
        trials="results/stats/{experiment}/trials.csv",
    output:
        "results/stats/{experiment}/robustness.csv",
    log:
        "results/logs/robustness/{experiment}.log",
    benchmark:
        "results/benchmarks/robustness/{experiment}.tsv"
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
        # the variants and baselines, declared in config.yaml (lsq.analysis.robustness)
        spec=lambda w: json.dumps(PLAN.robustness_spec(w.experiment)),
    shell:
        "{params.python} -m lsq.analysis.robustness --trials {input.trials:q} --spec {params.spec:q} "
        "--output {output:q} > {log:q} 2>&1"


rule calibration:
    input:
        unpack(calibration_input),
        # criterion 5's trials: the experiment's own (its calibration_agent condition)
        trials=calibration_trials_file,
    output:
        "results/calibration/{experiment}.json",
    log:
        "results/logs/calibration/{experiment}.log",
    benchmark:
        "results/benchmarks/calibration/{experiment}.tsv"
    # criteria 1-3 (a minute at paper scale) after the experiment's statistics, and the
    # report waits for it: not the DAG's last job
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
        # the study its analysis declares (lsq.registry: the giant swing's criteria)
        study=lambda w: PLAN.analysis_spec(w.experiment).calibration,
        # the task of the experiment's first (problem, untuned condition): no trial needs
        # to finish
        overrides=lambda w: json.dumps(PLAN.problem_overrides(PLAN.task_chunk(w.experiment))[0]),
        # smoke: small versions of criteria 1-3; quick: criterion 1 on 10 seeds, not 100
        size={"smoke": "--quick", "quick": "--stability-seeds 10"}.get(PLAN.scale, ""),
        # criterion 5's agent: the experiment's calibration_agent (the tuned epsilon-greedy)
        agent=calibration_agent,
        # ... and its trials: the experiment's own, read from its per-trial summaries
        learned=calibration_trials,
    shell:
        "{params.python} -m {params.study} {params.size} --skip-q --threads 1 "
        "--overrides {params.overrides:q} {params.agent:q} {params.learned:q} "
        "--json {output:q} > {log:q} 2>&1"


rule trajectories:
    input:
        motion=lambda w: PLAN.trial_files(w.experiment, f"{TRIAL}.motion.parquet"),
        table="results/tables/{experiment}.parquet",
        conditions="results/tables/{experiment}.conditions.yaml",
        trials="results/stats/{experiment}/trials.csv",
    output:
        "results/trajectories/{experiment}.parquet",
    log:
        "results/logs/trajectories/{experiment}.log",
    benchmark:
        "results/benchmarks/trajectories/{experiment}.tsv"
    wildcard_constraints:
        experiment=RECORDING_REGEX,
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
    shell:
        "{params.python} -m lsq.run.trajectories --motion {input.motion:q} --table {input.table:q} "
        "--conditions {input.conditions:q} --trials {input.trials:q} "
        "--output {output:q} > {log:q} 2>&1"


rule figures:
    input:
        unpack(trajectories_of),
        unpack(robustness_of),
        table="results/tables/{experiment}.parquet",
        conditions="results/tables/{experiment}.conditions.yaml",
        stats=rules.stats.output,
    output:
        report(
            directory("results/figures/{experiment}"),
            patterns=["{name}.png"],
            caption="../report/figures.rst",
            category="{experiment}",
        ),
    log:
        "results/logs/figures/{experiment}.log",
    benchmark:
        "results/benchmarks/figures/{experiment}.tsv"
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
        analysis=lambda w: PLAN.analysis(w.experiment),
        # one colour per condition in every figure (lsq.report.palette: read from the config)
        colours=lambda w: json.dumps(experiment_colours(config, w.experiment)),
        trajectories=lambda w, input: (
            "--trajectories " + " ".join(map(shlex.quote, input.trajectories))
            if "trajectories" in input.keys()
            else ""
        ),
    shell:
        "{params.python} -m lsq.report.figures --analysis {params.analysis:q} --table {input.table:q} "
        "--conditions {input.conditions:q} {params.trajectories} --colours {params.colours:q} "
        "--stats results/stats/{wildcards.experiment} --outdir {output:q} > {log:q} 2>&1"


checkpoint tuning:
    input:
        trials="results/stats/{experiment}/trials.csv",
    output:
        "results/tuning/{experiment}.yaml",
    log:
        "results/logs/tuning/{experiment}.log",
    # the selection gates every tuned condition: without a priority of its own it waited
    # behind every ready priority-1 trial job (13 of minutes each at paper scale)
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
        # the selection rule and every candidate, declared in config.yaml (lsq.run.tuning)
        spec=lambda w: json.dumps(PLAN.tuning_spec(w.experiment)),
    shell:
        "{params.python} -m lsq.run.tuning --trials {input.trials:q} --spec {params.spec:q} "
        "--output {output:q} > {log:q} 2>&1"
