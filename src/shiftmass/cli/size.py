"""``shiftmass size SCENARIO --require "METRIC <= VALUE UNIT" … --vary KEY=LOW..HIGH [--altitudes …]``: the
smallest value of one design variable whose requirements hold as one-sided tolerance bounds (coverage
``--coverage`` of the runs, confidence ``--confidence``; failed samples count as violations), per altitude.

``--estimate`` gives the instant static-balance answer (Eq. 37) without any Monte Carlo: the travel each
mass needs and the smallest mass fraction that keeps it within its travel limit. Otherwise a monotone
search (bisection over ``--steps`` grid values, the scenario's seed in every design: common random numbers;
each evaluated design is a resumable campaign under ``--out``) with a check of monotonicity and a fallback
to the whole grid. Infeasible requirements are an answer (exit 0), not an error.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from shiftmass.cli.run import DEFAULT_ROOT, positive_int


def register(subparsers) -> None:
    parser = subparsers.add_parser("size", help="smallest design meeting requirements with confidence")
    parser.add_argument("scenario", type=Path, help="scenario file (TOML)")
    parser.add_argument("--require", action="append", default=[], metavar="'METRIC <= VALUE UNIT'",
                        help="e.g. 'max_abs_euler[yaw] <= 0.5 deg' (repeatable; units rad deg m cm mm s min h)")
    parser.add_argument("--vary", metavar="KEY=LOW..HIGH", help="design variable and its range, e.g. "
                        "masses[0].mass_fraction=0.005..0.1 (feasibility must grow with it)")
    parser.add_argument("--steps", type=positive_int, default=9, help="grid values over the range (default 9)")
    parser.add_argument("--altitudes", metavar="KM,KM,…", help="altitudes (km) to size at (default: the scenario's)")
    parser.add_argument("--coverage", type=float, default=0.99, help="fraction of runs (default 0.99)")
    parser.add_argument("--confidence", type=float, default=0.95, help="confidence of the bound (default 0.95)")
    parser.add_argument("--samples", type=positive_int, help="samples per design to start with (overrides "
                        "campaign.samples; raised to what the bound needs)")
    parser.add_argument("--max-samples", type=positive_int, help="most samples per design while the decision is "
                        "not clear (default 4 × the start)")
    parser.add_argument("--estimate", action="store_true", help="linear static-balance answer only (Eq. 37)")
    parser.add_argument("--out", type=Path, help=f"campaigns of the evaluated designs (default "
                                                 f"{DEFAULT_ROOT}/<scenario name>-size)")
    parser.add_argument("--executor", choices=("serial", "processes"), default="processes")
    parser.add_argument("--workers", type=positive_int)
    parser.add_argument("--json", action="store_true", help="machine-readable output (SI units)")
    parser.set_defaults(handler=_handle)


def parse_range(text: str) -> tuple[str, float, float]:
    """``KEY=LOW..HIGH`` → (key, low, high) with low < high."""
    key, separator, bounds = (text or "").partition("=")
    low, dots, high = bounds.partition("..")
    try:
        low_value, high_value = float(low), float(high)
    except ValueError:
        low_value = high_value = math.nan
    if not separator or not key.strip() or not dots or not low_value < high_value:
        raise ValueError(f"--vary {text!r}: expected KEY=LOW..HIGH with LOW < HIGH, e.g. "
                         "masses[0].mass_fraction=0.005..0.1")
    return key.strip(), low_value, high_value


def _altitudes(text: str | None, scenario) -> list[float]:
    if not text:
        return [scenario.orbit.altitude / 1e3]
    try:
        values = [float(value) for value in text.split(",")]
    except ValueError:
        raise ValueError(f"--altitudes {text!r}: expected comma-separated numbers in km, e.g. 250,300,350") from None
    return values


def _at_altitude(scenario, altitude_km: float):
    from shiftmass.simulation.scenario import with_overrides

    return with_overrides(scenario, {"orbit.altitude_km": altitude_km})


def _estimate(scenario, altitudes: list[float]) -> list[dict]:
    """Per altitude and mass: the static balance (Eq. 37) and, for the 1-DOF yaw PID on a sphere, the linear
    closed loop (Eqs. 38–42) over the same nominal flow."""
    from shiftmass.simulation.scenario import PidYawSpec
    from shiftmass.simulation.sizing import CLOSED_LOOP_MODEL_ERROR, closed_loop_estimate, linear_estimate, nominal_flow

    def finite(value):
        return value if math.isfinite(value) else None

    rows = []
    for altitude in altitudes:
        point = _at_altitude(scenario, altitude)
        flow = nominal_flow(point)
        loop = closed_loop_estimate(point, flow) if isinstance(point.controller, PidYawSpec) else None
        for entry in linear_estimate(point, flow):
            row = {"altitude_km": altitude, "mass": entry.mass, "flow_angle": entry.flow_angle,
                   "com_shift_m": entry.com_shift, "travel_m": entry.travel, "travel_limit_m": entry.travel_limit,
                   "mass_fraction": entry.mass_fraction, "min_mass_fraction": finite(entry.min_mass_fraction)}
            if loop is not None:
                row["closed_loop"] = {
                    "natural_frequency_rad_s": loop.natural_frequency, "crossover_rad_s": finite(loop.crossover),
                    "gains": list(loop.gains), "max_travel_m": loop.max_travel, "max_pointing_rad": loop.max_pointing,
                    "rms_pointing_rad": loop.rms_pointing, "saturates": loop.saturates,
                    "min_mass_fraction": finite(loop.min_mass_fraction), "model_error": CLOSED_LOOP_MODEL_ERROR}
            rows.append(row)
    return rows


def _search(scenario, args, altitudes: list[float]) -> list[dict]:
    import numpy as np

    from shiftmass.analyses.common import write_dataset
    from shiftmass.simulation.scenario import with_overrides
    from shiftmass.simulation.sizing import (campaign_evaluator, evaluations_dataset, linear_estimate, monotone_search,
                                             parse_requirement, plot_design_space)

    if not args.require:
        raise ValueError("give at least one --require 'METRIC <= VALUE UNIT' (or --estimate)")
    if not args.vary:
        raise ValueError("give the design variable: --vary KEY=LOW..HIGH (or --estimate)")
    for name, value in (("--coverage", args.coverage), ("--confidence", args.confidence)):
        if not 0.0 < value < 1.0:
            raise ValueError(f"{name} {value!r}: must lie strictly between 0 and 1")
    requirements = [parse_requirement(text) for text in args.require]
    key, low, high = parse_range(args.vary)
    if args.samples is not None:
        scenario = with_overrides(scenario, {"campaign.samples": args.samples})
    with_overrides(scenario, {key: low})  # a bad key or value fails here, before any run
    grid = [float(f"{value:.12g}") for value in np.linspace(low, high, args.steps)]  # 0.01, not 0.010000000000000002
    root = args.out if args.out is not None else DEFAULT_ROOT / f"{scenario.name}-size"
    rows, results, estimate = [], {}, {}
    mass_index = _mass_fraction_index(key)
    for altitude in altitudes:
        point = _at_altitude(scenario, altitude)
        if mass_index is not None and mass_index < len(point.masses):
            try:
                estimate[altitude] = linear_estimate(point)[mass_index].min_mass_fraction
            except ValueError:  # not a sphere host: no static-balance line on the chart
                pass
        evaluate = campaign_evaluator(point, key, requirements, root / f"altitude={altitude:g}km",
                                      executor=args.executor, coverage=args.coverage, confidence=args.confidence,
                                      workers=args.workers, max_samples=args.max_samples)
        result = results[altitude] = monotone_search(grid, evaluate)
        chosen = next((e for e in result.evaluations if e.value == result.answer), result.best)
        rows.append({
            "altitude_km": altitude, "variable": key, "answer": result.answer, "feasible": result.answer is not None,
            "monotone": result.monotone, "used_grid": result.used_grid, "notes": result.notes,
            "design": chosen.value, "worst_margin": chosen.worst_margin if math.isfinite(chosen.worst_margin) else None,
            "requirements": [{"requirement": r.text, "bound": c.bound if math.isfinite(c.bound) else None,
                              "limit": c.limit, "met": c.met, "n": c.n, "n_needed": c.n_needed,
                              "n_exceeding": c.n_exceeding, "confidence_achieved": c.confidence_achieved}
                             for r, c in zip(requirements, chosen.checks)],
            "evaluated": [{"value": e.value, "feasible": e.feasible,
                           "worst_margin": e.worst_margin if math.isfinite(e.worst_margin) else None,
                           "samples": e.checks[0].n, "directory": e.directory} for e in result.evaluations],
        })
    data = evaluations_dataset(results, key, requirements, args.coverage, args.confidence)
    netcdf = write_dataset(data, root / "size.nc")
    plot_design_space(data, root / "size.png", estimate)
    for row in rows:
        row["files"] = [str(netcdf), str(root / "size.png")]
    return rows


def _mass_fraction_index(key: str) -> int | None:
    """The mass index of a ``masses[i].mass_fraction`` key (the static-balance estimate applies), else None."""
    import re

    match = re.fullmatch(r"masses\[(\d+)\]\.mass_fraction", key)
    return int(match.group(1)) if match else None


def _handle(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from shiftmass.simulation.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    altitudes = _altitudes(args.altitudes, scenario)
    console = Console()
    if args.estimate:
        rows = _estimate(scenario, altitudes)
        if args.json:
            print(json.dumps({"mode": "estimate", "rows": rows}, indent=2))
            return 0
        from shiftmass.simulation.sizing import CLOSED_LOOP_MODEL_ERROR

        error = CLOSED_LOOP_MODEL_ERROR
        table = Table(title=f"{scenario.name}: linear estimate on the nominal run, no dispersions: static balance "
                            f"(Eq. 37) and linear closed loop (Eqs. 38–42; model error ±{100 * error['travel']:g} % "
                            f"travel, ±{100 * error['pointing']:g} % pointing)")
        for header in ("altitude km", "mass", "travel mm (Eq. 37)", "travel mm (loop)", "limit mm", "max |ψ| deg (loop)",
                       "m/M now", "m/M needed (Eq. 37)", "m/M needed (loop)"):
            table.add_column(header, justify="right")

        def fraction(value):
            return "none (shift > limit)" if value is None else f"{100 * value:.3g} %"

        for row in rows:
            loop = row.get("closed_loop")
            table.add_row(f"{row['altitude_km']:g}", row["mass"], f"{1e3 * row['travel_m']:.3g}",
                          "–" if loop is None else f"{1e3 * loop['max_travel_m']:.3g}",
                          f"{1e3 * row['travel_limit_m']:.3g}",
                          "–" if loop is None else f"{math.degrees(loop['max_pointing_rad']):.3g}",
                          f"{100 * row['mass_fraction']:.3g} %", fraction(row["min_mass_fraction"]),
                          "–" if loop is None else fraction(loop["min_mass_fraction"]))
        console.print(table)
        return 0
    rows = _search(scenario, args, altitudes)
    if args.json:
        print(json.dumps({"mode": "search", "coverage": args.coverage, "confidence": args.confidence, "rows": rows},
                         indent=2))
        return 0
    table = Table(title=f"{scenario.name}: smallest {rows[0]['variable']} meeting "
                        f"{'; '.join(args.require)} for {100 * args.coverage:g} % of runs, "
                        f"{100 * args.confidence:g} % confidence")
    for header in ("altitude km", "answer", "worst margin (rel.)", "confidence reached", "designs run", "note"):
        table.add_column(header, justify="right")
    for row in rows:
        reached = min(entry["confidence_achieved"] for entry in row["requirements"])
        answer = f"{row['answer']:.4g}" if row["feasible"] else f"none (best {row['design']:.4g})"
        margin = "failed sample" if row["worst_margin"] is None else f"{row['worst_margin']:.3g}"
        table.add_row(f"{row['altitude_km']:g}", answer, margin, f"{100 * reached:.3g} %", str(len(row["evaluated"])),
                      "; ".join(row["notes"]) or "monotone")
    console.print(table)
    console.print(f"evaluated designs: {rows[0]['files'][0]}; chart: {rows[0]['files'][1]}")
    return 0
