"""Per-run metrics from the model, the reference, and the samples.

Every read is decoded to delays; a read *succeeds* when its logical energy equals the reference
energy (an exact optimum, never one taken from the samples). Rows of a sample set may be
aggregated (``num_occurrences``), so every share is weighted by occurrences and divided by the
reads requested (reads dropped by the ``discard`` chain-break method count as failures).

Without an exact reference energy, success is not claimed: p, R99 and T99 are not logged and the
run says ``reference=uncertified``.

Time to solution with 99 % confidence, TTS99 = R99 · (cost of one read), in three units, each with
the bootstrap interval of R99: ``t99_us`` (the time basis of ``t99_basis``: the anneal time for
an annealer, else wall time per read), ``tts99_wall_s`` (the sampling call's wall time per read,
whatever the solver's threads) and ``tts99_sweeps`` (``sweeps_per_read`` Monte Carlo sweeps per
read; NaN for a solver that does not sweep, such as tabu search).

p is measured after the configured chain-break method, which may repair broken chains classically
(``minimize_energy``). How much of p that repair contributes is logged beside it, from the raw
physical reads of an embedded solver:

- ``intact_fraction``: the share of reads with every chain intact (all physical qubits of each
  chain agree);
- ``success_probability_unrepaired``: the share of reads with every chain intact whose logical
  state has the reference energy (no repair; the same weighting and denominator as p, so it is
  never above p for ``minimize_energy`` or ``majority_vote``, and equals p for ``discard``).

A logical solver has no chains and no raw physical reads: both are NaN there, tagged
``unrepaired=not applicable``, as every sampled run logs them (``chain_break_fraction`` likewise
exists on every sampled run); NaN rather than the vacuous values (1 and p) keeps a logical
solver's p out of any "without repair" curve or median.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from atmexp.metrics.bootstrap import bootstrap_intervals
from atmexp.metrics.success import R99_CONVENTION, is_optimal, r99, success_probability
from atmexp.qubo.model import Qubo
from atmexp.solvers.sampling import Samples


@dataclass(frozen=True)
class Metrics:
    values: dict[str, float]
    tags: dict[str, str]


@dataclass(frozen=True)
class Bootstrap:
    level: float = 0.95
    resamples: int = 2000
    seed: int = 0


def sample_matrix(qubo: Qubo, sampleset) -> np.ndarray:
    """Binary samples with columns in ``qubo.variables`` order."""
    cols = [sampleset.variables.index(v) for v in qubo.variables]
    return np.asarray(sampleset.record.sample[:, cols], dtype=np.int8)


def evaluate(qubo: Qubo, reference_energy: float | None, samples: Samples, *, bootstrap: Bootstrap) -> Metrics:
    ss = samples.sampleset
    occ = np.asarray(ss.record.num_occurrences, dtype=np.int64)
    n = samples.total_reads
    values: dict[str, float] = {}
    tags = {"r99_convention": R99_CONVENTION, "t99_basis": samples.t99_basis}
    if len(ss):
        x = sample_matrix(qubo, ss)
        energies = qubo.bqm.energies((x, list(qubo.variables)))
        decoded = qubo.decode(x)
        feasible_reads = int(occ[decoded.feasible].sum())
        best = decoded.total_delay[decoded.feasible].min() if feasible_reads else math.nan
    else:
        energies, feasible_reads, best = np.empty(0), 0, math.nan
    values["feasible_fraction"] = feasible_reads / n
    values["best_total_delay"] = float(best)
    values["best_energy"] = float(energies.min()) if len(energies) else math.nan
    values["time_per_read_us"] = samples.time_per_read_us
    sweeps = samples.sweeps_per_read
    if sweeps is None or not math.isfinite(sweeps) or sweeps <= 0:
        sweeps = None  # a solver that does not sweep: TTS99 in sweeps is NaN
    values["sweeps_per_read"] = float(sweeps) if sweeps else math.nan
    if reference_energy is not None:
        hits = is_optimal(energies, reference_energy)
        p = success_probability(hits, occ, total_reads=n)
        values["success_probability"] = p
        values["r99"] = r99(p, num_reads=n)
        values["t99_us"] = values["r99"] * samples.time_per_read_us
        wall_per_read = samples.wall_s / n
        values["tts99_wall_s"] = values["r99"] * wall_per_read
        values["tts99_sweeps"] = values["r99"] * sweeps if sweeps else math.nan
        ci = bootstrap_intervals(
            successes=int(occ[hits].sum()),
            num_reads=n,
            level=bootstrap.level,
            resamples=bootstrap.resamples,
            seed=bootstrap.seed,
            time_per_read_us=samples.time_per_read_us,
        )
        for name, (lo, hi) in ci.items():
            values[f"{name}_ci_low"], values[f"{name}_ci_high"] = lo, hi
        # TTS99 in other units: R99's interval times the time or the sweeps of one read
        r_lo, r_hi = ci["r99"]
        values["tts99_wall_s_ci_low"], values["tts99_wall_s_ci_high"] = r_lo * wall_per_read, r_hi * wall_per_read
        values["tts99_sweeps_ci_low"] = r_lo * sweeps if sweeps else math.nan
        values["tts99_sweeps_ci_high"] = r_hi * sweeps if sweeps else math.nan
        tags["r99_censored"] = str(p == 0.0).lower()
        tags["p_convention"] = "p=0" if p == 0.0 else "p=1" if p == 1.0 else "interior"
        tags["ci"] = (
            f"percentile bootstrap over reads, level {bootstrap.level}, {bootstrap.resamples} resamples, seed {bootstrap.seed}"
        )
    else:
        tags["r99_censored"] = "not_computed"
    if "chain_break_fraction" in ss.record.dtype.names and len(ss):
        values["chain_break_fraction"] = float(np.sum(ss.record.chain_break_fraction * occ) / max(occ.sum(), 1))
    else:
        values["chain_break_fraction"] = 0.0  # no chains: a logical solver
    _unrepaired(qubo, reference_energy, samples, values, tags)
    return Metrics(values=values, tags=tags)


def _unrepaired(qubo: Qubo, reference_energy: float | None, samples: Samples, values: dict, tags: dict) -> None:
    """``intact_fraction`` and (with a reference) ``success_probability_unrepaired`` from the raw
    reads with every chain intact (see the module docstring); NaN without raw reads and chains."""
    from atmexp.solvers.embedded import intact_reads

    n = samples.total_reads
    if samples.raw is None or not samples.chains:
        values["intact_fraction"] = math.nan
        if reference_energy is not None:
            values["success_probability_unrepaired"] = math.nan
        tags["unrepaired"] = "not applicable: no raw physical reads with chains (a logical solver)"
        return
    intact = intact_reads(samples.raw, qubo.bqm, samples.chains)
    occ = np.asarray(intact.record.num_occurrences, dtype=np.int64)
    values["intact_fraction"] = float(occ.sum()) / n
    tags["unrepaired"] = "raw reads with every chain intact, no chain-break repair"
    if reference_energy is not None:
        if len(intact):
            x = sample_matrix(qubo, intact)
            hits = is_optimal(qubo.bqm.energies((x, list(qubo.variables))), reference_energy)
        else:
            hits = np.zeros(0, dtype=bool)
        values["success_probability_unrepaired"] = success_probability(hits, occ, total_reads=n)
