# One job per chunk of trials: `python -m lsq.run.trial` with the chunk's Hydra overrides, or,
# for an experiment with `batch`, `python -m lsq.run.batch` for several problems at once (and
# for one with `tuning.stack`, for a tuning group's candidates at once).


# A batch-NNN problem directory or a stack-NNN condition directory (never a problem's or a
# condition's name: lsq.run.plan refuses those) is a batch job; an experiment whose figures
# show motion (RECORDING) runs the recording variants of both rules.
ruleorder: trial_batch_recorded > trial_recorded > trial_batch > trial


rule trial:
    input:
        unpack(tuning_input),
    output:
        table=f"{TRIAL}.parquet",
        config=f"{TRIAL}.yaml",
    log:
        f"results/logs/trials/{CHUNK}.log",
    benchmark:
        f"results/benchmarks/trials/{CHUNK}.tsv"
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    threads: 1
    params:
        python=PYTHON,
        overrides=lambda w: PLAN.trial_overrides(
            PLAN.chunk(w.experiment, w.problem, w.condition, w.chunk), chunk_selection(w)
        ),
        motion=lambda w, output: (
            f"motion={shlex.quote(output.motion)}" if "motion" in output.keys() else ""
        ),
    shell:
        "{params.python} -m lsq.run.trial {params.overrides:q} threads={threads} "
        "output={output.table:q} {params.motion} > {log:q} 2>&1"


# The trial jobs of an experiment whose figures show motion also write every trial's last
# learning episode, step by step (lsq.run.trajectories picks the chosen trials from it).
use rule trial as trial_recorded with:
    output:
        table=f"{TRIAL}.parquet",
        config=f"{TRIAL}.yaml",
        motion=f"{TRIAL}.motion.parquet",
    wildcard_constraints:
        experiment=RECORDING_REGEX,


rule trial_batch:
    input:
        unpack(tuning_input),
    output:
        table=f"{TRIAL}.parquet",
        config=f"{TRIAL}.yaml",
    log:
        f"results/logs/trials/{CHUNK}.log",
    benchmark:
        f"results/benchmarks/trials/{CHUNK}.tsv"
    wildcard_constraints:
        problem=BATCH_JOB_REGEX,
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    threads: 1
    params:
        python=PYTHON,
        problems=lambda w: [
            f"--problem={json.dumps(overrides)}"
            for overrides in PLAN.problem_overrides(
                PLAN.chunk(w.experiment, w.problem, w.condition, w.chunk), chunk_selection(w)
            )
        ],
        motion=lambda w, output: (
            f"--motion {shlex.quote(output.motion)}" if "motion" in output.keys() else ""
        ),
    shell:
        "{params.python} -m lsq.run.batch {params.problems:q} --threads {threads} "
        "--output {output.table:q} {params.motion} > {log:q} 2>&1"


use rule trial_batch as trial_batch_recorded with:
    output:
        table=f"{TRIAL}.parquet",
        config=f"{TRIAL}.yaml",
        motion=f"{TRIAL}.motion.parquet",
    wildcard_constraints:
        problem=BATCH_JOB_REGEX,
        experiment=RECORDING_REGEX,


rule table:
    input:
        tables=lambda w: PLAN.trial_files(w.experiment, f"{TRIAL}.parquet"),
        configs=lambda w: PLAN.trial_files(w.experiment, f"{TRIAL}.yaml"),
    output:
        table="results/tables/{experiment}.parquet",
        conditions="results/tables/{experiment}.conditions.yaml",
    log:
        "results/logs/tables/{experiment}.log",
    benchmark:
        "results/benchmarks/tables/{experiment}.tsv"
    priority: chain_priority
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
    shell:
        "{params.python} -m lsq.run.tables --output {output.table:q} --conditions {output.conditions:q} "
        "{input.tables:q} > {log:q} 2>&1"
