# lsq: rebuild every result, figure and the report of the LS-Q replication.
#   snakemake --cores 2                      (paper scale, the default)
#   snakemake --cores 2 --config scale=smoke (smoke | quick | paper)
# What runs is declared in config/config.yaml; how a trial runs in config/hydra/.
import json
import shlex
import sys
from pathlib import Path

import yaml

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate
from snakemake_interface_executor_plugins.settings import DeploymentMethod

min_version("9.0")

try:  # the packages the plan and every job need, in the interpreter running Snakemake
    import dm_control, hydra, mujoco, pandas  # noqa: F401

    from lsq.run.plan import BATCH_JOB_REGEX, NAME_REGEX, Plan, load_config_file
    from lsq.run.tuning import read_selection
except ImportError as error:
    raise WorkflowError(
        f"Snakemake runs on {sys.executable}, which cannot import {error.name!r}, one of the "
        "project's packages. Run `make env` (it creates .venv from environment.lock), then "
        "`make reproduce` or `.venv/bin/snakemake --cores 2`."
    ) from None


configfile: "config/config.yaml"


# Snakemake's loader lets a repeated key silently win; re-read every config file with one
# that refuses it, naming the key and the line.
for _path in workflow.configfiles:
    load_config_file(_path)
validate(config, "workflow/schemas/config.schema.yaml")
PLAN = Plan(config, cache=".snakemake/lsq-validated.json")
REPO = Path(workflow.basedir)
# Jobs run `{PYTHON} -m lsq.<step>`: the interpreter that runs Snakemake (.venv's for
# `make reproduce` and `.venv/bin/snakemake`, whatever PATH says; the same path on the
# nodes of a cluster with a shared file system), or, with --use-conda, the python of the
# job's conda environment, which imports lsq from this repository.
if DeploymentMethod.CONDA in workflow.deployment_settings.deployment_method:
    PYTHON = f"env PYTHONPATH={shlex.quote(str(REPO))}${{PYTHONPATH:+:$PYTHONPATH}} python"
else:
    PYTHON = shlex.quote(sys.executable)
EXPERIMENTS = list(PLAN.experiments)

# A chunk's directory is its problem, or batch-NNN for a job of several problems.
CHUNK = "{experiment}/{problem}/{condition}/{chunk}"
TRIAL = f"results/trials/{CHUNK}"
# The experiments whose trial jobs also record every trial's last episode (the figures'
# motion: an analysis with ``trajectories``), as a wildcard regex ("(?!)" matches none).
RECORDING = PLAN.recording_experiments()
RECORDING_REGEX = "|".join(RECORDING) or "(?!)"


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
