"""``shiftmass figure NAME [--out DIR] [--quick]``: run one of the paper's figure analyses."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers) -> None:
    from shiftmass.analyses.registry import FIGURES

    parser = subparsers.add_parser("figure", help="reproduce a figure of the paper (PNG + netCDF)")
    parser.add_argument("name", choices=sorted(FIGURES) or None, help="figure to produce")
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    parser.add_argument("--quick", action="store_true", help="coarse grid, for smoke tests")
    parser.set_defaults(handler=_handle)


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.analyses.registry import run_figure

    for path in run_figure(args.name, args.out, quick=args.quick):
        print(path)
    return 0
