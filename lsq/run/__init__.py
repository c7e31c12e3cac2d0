"""What is simulated: the plan of an experiment, its trials, tables and equal tuning.

``config`` composes a trial's Hydra config and checks it against its task's schema;
``plan`` expands config.yaml into experiments, conditions and chunks and refuses bad input
before any job; ``trial`` runs one chunk of trials (``python -m lsq.run.trial``) and
``batch`` several in one process; ``tables`` gathers the chunks into an experiment's
table; ``tuning`` selects each agent's configuration by the declared rule;
``trajectories`` re-simulates an experiment's typical trials for the figures.

This layer sits above ``lsq.analysis``: the plan checks the judges and analyses a config
names, and the tuning selects by their statistics.
"""
