"""``solver=qpu_emulator`` (the default): the offline QPU emulator of :mod:`atmexp.solvers.emulator`.

It auto-scales the embedded problem into h ∈ [−2, 2], J ∈ [−1, 1], adds Gaussian control errors
fixed in hardware units (σ ≈ 1/30, the 2000Q's precision), anneals with chain-aware cluster moves
and reports QPU-like timing. Every run is tagged ``device_kind=simulated``.

Its settings are the fields of :class:`~atmexp.solvers.emulator.EmulatorSettings`, which is their
only source: this config is made from them (``solver.noise_h_sigma``, ``solver.beta_range``, …;
``atmexp solver=qpu_emulator --cfg job`` lists them with their defaults).
"""

from __future__ import annotations

import dataclasses
import typing

from atmexp.errors import UserError
from atmexp.solvers.base import SOLVERS, EmbeddedSolverConfig, Solver
from atmexp.solvers.emulator import EmulatorSettings

_HINTS = typing.get_type_hints(EmulatorSettings)
SETTINGS = tuple(f.name for f in dataclasses.fields(EmulatorSettings))

QpuEmulatorConfig = dataclasses.make_dataclass(
    "QpuEmulatorConfig",
    [
        ("name", str, dataclasses.field(default="qpu_emulator")),
        ("num_reads", int, dataclasses.field(default=10000)),
        *[(f.name, _HINTS[f.name], dataclasses.field(default=f.default)) for f in dataclasses.fields(EmulatorSettings)],
    ],
    bases=(EmbeddedSolverConfig,),
    namespace={"__doc__": "The emulator's run settings (reads, seed, gauges) and every EmulatorSettings field."},
)
QpuEmulatorConfig.__module__ = __name__


def settings_of(cfg) -> dict:
    """The :class:`EmulatorSettings` fields of a solver config."""
    return {name: getattr(cfg, name) for name in SETTINGS}


@SOLVERS.register("qpu_emulator")
class QpuEmulator(Solver):
    Config = QpuEmulatorConfig
    device_kind = "simulated"
    embedded = True
    annealer = True

    @classmethod
    def check(cls, cfg, root):
        try:
            EmulatorSettings(**settings_of(cfg))
        except ValueError as exc:  # the message starts with the field's name
            raise UserError(f"solver.{exc}") from None
        super().check(cfg, root)  # after the settings: it builds the emulator to read its limits

    @classmethod
    def schedule_properties(cls, cfg):
        """The emulator's own properties (those of a one-qubit chip with this config's settings)."""
        import networkx as nx

        from atmexp.solvers.emulator import QpuEmulatorSampler

        chip = QpuEmulatorSampler(
            nx.empty_graph(1), topology_type="chimera", topology_shape=[1, 1, 4], **settings_of(cfg)
        )
        return chip.properties

    def sampler(self, target):
        from atmexp.solvers.emulator import QpuEmulatorSampler

        return QpuEmulatorSampler(
            target.graph,
            topology_type=target.family,
            topology_shape=list(target.shape),
            seed=self.cfg.seed,
            **settings_of(self.cfg),
        )

    def parameters(self):
        """``annealing_time``, or the schedule's ``anneal_schedule`` (and ``reinitialize_state``)."""
        return self.schedule_parameters()

    def sweeps_per_read(self, info):
        """Sweeps of the embedded problem (every qubit and every cluster) per anneal."""
        return float(info["emulator"]["num_sweeps"])
