# One job per chunk of trials: `python -m lsq.run.trial` with the chunk's Hydra overrides, or,
# for an experiment with `batch`, `python -m lsq.run.batch` for several problems at once (and
# for one with `tuning.stack`, for a tuning group's candidates at once).


# A batch-NNN problem directory or a stack-NNN condition directory (never a problem's or a
# condition's name: lsq.run.plan refuses those) is a batch job.
ruleorder: trial_batch > trial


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
    shell:
        "{params.python} -m lsq.run.trial {params.overrides:q} threads={threads} "
        "output={output.table:q} > {log:q} 2>&1"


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
    shell:
        "{params.python} -m lsq.run.batch {params.problems:q} --threads {threads} "
        "--output {output.table:q} > {log:q} 2>&1"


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
