"""What is concluded: statistics, power, robustness, the claims' verdicts and the summary.

``stats`` reads an experiment's table into per-trial summaries, curves, final values and
paired tests (``python -m lsq.analysis.stats``); ``power`` sizes the paired tests;
``robustness`` counts a claim's specifications by cause; ``claims`` judges each claim of
the paper from the statistics; ``summary`` writes the verdicts' lines.  These modules read
tables and write tables: nothing here simulates (``lsq.run``) or draws (``lsq.report``).
"""
