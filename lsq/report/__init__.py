"""What is shown: the figures (``figures``, ``palette``) and the HTML report (``html``).

``python -m lsq.report.figures`` draws an experiment's figures from its statistics;
``python -m lsq.report.html`` writes paper/build/report.html from every experiment's
statistics and the claims' verdicts.
"""
