"""``shiftmass check SCENARIO.toml``: validate a scenario file and print a summary.

Every problem of the file is reported with its key path, value and allowed range (exit code 2); a valid
file prints the resolved design (SI) and exits 0. ``--resolved`` prints the fully resolved scenario as
TOML instead (every default filled in), the form a campaign stores.

The summary ends with the resource estimate of the campaign (steps, output size, memory per worker, wall
time); a campaign that cannot fit this machine (see ``shiftmass.simulation.resources``) is reported with
the estimate and the key to change, exit code 2. ``--out`` names the folder whose free disk is checked
(default: where ``shiftmass run`` would write).
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers) -> None:
    parser = subparsers.add_parser("check", help="validate a scenario file and print a summary")
    parser.add_argument("scenario", type=Path, help="scenario file (TOML), see docs/scenario.md")
    parser.add_argument("--resolved", action="store_true", help="print the resolved scenario as TOML")
    parser.add_argument("--out", type=Path, help="output folder whose free disk space is checked "
                        "(default: campaigns/<scenario name>)")
    parser.add_argument("--workers", type=int, help="workers assumed by the wall-time estimate (default: all cores)")
    parser.set_defaults(handler=_handle)


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.cli.run import DEFAULT_ROOT
    from shiftmass.simulation.resources import check_fits
    from shiftmass.simulation.scenario import describe, load_scenario

    scenario = load_scenario(args.scenario)
    found = check_fits(scenario, args.out if args.out is not None else DEFAULT_ROOT / scenario.name, args.workers)
    if args.resolved:
        print(scenario.to_toml())
    else:
        print(describe(scenario))
        print("\n".join(found.lines()))
    return 0
