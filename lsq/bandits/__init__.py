"""K-armed Bernoulli bandits: LS and its baselines (docs/methods.md section 2).

``config`` holds the structured configs, ``agents`` the vectorised agents,
``simulate.run_chunk`` runs many trials at once, ``loop`` is the plain reference loop.
"""
