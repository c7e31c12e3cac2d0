"""Tabular Q-learning agents and LS-Q on the giant swing (docs/methods.md section 3).

``lsq.td.agents``: the agents, vectorised over trials (``make_agent``);
``lsq.td.config``: their Hydra structured configs; ``lsq.td.learn``: the protocol driver
(``run_chunk`` for the pipeline, ``simulate`` for trajectories too).
"""
