"""``shiftmass sweep SCENARIO.toml --set key=v1,v2,... [--set ...]``: one campaign per design point of the
grid (all combinations of the values), with the same sample seeds at every point."""

from __future__ import annotations

import argparse

from shiftmass.cli.run import (add_campaign_arguments, announce_estimate, campaign_options, output_folder, run_resumable,
                              start_workers_early)


def register(subparsers) -> None:
    parser = subparsers.add_parser("sweep", help="run or resume a grid of design points (common random numbers)")
    add_campaign_arguments(parser, "campaigns/<scenario name>-sweep")
    parser.add_argument("--set", dest="settings", action="append", required=True, metavar="KEY=V1,V2,...",
                        help="a scenario key and its values, e.g. controller.bandwidth_factor=1,2,4 (repeatable)")
    parser.set_defaults(handler=_handle)


def parse_grid(settings: list[str]) -> dict[str, list]:
    """``["a.b=1,2", "c=x"]`` → ``{"a.b": [1, 2], "c": ["x"]}`` (values as in scenario overrides; commas
    inside brackets, braces or quotes belong to the value)."""
    from shiftmass.simulation.scenario import parse_sweep_values

    grid: dict[str, list] = {}
    for setting in settings:
        key, separator, values = setting.partition("=")
        key = key.strip()
        if not separator or not key or not values.strip():
            raise ValueError(f"--set {setting!r}: expected KEY=V1,V2,...")
        if key in grid:
            raise ValueError(f"--set {key}: given twice")
        grid[key] = parse_sweep_values(values)
    return grid


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.simulation.scenario import load_scenario

    grid = parse_grid(args.settings)
    scenario = load_scenario(args.scenario)
    out = output_folder(args, f"{scenario.name}-sweep")
    points = 1
    for values in grid.values():
        points *= len(values)
    start_workers_early(args, scenario, points)
    from shiftmass.simulation.campaign import run_sweep

    announce_estimate(args, scenario, out, points)
    return run_resumable("sweep", out, args, lambda: run_sweep(scenario, grid, out, **campaign_options(args)))
