"""Calibration of the synthetic North Atlantic day against the study's published statistics.

Generates the default day (``SyntheticDayParams()``, seed ``DEFAULT_SEED``), or reads a
TrajDataV2 file, runs the study's conflict rules at every d_max (detect once at 60, restrict,
cluster with the study rule, components) and prints every calibration target beside the day's
value:

- per d_max, synthetic vs study for the five statistics (45 cells), each within ±25 %;
- the largest component at d_max = 60: its flights and its conflicts, each within ±25 % of the
  study's 257 and 4,068;
- per d_max, the treewidth–size slope γ (as ``task=dataset_stats`` computes it), which must exceed
  the baseline's γ at every d_max ≥ 9. The baseline (``data/calibration_baseline.json``,
  written by ``--write-baseline``) is the day shipped before the calibration
  (``docs/synthetic-day.md``), whose components were thinner than the study's.

Exit code 1 when any target is missed.

    .venv/bin/python bench/calibrate_synthetic.py                 # the default day
    .venv/bin/python bench/calibrate_synthetic.py --file data/synthetic_nat_day.trajdata.gz
    .venv/bin/python bench/calibrate_synthetic.py --write-data --write-docs
        # also rewrite data/synthetic_nat_day.trajdata.gz, docs/calibration.md (its d0_max section,
        # between markers, is kept) and docs/synthetic_day_routes.png
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from atmexp.data.study import study_statistics  # noqa: E402
from atmexp.data.synthetic import DEFAULT_SEED, SyntheticDayParams, generate_day, route_graph, schedule  # noqa: E402
from atmexp.instances import calibration  # noqa: E402
from atmexp.instances.graph import components, conflict_graph  # noqa: E402
from atmexp.instances.stats import component_treewidths, treewidth_slope  # noqa: E402
from atmexp.instances.summary import conflicts_by_max_delay, summarize_conflicts  # noqa: E402

STATS = tuple(calibration.CELLS)
OURS = calibration.CELLS
SHORT = {
    "raw_point_conflicts": "raw",
    "clustered_conflicts": "clustered",
    "flights_in_conflict_graph": "in graph",
    "isolated_flights": "isolated",
    "connected_components_excluding_isolated": "components",
}
TOLERANCE = calibration.TOLERANCE
GAMMA_FROM = calibration.GAMMA_FROM  # γ must rise at every d_max from here on
TREEWIDTH_EXACT_LIMIT = 16  # as task=dataset_stats
BASELINE = ROOT / calibration.BASELINE
REFERENCE = ROOT / "data" / "paper_statistics.json"  # the study's published numbers
SHIPPED = ROOT / "data" / "synthetic_nat_day.trajdata.gz"


def load_reference(path: Path) -> dict:
    """The study's statistics from ``path``, else the project's copy (``data/paper_statistics.json``)."""
    return json.loads(path.read_text()) if path.exists() else study_statistics()


def compare(summaries, ref: dict) -> tuple[list[dict], bool]:
    rows, ok = [], True
    by_d = {s.max_delay: s for s in summaries}
    for k, d in enumerate(ref["d_max"]):
        s = by_d[d]
        row = {"d_max": d}
        for stat in STATS:
            ours, theirs = getattr(s, OURS[stat]), ref[stat][k]
            err = (ours - theirs) / theirs
            ok &= abs(err) <= TOLERANCE
            row[stat] = (ours, theirs, err)
        rows.append(row)
    return rows, ok


def text_table(rows: list[dict]) -> str:
    head = f"{'d_max':>5} " + " ".join(f"{SHORT[s]:>27}" for s in STATS)
    sub = f"{'':>5} " + " ".join(f"{'synthetic':>10} {'study':>9} {'err':>6}" for _ in STATS)
    lines = [head, sub]
    for r in rows:
        lines.append(f"{r['d_max']:>5} " + " ".join(f"{r[s][0]:>10} {r[s][1]:>9} {r[s][2]:>+6.1%}" for s in STATS))
    return "\n".join(lines)


def table_lines(rows: list[dict], largest: tuple[int, int], ref: dict) -> list[str]:
    """The calibration table, a blank line and the largest-component line (docs and README)."""
    out = [
        "| d_max | raw conflicts (synthetic / study / err) | clustered conflicts | flights in graph "
        "| isolated flights | components |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        cells = [f"{r[s][0]:,} / {r[s][1]:,} / {r[s][2]:+.1%}" for s in STATS]
        out.append(f"| {r['d_max']} | " + " | ".join(cells) + " |")
    return out + ["", largest_line(largest, ref), ""]


def largest_checks(largest: tuple[int, int], ref: dict) -> dict[str, tuple[int, int, float, bool]]:
    """{flights, conflicts}: (day, study, relative error, within ±25 %) for the largest component at
    d_max = 60."""
    ref_l = ref["largest_component_d_max_60"]
    out = {}
    for key, ours in zip(("flights", "conflicts"), largest):
        err = (ours - ref_l[key]) / ref_l[key]
        out[key] = (ours, ref_l[key], err, abs(err) <= TOLERANCE)
    return out


def largest_line(largest: tuple[int, int], ref: dict) -> str:
    c = largest_checks(largest, ref)
    return (
        "Largest component at d_max = 60: **{} flights, {:,} conflicts** (study: {} flights, {:,} conflicts; "
        "errors {:+.1%} and {:+.1%}, target ±25 % each: {})"
    ).format(
        c["flights"][0],
        c["conflicts"][0],
        c["flights"][1],
        c["conflicts"][1],
        c["flights"][2],
        c["conflicts"][2],
        "met" if c["flights"][3] and c["conflicts"][3] else "**not met**",
    )


def gamma_checks(gamma: dict[int, tuple[float, float]], baseline: dict | None) -> list[tuple]:
    """(d_max, γ, stderr, baseline γ or None, risen or None) per d_max; risen is required from
    d_max = GAMMA_FROM on."""
    base = {int(k): v for k, v in (baseline or {}).get("gamma", {}).items()}
    rows = []
    for d, (g, se) in sorted(gamma.items()):
        b = base.get(d)
        rows.append((d, g, se, b, None if b is None or d < GAMMA_FROM else g > b))
    return rows


def gamma_lines(rows: list[tuple], baseline: dict | None) -> list[str]:
    if baseline is None:
        head = "γ per d_max (no baseline file, so the rise is not checked):"
    else:
        head = (
            f"Treewidth–size slope γ (± standard error) per d_max, against the baseline day "
            f"(sha256 `{baseline['day_sha256'][:12]}…`, `data/calibration_baseline.json`); the target "
            f"is a rise at every d_max ≥ {GAMMA_FROM}:"
        )
    out = [head, "", "| d_max | γ (this day) | γ (baseline) | risen |", "|---:|---:|---:|:---:|"]
    for d, g, se, b, risen in rows:
        out.append(
            f"| {d} | {g:.3f} ± {se:.3f} | {'—' if b is None else f'{b:.3f}'} | "
            f"{'—' if risen is None else ('yes' if risen else '**no**')} |"
        )
    return out


D0MAX_BEGIN, D0MAX_END = "<!-- d0max:begin -->", "<!-- d0max:end -->"


def kept_section(path: Path) -> str:
    """The d0_max section of an existing docs/calibration.md, markers included: it is measured by
    ``task=discretization`` (20 min), not by this bench, so a rewrite keeps it as it is."""
    text = path.read_text() if path.exists() else ""
    _, sep, rest = text.partition(D0MAX_BEGIN)
    body, sep2, _ = rest.partition(D0MAX_END)
    return D0MAX_BEGIN + body + D0MAX_END if sep and sep2 else ""


def markdown(
    rows: list[dict],
    largest: tuple[int, int],
    ref: dict,
    *,
    gamma_rows: list[tuple],
    baseline: dict | None,
    ok: bool,
    seconds: float,
    sha: str | None,
    kept: str = "",
) -> str:
    out = [
        "# Calibration of the synthetic North Atlantic day",
        "",
        "Synthetic day (`SyntheticDayParams()`, seed "
        f"{DEFAULT_SEED}, 984 flights) vs the study's published statistics "
        "(`data/paper_statistics.json`), with the study's conflict rules: great-circle distance "
        "< 30 NM, |Δalt| < 1000 ft, |s − t| < d_max + 3 (strict), study clustering, components of "
        "the conflict graph (isolated flights excluded from the component count). Relative error = "
        "(synthetic − study) / study; the target is ±25 % everywhere.",
        "",
        *table_lines(rows, largest, ref),
        *gamma_lines(gamma_rows, baseline),
        "",
    ]
    out += [
        f"Every target met: **{'yes' if ok else 'no'}**. Generation, statistics and treewidths took {seconds:.0f} s."
    ]
    off = [
        f"{SHORT[st]} at d_max = {r['d_max']} ({r[st][2]:+.1%})"
        for r in rows
        for st in STATS
        if abs(r[st][2]) > TOLERANCE
    ]
    off += [f"largest component's {k} ({v[2]:+.1%})" for k, v in largest_checks(largest, ref).items() if not v[3]]
    off += [f"γ at d_max = {d} not above the baseline's" for d, _, _, _, risen in gamma_rows if risen is False]
    if off:
        out += ["", "Missed: " + ", ".join(off) + "."]
    if sha:
        out += ["", f"Shipped file `data/synthetic_nat_day.trajdata.gz`: sha256 `{sha}`."]
    out += [
        "",
        "Regenerate this page (and the map, and the shipped file):",
        "",
        "```",
        ".venv/bin/python bench/calibrate_synthetic.py --write-data --write-docs",
        "```",
        "",
    ]
    if kept:
        out += [kept, ""]
    return "\n".join(out)


README_BEGIN, README_END = "<!-- calibration:begin -->", "<!-- calibration:end -->"


def readme_table(readme: Path, rows, largest, ref) -> None:
    """Replace the README's calibration table (between its two markers) by this run's."""
    text = readme.read_text()
    head, sep, rest = text.partition(README_BEGIN)
    _, sep2, tail = rest.partition(README_END)
    if not (sep and sep2):
        raise SystemExit(f"{readme}: markers {README_BEGIN} / {README_END} not found")
    table = "\n".join(table_lines(rows, largest, ref)[:-1])
    readme.write_text(head + README_BEGIN + "\n" + table + "\n" + README_END + tail)


def plot_routes(params: SyntheticDayParams, path: Path, *, seed: int, graph=None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from atmexp.data.airports import AIRPORTS
    from atmexp.data.geodesy import from_unit

    graph = graph if graph is not None else route_graph(params)
    plans = schedule(params, seed=seed)
    legs = sorted({(p.origin, p.dest, p.eastbound) for p in plans})
    fig, ax = plt.subplots(figsize=(12, 6.2))
    lon = np.linspace(params.grid.lon_min_deg, params.grid.lon_max_deg, 400)
    jet = params.jet
    ax.fill_between(
        lon,
        jet.axis_lat(lon) - jet.half_width_deg,
        jet.axis_lat(lon) + jet.half_width_deg,
        color="0.85",
        zorder=0,
        label=f"jet core (±σ = {jet.half_width_deg:g}°)",
    )
    ax.plot(lon, jet.axis_lat(lon), "k--", lw=1.2, zorder=3, label=f"jet axis ({jet.max_speed_ms:g} m/s core)")
    for eastbound, color, label in ((True, "tab:red", "eastbound"), (False, "tab:blue", "westbound")):
        first = True
        for o, d, e in legs:
            if e != eastbound:
                continue
            lat, lo = from_unit(graph.route(o, d))
            ax.plot(lo, lat, color=color, lw=0.5, alpha=0.6, zorder=2, label=label if first else None)
            first = False
    used = {p.origin for p in plans} | {p.dest for p in plans}
    for c in sorted(used):
        a = AIRPORTS[c]
        ax.plot(a.longitude, a.latitude, "ko", ms=2.5, zorder=4)
        ax.annotate(c, (a.longitude, a.latitude), fontsize=5.5, xytext=(2, 2), textcoords="offset points", zorder=4)
    ax.set_xlim(params.grid.lon_min_deg + 5, params.grid.lon_max_deg)
    ax.set_ylim(22, 76)
    ax.set_aspect(1.0 / np.cos(np.radians(50.0)))
    ax.set_xlabel("longitude (°)")
    ax.set_ylabel("latitude (°)")
    ax.set_title(
        f"Synthetic North Atlantic day: wind-optimal routes of {len(plans)} flights ({len(legs)} city-pair legs)"
    )
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(lw=0.3, alpha=0.5)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--file", type=Path, help="read this TrajDataV2 file instead of generating the day")
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--reference", type=Path, default=REFERENCE)
    ap.add_argument("--write-data", action="store_true", help=f"write the day to {SHIPPED.relative_to(ROOT)}")
    ap.add_argument(
        "--write-docs", action="store_true", help="write docs/calibration.md and docs/synthetic_day_routes.png"
    )
    ap.add_argument(
        "--write-baseline",
        action="store_true",
        help=f"write this day's γ to {BASELINE.relative_to(ROOT)} (the day the rise of γ is measured against)",
    )
    args = ap.parse_args(argv)
    ref = load_reference(args.reference)
    params = SyntheticDayParams()
    graph = route_graph(params)
    t0 = time.perf_counter()
    if args.file:
        from atmexp.data.trajdata import read_trajdata

        traj, _ = read_trajdata(args.file)
    else:
        traj = generate_day(params, seed=args.seed, graph=graph)
    t_gen = time.perf_counter() - t0
    summaries, gamma, tw_cache = [], {}, {}
    for raw, conf in conflicts_by_max_delay(traj, max_delays=ref["d_max"]):
        summaries.append(summarize_conflicts(conf, raw_conflicts=raw.num_rows, num_flights=traj.num_flights))
        comps = components(conf, num_flights=traj.num_flights)
        tws = component_treewidths(conflict_graph(conf), comps, exact_limit=TREEWIDTH_EXACT_LIMIT, cache=tw_cache)
        fit = treewidth_slope(np.array([c.num_flights for c in comps]), np.array([tw.value for tw in tws]))
        gamma[conf.max_delay] = (fit.slope, fit.stderr)
    seconds = time.perf_counter() - t0
    rows, ok = compare(summaries, ref)
    s60 = {s.max_delay: s for s in summaries}[60]
    largest = (s60.largest_component_flights, s60.largest_component_conflicts)
    largest_ok = all(v[3] for v in largest_checks(largest, ref).values())
    baseline = json.loads(BASELINE.read_text()) if BASELINE.exists() and not args.write_baseline else None
    gamma_rows = gamma_checks(gamma, baseline)
    gamma_ok = baseline is not None and all(risen is not False for *_, risen in gamma_rows)
    print(f"{traj.num_flights} flights, {traj.num_points} points; generate/read {t_gen:.1f} s, total {seconds:.1f} s")
    print(text_table(rows))
    print(largest_line(largest, ref).replace("**", ""))
    for line in gamma_lines(gamma_rows, baseline):
        print(line.replace("**", ""))
    worst = max(abs(r[s][2]) for r in rows for s in STATS)
    print(
        f"worst relative error {worst:.1%}; 45 cells within ±{TOLERANCE:.0%}: {ok}; largest component: "
        f"{largest_ok}; γ risen at every d_max >= {GAMMA_FROM}: {gamma_ok}"
    )
    # the exit status from the targets task=dataset_stats checks (the flags above are for the tables)
    checks = calibration.targets(
        {x.max_delay: asdict(x) for x in summaries},
        {d: g for d, (g, _) in gamma.items()},
        study=ref,
        baseline=None if baseline is None else calibration.baseline_gamma(BASELINE),
    )
    ok = baseline is not None and all(t.met for t in checks)
    sha = None
    if args.write_data:
        from atmexp.data.trajdata import write_trajdata

        write_trajdata(traj, SHIPPED)
        sha = hashlib.sha256(SHIPPED.read_bytes()).hexdigest()
        print(f"wrote {SHIPPED} ({SHIPPED.stat().st_size} bytes, sha256 {sha})")
    elif SHIPPED.exists():
        sha = hashlib.sha256(SHIPPED.read_bytes()).hexdigest()
    if args.write_baseline:
        day_sha = hashlib.sha256(args.file.read_bytes()).hexdigest() if args.file else sha
        BASELINE.write_text(
            json.dumps(
                {
                    "about": "γ per d_max of the baseline day (bench/calibrate_synthetic.py --write-baseline)",
                    "day_sha256": day_sha,
                    "gamma": {str(d): g for d, (g, _) in sorted(gamma.items())},
                },
                indent=1,
            )
            + "\n"
        )
        print(f"wrote {BASELINE}")
    if args.write_docs:
        docs = ROOT / "docs"
        docs.mkdir(exist_ok=True)
        page = docs / "calibration.md"
        page.write_text(
            markdown(
                rows,
                largest,
                ref,
                gamma_rows=gamma_rows,
                baseline=baseline,
                ok=ok,
                seconds=seconds,
                sha=sha,
                kept=kept_section(page),
            )
        )
        plot_routes(params, docs / "synthetic_day_routes.png", seed=args.seed, graph=graph)
        readme_table(ROOT / "README.md", rows, largest, ref)
        print(f"wrote {docs / 'calibration.md'}, {docs / 'synthetic_day_routes.png'} and the README's table")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
