# Snakemake 9 profile: the same DAG, every job submitted to SLURM with sbatch by the
# SLURM executor plugin (snakemake-executor-plugin-slurm 2.8.0, pinned in
# environment.lock).  Run from the repository root, on a login node:
#
#   .venv/bin/snakemake --profile workflow/profiles/slurm                      # paper scale
#   .venv/bin/snakemake --profile workflow/profiles/slurm --config scale=smoke
#
# Every key is a default: a command-line option of the same name overrides it.
# docs/slurm.md says what to change for your cluster; the lines marked CHANGE are the
# usual ones.  `make test-slurm` runs this profile against a one-node cluster on
# localhost (workflow/profiles/slurm/test-slurm.sh).

executor: slurm

# How many SLURM jobs may be queued or running at once.  The paper scale has 41 trial
# jobs (27 of them batches of bandit problems or sensitivity grid points); 100 keeps the
# queue short on shared clusters.
jobs: 100

# Resources of every job unless set-resources below says otherwise.
default-resources:
  # CHANGE: your cluster's partition (`sinfo -s` lists them).  The one-node test
  # cluster calls its only partition `debug`.
  slurm_partition: "debug"
  # CHANGE (if your cluster bills to accounts): uncomment and set.  Without it the
  # plugin guesses the account from your recent jobs with sacct; on a cluster
  # without accounting, pass --slurm-no-account (the test does).
  # slurm_account: "my_project"
  # Minutes of wall time and MB of memory per job.  The analysis steps (tables,
  # stats, figures, report) take seconds to a minute and well under 1 GB.
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
  # CHANGE (if your site requires it): a node feature (sbatch -C) and any further
  # sbatch flags.  slurm_extra may not repeat what the plugin sets itself (partition,
  # account, time, memory, CPUs, constraint, QoS, job name, output): it refuses those.
  # constraint: "intel"
  # slurm_extra: "'--mail-type=FAIL'"

# The heavy jobs are the trial chunks: one `python -m lsq.run.trial` each (rule trial), or
# `python -m lsq.run.batch` for a batch of problems or a tuning group's candidates (rule
# trial_batch), one thread (the rules' `threads: 1`).  The longest jobs of the pipeline
# are paper-scale trial chunks (a giant-swing chunk of 26 trials x 100 episodes x 1000
# steps, the cartpole's stacked robustness study), minutes on one core of the
# development machine (the whole paper-scale DAG is budgeted at 50 min on 2 cores);
# smoke-scale chunks take seconds.  60 min leaves a wide margin on slower nodes while
# staying short enough for backfill; raise it if a chunk ends in TIMEOUT.
set-resources:
  trial:
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
  trial_batch:  # paper scale: up to a few minutes and 250 MB on the development machine
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
  # the same jobs of an experiment that also records its trials' last episode (the giant
  # swing's main experiment; about 0.4 GB at paper scale)
  trial_recorded:
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
  trial_batch_recorded:
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
  figures:
    runtime: 30
    mem_mb: 3000

# Seconds to wait for an output to appear on a shared file system after its job ends.
latency-wait: 60
# Resubmit a failed job once (a node that died, a file system hiccup).
retries: 1
rerun-incomplete: true
printshellcmds: true

# Job status polling.  The plugin polls with `sacct` when it is installed, but sacct
# answers nothing on a cluster without accounting (AccountingStorageType=
# accounting_storage/none, as in the test cluster): Snakemake would then wait forever.
# `squeue` works with or without accounting, provided the controller keeps finished
# jobs for at least 3 x slurm-init-seconds-before-status-checks (slurm.conf MinJobAge;
# SLURM's default is 300 s).  Below that threshold the plugin switches back to sacct
# by itself.  CHANGE to "sacct" if your cluster runs slurmdbd and purges finished jobs
# from squeue quickly.
slurm-status-command: "squeue"
# CHANGE (if your site uses them): a QoS or a reservation for every job.
# slurm-qos: "normal"
# slurm-reservation: "my_reservation"
# SLURM's own job logs go to .snakemake/slurm_logs/ and are kept only for failed jobs
# (add slurm-keep-successful-logs: true to keep them all).
