"""atmexp's Optuna sweeper for Hydra (``hydra/sweeper=optuna``); see :mod:`.optuna_sweeper`.

It lives under the ``hydra_plugins`` namespace package (no ``hydra_plugins/__init__.py``) because
Hydra only discovers and instantiates plugins there.
"""
