"""Figures as PNGs (matplotlib, Agg backend): the tasks' own, logged as MLflow artifacts by the
tasks, and a sweep's parent-run figures (:mod:`atmexp.plots.aggregate`)."""
