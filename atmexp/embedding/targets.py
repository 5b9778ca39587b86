"""D-Wave hardware graphs (docs/model.md §5), with optional qubit yield or faulty qubits.

============  ==========================  ==========
name          device                      graph
============  ==========================  ==========
chimera_c12   D-Wave 2X                   C(12,12,4)
chimera_c16   D-Wave 2000Q                C(16,16,4)
pegasus_p16   Advantage                   P16
zephyr_z15    Advantage2                  Z(15,4)
============  ==========================  ==========

``device`` is the working graph of the device the solver connects to (``solver=dwave_qpu``).
Real chips miss some qubits. ``yield_fraction`` keeps that share of qubits (the others are drawn
with ``seed``), ``faulty_qubits`` removes the listed ones, and a saved solver-properties file (the
JSON of ``DWaveSampler().properties``: ``qubits``, ``couplers``, ``topology``) gives the working
graph of a real solver.

>>> make_target("chimera_c12").graph.number_of_nodes()
1152
>>> make_target("chimera_c12", yield_fraction=0.99, seed=1).graph.number_of_nodes()
1140
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import dwave_networkx as dnx
import networkx as nx
import numpy as np

from atmexp.errors import UserError
from atmexp.fingerprint import fingerprint

TARGETS = {
    "chimera_c12": ("chimera", (12, 12, 4), "D-Wave 2X"),
    "chimera_c16": ("chimera", (16, 16, 4), "D-Wave 2000Q"),
    "pegasus_p16": ("pegasus", (16,), "Advantage"),
    "zephyr_z15": ("zephyr", (15, 4), "Advantage2"),
}
PROPERTIES_TARGET = "solver_properties"
#: The working graph of the device the solver opens (``solver=dwave_qpu``), whatever its topology.
DEVICE_TARGET = "device"
#: Every value ``embedding.target`` takes.
TARGET_NAMES: tuple[str, ...] = (*TARGETS, PROPERTIES_TARGET, DEVICE_TARGET)


@dataclass(frozen=True, eq=False)
class Target:
    """A hardware graph and where it came from. ``removed`` lists qubits taken out of the full graph."""

    name: str
    family: str
    shape: tuple[int, ...]
    graph: nx.Graph
    removed: tuple[int, ...] = ()
    source: str = ""

    @property
    def fingerprint(self) -> str:
        """A named graph by its name and removed qubits; any other (a saved or a device's working
        graph, which can change under the same name when the chip is recalibrated) by its qubits
        and couplers."""
        if self.name not in TARGETS:
            return fingerprint({"nodes": sorted(self.graph.nodes), "edges": sorted(map(sorted, self.graph.edges))})
        return fingerprint({"name": self.name, "removed": list(self.removed)})


#: The topology families dwave_networkx builds.
FAMILIES: tuple[str, ...] = ("chimera", "pegasus", "zephyr")


def family_graph(family: str, shape, *, node_list=None, edge_list=None) -> nx.Graph:
    """The dwave_networkx graph of a topology ``family`` and ``shape`` (as solver properties spell
    them), complete or with only ``node_list`` and ``edge_list``; ``ValueError`` for another family.

    >>> family_graph("zephyr", (1, 4)).number_of_nodes()
    48
    """
    shape = tuple(int(v) for v in shape)
    if family == "chimera":
        return dnx.chimera_graph(*shape, node_list=node_list, edge_list=edge_list)
    if family == "pegasus":
        return dnx.pegasus_graph(shape[0], node_list=node_list, edge_list=edge_list)
    if family == "zephyr":
        return dnx.zephyr_graph(*shape, node_list=node_list, edge_list=edge_list)
    raise ValueError(f"topology type {family!r} is not one of {', '.join(FAMILIES)}")


@cache
def _full(name: str) -> nx.Graph:
    family, shape, _ = TARGETS[name]
    return family_graph(family, shape)


def target_graph(name: str) -> nx.Graph:
    """A fresh copy of the full (defect-free) hardware graph ``name``."""
    if name not in TARGETS:
        raise ValueError(f"unknown target {name!r}; allowed: {', '.join(TARGETS)}")
    return _full(name).copy()


def topology(name: str) -> tuple[str, tuple[int, ...]]:
    """(topology type, shape) as ``MockDWaveSampler`` and solver properties spell them."""
    family, shape, _ = TARGETS[name]
    return family, shape


def _from_properties(path: Path) -> Target:
    try:
        props = json.loads(path.read_text())
        qubits, couplers, topo = props["qubits"], props["couplers"], props["topology"]
        family, shape = str(topo["type"]), tuple(int(v) for v in topo["shape"])
    except FileNotFoundError:
        raise UserError(f"embedding.properties_file={str(path)!r}: no such file") from None
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
        raise UserError(f"{path}: not a solver-properties JSON with qubits, couplers and topology ({exc})") from None
    try:
        g = family_graph(family, shape, node_list=qubits, edge_list=[tuple(c) for c in couplers])
    except ValueError as exc:
        raise UserError(f"{path}: {exc}") from None
    return Target(PROPERTIES_TARGET, family, shape, g, source=str(path))


def make_target(
    name: str,
    *,
    yield_fraction: float | None = None,
    faulty_qubits: Sequence[int] = (),
    seed: int = 0,
    properties_file: str | Path | None = None,
) -> Target:
    """The hardware graph ``name`` (or from ``properties_file``), minus missing qubits."""
    if name == DEVICE_TARGET:
        raise UserError(
            "embedding.target=device is the working graph of the device a solver opens; it needs solver=dwave_qpu"
        )
    if name == PROPERTIES_TARGET:
        if not properties_file:
            raise UserError("embedding.target=solver_properties needs embedding.properties_file=/path/props.json")
        base = _from_properties(Path(properties_file))
        g, family, shape, source = base.graph, base.family, base.shape, base.source
    else:
        if name not in TARGETS:
            raise ValueError(f"unknown target {name!r}; allowed: {', '.join(TARGETS)}")
        g = target_graph(name)
        (family, shape, source) = (*topology(name), TARGETS[name][2])
    removed = set(int(q) for q in faulty_qubits)
    unknown = removed - set(g.nodes)
    if unknown:
        raise UserError(f"embedding.faulty_qubits: {sorted(unknown)[:5]} are not qubits of {name}")
    if yield_fraction is not None and yield_fraction < 1.0:
        nodes = np.array(sorted(set(g.nodes) - removed))
        drop = int(round((1.0 - yield_fraction) * g.number_of_nodes())) - len(removed)
        if drop > 0:
            rng = np.random.default_rng(seed)
            removed |= set(int(q) for q in rng.choice(nodes, size=drop, replace=False))
    if removed:
        g = g.copy()
        g.remove_nodes_from(removed)
    return Target(name, family, tuple(shape), g, tuple(sorted(removed)), source)
