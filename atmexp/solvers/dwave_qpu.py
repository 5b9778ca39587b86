"""``solver=dwave_qpu``: a real D-Wave QPU (``DWaveSampler``) through the same embedding path as the
emulator; ``device_kind=qpu``.

Credentials come from dwave-cloud-client's usual places (``dwave setup`` writes its config file;
``DWAVE_API_TOKEN`` and the other ``DWAVE_*`` variables override it). Without a token a task that
samples stops before any work with a one-line message saying how to configure. The run embeds on
the solver's own working graph, not on ``embedding.target``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from atmexp.errors import UserError
from atmexp.solvers.base import SOLVERS, EmbeddedSolverConfig, Solver

HOW_TO = (
    "solver=dwave_qpu needs D-Wave Leap credentials: run `dwave setup` (dwave-cloud-client) "
    "or set DWAVE_API_TOKEN; or use solver=qpu_emulator offline"
)


@dataclass
class DWaveQpuConfig(EmbeddedSolverConfig):
    """``qpu_solver``: a solver name (null: the default); ``profile``: a dwave-cloud-client profile."""

    name: str = "dwave_qpu"
    num_reads: int = 10000
    qpu_solver: Optional[str] = None
    profile: Optional[str] = None


def check_credentials(profile: str | None = None) -> None:
    """Raise :class:`UserError` when no API token is configured; contacts no server."""
    from dwave.cloud.config import load_config

    try:
        config = load_config(profile=profile)
    except Exception as exc:  # a malformed config file is also a configuration problem
        raise UserError(f"{HOW_TO} (reading the dwave config failed: {exc})") from None
    if not config.get("token"):
        raise UserError(HOW_TO)


def open_qpu(*, solver: str | None = None, profile: str | None = None):
    """A connected ``DWaveSampler`` (optionally a named solver)."""
    check_credentials(profile)
    from dwave.system import DWaveSampler

    kwargs = {"profile": profile} if profile else {}
    if solver:
        kwargs["solver"] = solver
    try:
        return DWaveSampler(**kwargs)
    except Exception as exc:
        raise UserError(f"could not open a D-Wave solver ({type(exc).__name__}: {exc})") from None


@SOLVERS.register("dwave_qpu")
class DWaveQpu(Solver):
    Config = DWaveQpuConfig
    device_kind = "qpu"
    embedded = True
    annealer = True

    def __init__(self, cfg) -> None:
        super().__init__(cfg)
        self.device = None

    @classmethod
    def preflight(cls, cfg) -> None:
        check_credentials(cfg.profile)

    def open(self):
        """Connect and return the solver's working graph as the target."""
        import networkx as nx

        from atmexp.embedding.targets import Target

        self.device = open_qpu(solver=self.cfg.qpu_solver, profile=self.cfg.profile)
        props = self.device.properties
        g = nx.Graph()
        g.add_nodes_from(self.device.nodelist)
        g.add_edges_from(self.device.edgelist)
        topo = props.get("topology", {})
        return Target(props.get("chip_id", "dwave_qpu"), topo.get("type", "unknown"), tuple(topo.get("shape", ())), g,
                      source=f"D-Wave solver {props.get('chip_id', '?')}")

    def tags(self):
        return {"qpu_solver_id": str(self.device.solver.name)} if self.device is not None else {}

    def sampler(self, target):
        return self.device

    def parameters(self):
        return {"annealing_time": self.cfg.anneal_time_us}
