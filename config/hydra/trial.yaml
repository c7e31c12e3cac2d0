# The primary config of one chunk of trials: `python -m lsq.run.trial task=... agent=... ...`.
# The schema is lsq.run.config.TrialConfig; a key that is not there is an error.
defaults:
  - base_trial
  - task: bandit
  - agent: ls
  - _self_
  - override hydra/job_logging: stdout
  - override hydra/hydra_logging: disabled

experiment: adhoc   # labels written into every row of the output table
problem: default
condition: default
seed: 0             # the experiment's base seed; trial i uses SeedSequence(seed, spawn_key=(i,))
trials:
  first: 0          # first trial index of this chunk
  count: 1          # number of trials in this chunk (simulated in lockstep)
threads: 1          # MuJoCo threads for the giant-swing engine
output: trial.parquet  # the results table; its resolved config is written beside it (.yaml)
motion: null        # or a path: the last learning episode of every trial, step by step (Parquet)
progress: true      # tqdm progress bar on stderr

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
