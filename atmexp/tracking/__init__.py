"""MLflow runs: the store, one run's recorder, sweeps as parent runs, provenance tags.

The only package that talks to MLflow; its modules are imported where they are used, so that a
command that records nothing (``atmexp --help``, a config error) does not load MLflow.
"""
