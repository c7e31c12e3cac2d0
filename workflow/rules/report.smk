# The self-contained HTML report: what was run, methods, results, claims, provenance.


rule run_config:
    output:
        "results/run/config.yaml",
    log:
        "results/logs/run_config.log",
    conda:
        "../envs/lsq.yaml"
    params:
        text=lambda w: yaml.safe_dump(config, sort_keys=False),
    run:
        from lsq.io import write_text

        write_text(output[0], params.text)


rule report:
    input:
        stats=expand(rules.stats.output, experiment=EXPERIMENTS),
        figures=expand(rules.figures.output, experiment=EXPERIMENTS),
        conditions=expand(rules.table.output.conditions, experiment=EXPERIMENTS),
        calibration=expand(rules.calibration.output, experiment=PLAN.calibrated_experiments()),
        tuning=expand("results/tuning/{experiment}.yaml", experiment=PLAN.tuning_experiments()),
        robustness=expand(
            "results/stats/{experiment}/robustness.csv",
            experiment=PLAN.robustness_experiments(),
        ),
        config="results/run/config.yaml",
        lock=REPO / "environment.lock",
        template=REPO / "paper/report.html.j2",
    output:
        "paper/build/report.html",
    log:
        "results/logs/report.log",
    conda:
        "../envs/lsq.yaml"
    params:
        python=PYTHON,
    shell:
        # the scale is the run config's own (a literal param here trips the linter)
        "{params.python} -m lsq.report.html --config {input.config:q} "
        "--lock {input.lock:q} --template {input.template:q} --results results "
        "--output {output:q} > {log:q} 2>&1"
