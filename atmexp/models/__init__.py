r"""The ``model`` config group: which conflict-resolution problem a run solves (docs/model.md §8).

A *model* turns an instance (flights, conflicts with their forbidden bands B_k) and the delay grid
into the problem the later stages solve: its QUBO in the configured encoding, its exact optimum and
the decoding of samples. Every model registered so far is written as a *difference-band problem*
over integer variables X_u on the delay grid {0, Δ_d, …, d_max}:

.. math::  \min \sum_u c_u X_u \quad\text{s.t.}\quad X_u - X_v \notin [lo_k, hi_k] \text{ for every constraint } k,

the shape of the departure-delay problem itself (X_u = d_i, c_u = 1, one constraint per
conflict), so the encodings, the penalty strategies, the exact solver
(:func:`atmexp.exact.solve_delays`) and the decoding serve every model unchanged. A model that is
not the departure-delay model returns a :class:`~atmexp.models.problem.ModelInstance`: its
variables (with their cost weights c_u ∈ {0, 1}), its constraints (each with a weight w_k in
f_conflict), and the map back to the flights.

A model is a class registered in :data:`MODELS` with

- ``Config``: its options (the YAML ``conf/model/<name>.yaml``);
- ``build(instance, grid, cfg, *, delta_t, dataset, cache)``: the problem (``dataset``: the
  dataset config, for a model that needs the flights' trajectories);
- ``resolution(problem, values)``: what an assignment of the problem's variables (minutes) means
  for the flights (:class:`~atmexp.models.problem.Resolution`);
- ``check_resolution(instance, grid, resolution, cfg, *, delta_t, problem)``: an independent check,
  from the instance's own conflicts (or the trajectories), that a resolution is conflict-free and
  allowed (a list of what is wrong).

Models whose constraints are not bands of differences (the manoeuvre and global models) build a
:class:`~atmexp.models.general.GeneralProblem` instead, with their own penalty terms and nogoods.

>>> MODELS.names()
('departure_delay', 'exclusive_avoidance', 'flexible_avoidance', 'global_lateral', 'interstitial_delay')
"""

from __future__ import annotations

from dataclasses import dataclass

from atmexp.registry import Registry

MODELS = Registry("model", key="model.name", packages=("atmexp.models",))

#: The study's model, and the model of a config or problem that names none.
DEFAULT_MODEL = "departure_delay"


@dataclass
class ModelConfig:
    """``name``: departure_delay (the study's) | interstitial_delay | flexible_avoidance |
    exclusive_avoidance | global_lateral (docs/models.md)."""

    name: str = DEFAULT_MODEL


def config_model_name(cfg) -> str:
    """The model a root config names (:data:`DEFAULT_MODEL` when it names none)."""
    return getattr(getattr(cfg, "model", None), "name", None) or DEFAULT_MODEL


def problem_model_name(problem) -> str:
    """The model that built ``problem`` (:data:`DEFAULT_MODEL` for an instance, its own problem)."""
    return getattr(problem, "model", None) or DEFAULT_MODEL


def model_of(cfg):
    """(model, its config) for a root config (departure delays when it names none)."""
    node = getattr(cfg, "model", None)
    model = MODELS.get(config_model_name(cfg))
    return model(), (node if node is not None else model.Config())
