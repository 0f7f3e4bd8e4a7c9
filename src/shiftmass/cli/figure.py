"""``shiftmass figure NAME [--out DIR] [--quick] [--overwrite] [--profile paper|realistic]``: run one of the paper's figure analyses.

Existing PNG/netCDF files of the figure in ``--out`` are not replaced unless ``--overwrite``; both checks
(the folder is writable, nothing would be replaced) happen before the analysis starts.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers) -> None:
    from shiftmass.analyses.registry import FIGURES

    parser = subparsers.add_parser("figure", help="reproduce a figure of the paper (PNG + netCDF)")
    parser.add_argument("name", choices=sorted(FIGURES) or None, help="figure to produce")
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder (default: results)")
    parser.add_argument("--quick", action="store_true", help="coarse grid, for smoke tests")
    parser.add_argument("--overwrite", action="store_true", help="replace the figure's files already in --out")
    parser.add_argument("--profile", choices=("paper", "realistic"), default=None,
                        help="uncertainty profile of the Monte Carlo studies fig5/fig6 (default: realistic)")
    parser.set_defaults(handler=_handle)


def existing_outputs(name: str, out: Path) -> list[Path]:
    """Files of figure ``name`` already in ``out`` (``fig3`` writes ``fig3a_winds.png``, ``fig3b_…``)."""
    if not out.is_dir():
        return []
    patterns = (f"{name}_*.png", f"{name}_*.nc", f"{name}[a-z]_*.png", f"{name}[a-z]_*.nc")
    return sorted({path for pattern in patterns for path in out.glob(pattern)})


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.analyses.registry import run_figure
    from shiftmass.cli.errors import UserError
    from shiftmass.cli.paths import check_writable_folder

    check_writable_folder(args.out, "--out")
    existing = existing_outputs(args.name, args.out)
    if existing and not args.overwrite:
        names = ", ".join(path.name for path in existing)
        raise UserError(f"--out {args.out} already holds {names}; add --overwrite to replace them, or choose "
                        "another --out")
    try:
        paths = run_figure(args.name, args.out, quick=args.quick, profile=args.profile)
    except ValueError as exc:
        if args.profile is not None and "no uncertainty profile" in str(exc):
            raise UserError(str(exc)) from None
        raise
    for path in paths:
        print(path)
    return 0
