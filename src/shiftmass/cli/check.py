"""``shiftmass check SCENARIO.toml``: validate a scenario file and print a summary.

Every problem of the file is reported with its key path, value and allowed range (exit code 2); a valid
file prints the resolved design (SI) and exits 0. ``--resolved`` prints the fully resolved scenario as
TOML instead (every default filled in), the form a campaign stores.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers) -> None:
    parser = subparsers.add_parser("check", help="validate a scenario file and print a summary")
    parser.add_argument("scenario", type=Path, help="scenario file (TOML), see docs/scenario.md")
    parser.add_argument("--resolved", action="store_true", help="print the resolved scenario as TOML")
    parser.set_defaults(handler=_handle)


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.simulation.scenario import describe, load_scenario

    scenario = load_scenario(args.scenario)
    print(scenario.to_toml() if args.resolved else describe(scenario))
    return 0
