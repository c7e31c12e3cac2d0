"""The studies that calibrated the domains and checked the agents, each a command.

``python -m lsq.studies.<name>``: ``swing_calibration`` (the giant swing's criteria, which
the DAG runs per experiment), ``swing_search`` (the calibration search over candidate
domains), ``swing_timestep`` (the physics-step study), ``acrobot_calibration`` (the
acrobot's criteria), ``td_sanity`` (the TD agents on small problems with known answers)
and ``td_timing`` (the agents' cost per step); ``common`` holds what they share.  The
studies stand above the domains (``lsq.swing``, ``lsq.acrobot``) and the learners
(``lsq.td``), beside the pipeline; none of those imports a study (tests/test_layout.py).
"""
