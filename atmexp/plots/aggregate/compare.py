"""The comparison figures beyond the study: encodings of a flight's delay, conflict-resolution
models, and every solver's time to solution, each against N_f with 35–65 % bands."""

from __future__ import annotations

from atmexp.metrics.tables import compare as tables
from atmexp.metrics.tables.rows import number, steps
from atmexp.models import DEFAULT_MODEL
from atmexp.plots.aggregate import FIGURES, FigureResult

MARKERS = ("o", "s", "^", "D", "v", "P")


def _bands_vs_flights(ax, rows, key: str, names: list[str], metric: str) -> None:
    """One line per value of ``key`` in ``names``, its colour and marker by its place there."""
    for k, name, b in tables.bands_vs_flights(rows, key, names, metric):
        ax.plot(b.x, b.median, marker=MARKERS[k % len(MARKERS)], color=f"C{k}", ms=3, lw=1, label=name)
        ax.fill_between(b.x, b.p35, b.p65, color=f"C{k}", alpha=0.15, lw=0)


@FIGURES.register("encodings_compare")
def encodings_compare(rows, *, study, options, fetch, out) -> FigureResult:
    """Per Δ_d (rows of panels), against N_f: logical qubits, physical qubits on the first and last
    of ``options.targets``, the embedded C_max and p on the first, medians over instances with
    35–65 % bands, one colour per encoding (``options.baseline`` first)."""
    from atmexp.plots.canvas import plt, save

    targets = list(options.get("targets") or ["chimera_c16"])
    baseline = str(options.get("baseline", ""))
    large = int(options.get("large_flights", 5))
    panels = [("logical_qubits", "logical qubits")]
    panels += [(f"physical_qubits_{t}", f"physical qubits, {t}") for t in dict.fromkeys([targets[0], targets[-1]])]
    panels += [
        (f"c_max_{targets[0]}", f"$C_{{max}}$ embedded, {targets[0]}"),
        ("success_probability", f"p (feasible optimum), {targets[0]}"),
    ]
    delay_steps = steps(rows)
    encodings = tables.baseline_first(rows, "encoding.name", baseline)
    fig, axes = plt.subplots(
        len(delay_steps), len(panels), figsize=(3.2 * len(panels), 3.0 * len(delay_steps)), squeeze=False
    )
    for row_axes, step in zip(axes, delay_steps):
        sel_step = [r for r in rows if int(number(r, "discretization.delay_step")) == step]
        for ax, (metric, label) in zip(row_axes, panels):
            _bands_vs_flights(ax, sel_step, "encoding.name", encodings, metric)
            if metric != "success_probability":
                ax.set_yscale("log")
            ax.set_title(f"{label}, $Δ_d$={step}", fontsize=8)
            ax.tick_params(labelsize=7)
        row_axes[0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("$N_f$", fontsize=8)
    fig.suptitle(
        "Encodings of a flight's delay on the I_18 components (medians over instances, 35–65 % bands)", fontsize=10
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    table = tables.encodings_table(rows, targets=targets, baseline=baseline, large=large)
    return FigureResult(
        save(fig, out), metrics=tables.encodings_metrics(table, targets=targets), tables={"encodings_table": table}
    )


@FIGURES.register("models_compare")
def models_compare(rows, *, study, options, fetch, out) -> FigureResult:
    """Against N_f, one colour per model (``options.baseline`` first): the optimum total delay,
    logical qubits, physical qubits on each of ``options.targets``, the logical C_max and p on the
    first target; medians over instances with 35–65 % bands."""
    from atmexp.plots.canvas import plt, save

    targets = list(options.get("targets") or ["chimera_c16"])
    baseline = str(options.get("baseline", DEFAULT_MODEL))
    panels = [("optimal_total_delay", "optimum total delay [min]"), ("logical_qubits", "logical qubits")]
    panels += [(f"physical_qubits_{t}", f"physical qubits, {t}") for t in targets]
    panels += [("c_max_logical", "$C_{max}$ logical"), ("success_probability", f"p (feasible optimum), {targets[0]}")]
    names = tables.baseline_first(rows, "model.name", baseline)
    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 * len(panels), 3.2), squeeze=False)
    for ax, (metric, label) in zip(axes[0], panels):
        _bands_vs_flights(ax, rows, "model.name", names, metric)
        if metric in ("logical_qubits", "c_max_logical") or metric.startswith("physical_qubits"):
            ax.set_yscale("log")
        ax.set_title(label, fontsize=8)
        ax.set_xlabel("$N_f$", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=6)
    fig.suptitle(
        "Conflict-resolution models on the same I_18 components (medians over instances, 35–65 % bands)", fontsize=10
    )
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    table = tables.models_table(rows, targets=targets, baseline=baseline)
    return FigureResult(save(fig, out), metrics=tables.models_metrics(table), tables={"models_table": table})


@FIGURES.register("tts_compare")
def tts_compare(rows, *, study, options, fetch, out) -> FigureResult:
    """TTS99 vs N_f per solver and Δ_d: the median over the instances of each N_f with its
    35–65 % band, in wall-clock seconds (top; the emulator also on its anneal basis, R99 · 20 µs)
    and in Monte Carlo sweeps (bottom; tabu search does not sweep), with each series' fitted
    growth rate κ (TTS ∝ e^{κ N_f}) in the legend. Runs with p = 0 enter with R99's lower bound
    (p = 1/reads). Table ``tts_table``: per series and Δ_d the runs, median p, median TTS99 and κ."""
    from atmexp.plots.canvas import plt, save

    delay_steps = tables.tts_steps(rows)
    fig, axes = plt.subplots(
        2, max(len(delay_steps), 1), figsize=(4.6 * max(len(delay_steps), 1), 8), sharex=True, squeeze=False
    )
    table, metrics = [], {}
    for col, step in enumerate(delay_steps):
        for row_i, (series, unit) in enumerate(((tables.TTS_SECONDS, "s"), (tables.TTS_SWEEPS, "sweeps"))):
            ax = axes[row_i][col]
            for label, solver, key, factor in series:
                found = tables.tts_series(
                    rows, label=label, solver=solver, key=key, factor=factor, unit=unit, step=step
                )
                if found is None:
                    continue
                b, entry, series_metrics = found
                (line,) = ax.plot(
                    b.x, b.median, "o-", ms=3, label=f"{label}: κ={entry['growth_rate_per_flight']:.2f}/flight"
                )
                ax.fill_between(b.x, b.p35, b.p65, color=line.get_color(), alpha=0.18, lw=0)
                table.append(entry)
                metrics.update(series_metrics)
            ax.set_yscale("log")
            ax.set_title(f"$Δ_d$ = {step}", fontsize=9)
            ax.legend(fontsize=6)
            if col == 0:
                ax.set_ylabel(
                    "median TTS$_{99}$ [s] (35–65 % band)"
                    if unit == "s"
                    else "median TTS$_{99}$ [sweeps] (35–65 % band)"
                )
            if row_i == 1:
                ax.set_xlabel("$N_f$")
    fig.suptitle("Time to solution vs instance size, every solver (the study's Fig. 13 question)")
    return FigureResult(save(fig, out), metrics=metrics, tables={"tts_table": table})
