"""``shiftmass size SCENARIO --require "METRIC <= VALUE UNIT" … --vary KEY=LOW..HIGH [--vary KEY2=…]
[--altitudes …]``: per altitude, the smallest value of one design variable — or, for two, the design of least
total shifting mass — whose requirements hold as one-sided tolerance bounds (coverage ``--coverage`` of the
runs, confidence ``--confidence``; failed samples count as violations).

``--estimate`` gives the linear answer without any Monte Carlo: the static balance (Eq. 37) and, for the
yaw PID, the linear closed loop (Eqs. 38–42). Otherwise a monotone search (one variable: screened bisection
started at the linear prediction; two: the grid refined around the frontier; ``--grid``: every value), the
scenario's seed in every design (common random numbers), each evaluated design a resumable campaign under
``--out``, monotonicity checked with a fallback to the whole grid; a table, ``size.nc`` and the chart
``size.png`` (``analyses/sizing.py``). Infeasible requirements are an answer (exit 0), not an error.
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
    parser.add_argument("--vary", metavar="KEY=LOW..HIGH", action="append", default=[],
                        help="design variable and its range, e.g. masses[0].mass_fraction=0.005..0.1 (feasibility "
                        "must grow with it); twice for two variables (the first is the objective's, e.g. "
                        "masses[0].travel_over_radius=0.2..0.9 as the second: a symmetric travel ±v)")
    parser.add_argument("--steps", default="9", metavar="N[,N2]",
                        help="grid values over each range (default 9; one per variable as N1,N2)")
    parser.add_argument("--altitudes", metavar="KM,KM,…", help="altitudes (km) to size at (default: the scenario's)")
    parser.add_argument("--coverage", type=float, default=0.99, help="fraction of runs (default 0.99)")
    parser.add_argument("--confidence", type=float, default=0.95, help="confidence of the bound (default 0.95)")
    parser.add_argument("--samples", type=positive_int, help="samples per design to start with (overrides "
                        "campaign.samples; raised to what the bound needs)")
    parser.add_argument("--max-samples", type=positive_int, help="most samples per design while the decision is "
                        "not clear (default 4 × the start)")
    parser.add_argument("--grid", action="store_true", help="one variable: evaluate every grid value (no "
                        "monotonicity assumed; for a response the search found or suspects non-monotone)")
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


def _steps(text: str, count: int) -> list[int]:
    """``--steps N`` (every variable) or ``N1,N2`` (one per variable), each ≥ 2."""
    try:
        values = [int(value) for value in str(text).split(",")]
    except ValueError:
        values = []
    if len(values) == 1:
        values = values * count
    if len(values) != count or any(value < 2 for value in values):
        raise ValueError(f"--steps {text!r}: expected one integer ≥ 2 or one per --vary ({count}), e.g. 9 or 9,5")
    return values


def _grid(low: float, high: float, steps: int) -> list[float]:
    import numpy as np

    return [float(f"{value:.12g}") for value in np.linspace(low, high, steps)]  # 0.01, not 0.010000000000000002


def _predicted_index(grid: list[float], estimate, requirements) -> int | None:
    """The grid index the linear closed loop predicts as the answer for a ``masses[0].mass_fraction``
    variable: the smallest fraction whose linear travel fits the rails and every travel requirement, provided
    its pointing meets every yaw requirement (None: no prediction, the bisection starts at the top)."""
    from shiftmass.simulation.sizing import CLOSED_LOOP_MODEL_ERROR, linear_travel_map

    limit = estimate.travel_limit
    for requirement in requirements:
        if requirement.metric == "max_abs_travel":
            limit = min(limit, requirement.limit)
        elif requirement.metric == "max_abs_euler" and requirement.component == "yaw":
            if estimate.max_pointing * (1.0 + CLOSED_LOOP_MODEL_ERROR["pointing"]) > requirement.limit:
                return None
        else:
            return None
    travel = linear_travel_map({0.0: estimate}, grid)[0]
    fitting = [index for index, value in enumerate(travel) if value <= limit]
    return fitting[0] if fitting else None


def _search(scenario, args, altitudes: list[float]) -> list[dict]:
    from shiftmass.analyses.sizing import write_design_space
    from shiftmass.simulation.executors import make_executor
    from shiftmass.simulation.scenario import PidYawSpec, with_overrides
    from shiftmass.simulation.sizing import (campaign_evaluator, closed_loop_estimate, design_overrides,
                                             evaluations_dataset, frontier_search, linear_estimate, monotone_search,
                                             nominal_flow, parse_requirement, screened_search)

    if not args.require:
        raise ValueError("give at least one --require 'METRIC <= VALUE UNIT' (or --estimate)")
    if not args.vary:
        raise ValueError("give the design variable: --vary KEY=LOW..HIGH (or --estimate)")
    if args.grid and len(args.vary) != 1:
        raise ValueError("--grid applies to one design variable (two variables: the frontier search checks "
                         "monotonicity and falls back to the grid by itself)")
    if len(args.vary) > 2:
        raise ValueError(f"--vary given {len(args.vary)} times: one or two design variables")
    for name, value in (("--coverage", args.coverage), ("--confidence", args.confidence)):
        if not 0.0 < value < 1.0:
            raise ValueError(f"{name} {value!r}: must lie strictly between 0 and 1")
    requirements = [parse_requirement(text) for text in args.require]
    ranges = [parse_range(text) for text in args.vary]
    keys = [key for key, _, _ in ranges]
    if len(set(keys)) != len(keys):
        raise ValueError(f"--vary: the same key twice ({keys[0]}); give two different design variables")
    if args.samples is not None:
        scenario = with_overrides(scenario, {"campaign.samples": args.samples})
    with_overrides(scenario, design_overrides(keys, [low for _, low, _ in ranges]))  # a bad key fails here
    grids = [_grid(low, high, steps) for (_, low, high), steps in zip(ranges, _steps(args.steps, len(ranges)))]
    root = args.out if args.out is not None else DEFAULT_ROOT / f"{scenario.name}-size"
    rows, results, estimates, static = [], {}, {}, {}
    mass_index = _mass_fraction_index(keys[0])
    executor = make_executor(args.executor, args.workers, quiet=True)
    try:
        for altitude in altitudes:
            point = _at_altitude(scenario, altitude)
            start = None
            if mass_index == 0 and len(point.masses) >= 1:
                try:
                    flow = nominal_flow(point)
                    static[altitude] = linear_estimate(point, flow)[0].min_mass_fraction
                    if isinstance(point.controller, PidYawSpec) and len(point.masses) == 1:
                        estimates[altitude] = closed_loop_estimate(point, flow)
                        start = _predicted_index(grids[0], estimates[altitude], requirements)
                except ValueError:  # not a sphere host: no linear estimate on the chart, no guided start
                    pass
            evaluate = campaign_evaluator(point, keys, requirements, root / f"altitude={altitude:g}km",
                                          executor=executor, coverage=args.coverage, confidence=args.confidence,
                                          max_samples=args.max_samples)
            if len(keys) == 1:
                if args.grid:
                    result = monotone_search(grids[0], evaluate, exhaustive=True)
                else:
                    result = screened_search(grids[0], evaluate, evaluate.screen, start=start)
                chosen = next((e for e in result.evaluations if e.value == result.answer), result.best)
                objective = None
            else:
                def total_mass(first, second, point=point):
                    return sum(mass.mass for mass in with_overrides(point, design_overrides(keys, (first, second))).masses)

                result = frontier_search(grids[0], grids[1], evaluate, objective=total_mass)
                chosen = next((e for e in result.evaluations if (e.value, e.second) == result.answer), result.best)
                objective = result.objective
            results[altitude] = result
            rows.append(_row(altitude, keys, result, chosen, requirements, objective, estimates.get(altitude), start,
                             grids))
    finally:
        if executor is not None:
            executor.close()
    caption = _caption(scenario, args, keys, grids, requirements, bool(estimates))
    data = evaluations_dataset(results, keys, requirements, args.coverage, args.confidence, grids, estimates or None,
                               static or None, caption, "total shifting mass (kg)" if len(keys) == 2 else keys[0])
    png, netcdf = write_design_space(data, root)
    for row in rows:
        row["files"] = [str(netcdf), str(png)]
    return rows


def _finite(value):
    return value if value is not None and math.isfinite(value) else None


def _row(altitude, keys, result, chosen, requirements, objective, estimate, start, grids) -> dict:
    row = {
        "altitude_km": altitude, "variables": keys, "answer": None if result.answer is None else (
            result.answer if len(keys) == 1 else list(result.answer)),
        "feasible": result.answer is not None, "monotone": result.monotone, "used_grid": result.used_grid,
        "notes": result.notes, "design": chosen.value if len(keys) == 1 else [chosen.value, chosen.second],
        "worst_margin": _finite(chosen.worst_margin),
        "requirements": [{"requirement": r.text, "bound": _finite(c.bound), "limit": c.limit, "met": c.met, "n": c.n,
                          "n_needed": c.n_needed, "n_exceeding": c.n_exceeding,
                          "confidence_achieved": c.confidence_achieved} for r, c in zip(requirements, chosen.checks)],
        "evaluated": [{"value": e.value, **({"second": e.second} if e.second is not None else {}),
                       "feasible": e.feasible, "worst_margin": _finite(e.worst_margin), "samples": e.checks[0].n,
                       "directory": e.directory} for e in result.evaluations],
    }
    if len(keys) == 2:
        row["objective_total_shifting_mass_kg"] = objective
        row["frontier"] = [{"second": second, "smallest_first": first} for second, first in result.frontier]
    if estimate is not None:
        row["linear"] = {"min_mass_fraction": _finite(estimate.min_mass_fraction),
                         "max_pointing_rad": estimate.max_pointing, "max_travel_m": estimate.max_travel,
                         "predicted_grid_value": None if start is None else grids[0][start]}
    return row


def _caption(scenario, args, keys, grids, requirements, linear: bool) -> str:
    from shiftmass.analyses.common import plural
    from shiftmass.simulation.sizing import CLOSED_LOOP_MODEL_ERROR

    grid_text = "; ".join(f"{key} ∈ {{{', '.join(f'{v:g}' for v in grid)}}}" for key, grid in zip(keys, grids))
    orbit = scenario.orbit
    profile = dict(scenario.given.get("scenario", {})).get("profile", "none")
    objective = ("objective: the smallest value of the variable" if len(keys) == 1 else
                 "objective: total shifting mass (kg), ties to the smaller first then second variable")
    return (f"What was run: `shiftmass size` on scenario {scenario.name!r} (profile {profile!r}), "
            f"{plural(orbit.duration / orbit.period, 'orbit')} per run from the scenario's initial conditions; requirements "
            f"{'; '.join(r.text for r in requirements)} for {100 * args.coverage:g} % of the runs with "
            f"{100 * args.confidence:g} % confidence (one-sided Wilks bound; failed samples count as violations); "
            f"{grid_text}; {objective}.\n"
            f"Samples: every design is a campaign with the scenario's seed (common random numbers), "
            f"≥ {max(scenario.campaign.samples, 1)} samples raised to what the bound needs, a first stage of 1/8 that "
            f"rejects hopeless designs, doubling while undecided up to "
            f"{args.max_samples or 'four times the start'}; "
            + ("every grid value evaluated (--grid); " if args.grid else
               "monotone search (screened bisection / frontier refinement); ")
            + "monotonicity checked on the evaluated designs (no feasible region drawn where it fails).\n"
            + (f"Linear estimates on the nominal (dispersion-free) run: static balance of Eq. 37 and the linear closed "
            f"loop of Eqs. 38–42 under the engine's PID design (stated model error ±"
            f"{100 * CLOSED_LOOP_MODEL_ERROR['travel']:g} % travel, ±{100 * CLOSED_LOOP_MODEL_ERROR['pointing']:g} % "
            f"pointing); contours: its travel, scaled with M_total/m." if linear else
               "No linear estimate for this scenario (it needs the yaw PID on a sphere host)."))


def _mass_fraction_index(key: str) -> int | None:
    """The mass index of a ``masses[i].mass_fraction`` key (the static-balance estimate applies), else None."""
    import re

    match = re.fullmatch(r"masses\[(\d+)\]\.mass_fraction", key)
    return int(match.group(1)) if match else None


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.simulation.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    altitudes = _altitudes(args.altitudes, scenario)
    if args.estimate:
        rows = _estimate(scenario, altitudes)
        if args.json:
            print(json.dumps({"mode": "estimate", "rows": rows}, indent=2))
            return 0
        from rich.console import Console
        from rich.table import Table

        console = Console()
        from shiftmass.simulation.sizing import CLOSED_LOOP_MODEL_ERROR

        error = CLOSED_LOOP_MODEL_ERROR
        table = Table(title=f"{scenario.name}: linear estimate on the nominal run, no dispersions: static balance "
                            f"(Eq. 37) and linear closed loop (Eqs. 38–42; model error ±{100 * error['travel']:g} % "
                            f"travel, ±{100 * error['pointing']:g} % pointing)")
        for header in ("km", "mass", "travel mm Eq.37", "travel mm loop", "rails mm", "|ψ|° loop", "m/M",
                       "m/M Eq.37", "m/M loop"):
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
    from rich.console import Console
    from rich.table import Table

    console = Console()
    keys = rows[0]["variables"]
    goal = (f"smallest {keys[0]}" if len(keys) == 1 else
            f"least total shifting mass over {keys[0]} × {keys[1]}")
    table = Table(title=f"{scenario.name}: {goal} meeting {'; '.join(args.require)} for {100 * args.coverage:g} % "
                        f"of runs, {100 * args.confidence:g} % confidence")
    for header in ("km", "answer", "margin", "conf.", "n", "designs", "linear", "note"):
        table.add_column(header, justify="right")

    def show(value):
        return f"{value:.4g}" if not isinstance(value, list) else ", ".join(f"{v:.4g}" for v in value)

    for row in rows:
        reached = min(entry["confidence_achieved"] for entry in row["requirements"])
        answer = show(row["answer"]) if row["feasible"] else f"none (best {show(row['design'])})"
        if len(keys) == 2 and row["feasible"]:
            answer += f" ({1e3 * row['objective_total_shifting_mass_kg']:.4g} g)"
        margin = "no bound" if row["worst_margin"] is None else f"{row['worst_margin']:.3g}"
        linear = row.get("linear")
        linear_text = "–" if linear is None or linear["min_mass_fraction"] is None else (
            f"{linear['min_mass_fraction']:.3g}, {math.degrees(linear['max_pointing_rad']):.2g}°")
        table.add_row(f"{row['altitude_km']:g}", answer, margin, f"{100 * reached:.3g} %",
                      str(row["requirements"][0]["n"]), str(len(row["evaluated"])), linear_text,
                      "; ".join(row["notes"]) or "monotone")
    console.print(table)
    console.print("margin: smallest (limit − bound)/|limit| at the answer (or the best design); conf.: confidence "
                  "reached, P(Binomial(n, coverage) ≤ n − exceeding − 1); n: samples there; designs: campaigns run; "
                  "linear: the closed loop's m/M for the rails and its max |ψ| (nominal run, Eqs. 38–42)")
    console.print(f"evaluated designs: {rows[0]['files'][0]}; chart: {rows[0]['files'][1]}")
    return 0
