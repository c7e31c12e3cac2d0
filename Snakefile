# lsq: rebuild every result, figure and the report of the LS-Q replication.
#   snakemake --cores 2                      (paper scale, the default)
#   snakemake --cores 2 --config scale=smoke (smoke | quick | paper)
# What runs is declared in config/config.yaml; how a trial runs in config/hydra/.
import json
import shlex
from pathlib import Path

import yaml

from snakemake.utils import min_version, validate

from lsq.plan import BATCH_REGEX, NAME_REGEX, Plan

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")
PLAN = Plan(config, cache=".snakemake/lsq-validated.json")
REPO = Path(workflow.basedir)
# Jobs run `python -m lsq.<step>` with the python on PATH: .venv's (the Makefile puts it
# first), or the conda env's with --use-conda; lsq imports from the working directory.
EXPERIMENTS = list(PLAN.experiments)

# A chunk's directory is its problem, or batch-NNN for a job of several problems.
CHUNK = "{experiment}/{problem}/{condition}/{chunk}"
TRIAL = f"results/trials/{CHUNK}"


wildcard_constraints:
    experiment=NAME_REGEX,
    problem=NAME_REGEX,
    condition=NAME_REGEX,
    chunk="chunk-[0-9]+",


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/trials.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        "paper/build/report.html",
