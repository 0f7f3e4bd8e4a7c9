"""``shiftmass run SCENARIO.toml``: run (or resume) a Monte Carlo campaign into a campaign directory.

Re-running the same command after an interruption computes only the missing batches. The options
shared with ``shiftmass sweep`` (executor, workers, output, ...) are defined here.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DEFAULT_ROOT = Path("campaigns")
DEFAULT_STABILISATION_DEG = 5.0
EXIT_INTERRUPTED = 130  # as a shell reports SIGINT


def positive_int(text: str) -> int:
    """argparse type: an integer ≥ 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be ≥ 1")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not 0.0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number > 0")
    return value


def add_campaign_arguments(parser: argparse.ArgumentParser, default_out: str) -> None:
    """Options common to ``run`` and ``sweep``."""
    parser.add_argument("scenario", type=Path, help="scenario file (TOML)")
    parser.add_argument("--samples", type=positive_int, help="number of samples (overrides campaign.samples)")
    parser.add_argument("--out", type=Path, help=f"output directory (default: {default_out})")
    parser.add_argument("--executor", choices=("serial", "processes", "dask"), default="processes",
                        help="where batches run (default: processes)")
    parser.add_argument("--workers", type=positive_int,
                        help="worker processes (default: all cores; for dask, of the local cluster started here)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="address of an existing Dask scheduler "
                        "(with --executor dask), e.g. tcp://10.0.0.1:8786")
    parser.add_argument("--stabilisation-deg", type=positive_float, default=DEFAULT_STABILISATION_DEG,
                        help="threshold of the stabilisation-time metric on max |euler| "
                             f"(deg, default {DEFAULT_STABILISATION_DEG:g})")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace the results in --out if they belong to another scenario or settings")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")


def campaign_options(args: argparse.Namespace) -> dict:
    """Keyword arguments of run_campaign / run_sweep from the parsed options."""
    import math

    return {"executor": args.executor, "workers": args.workers, "scheduler": args.scheduler,
            "samples": args.samples, "progress": not args.quiet, "overwrite": args.overwrite,
            "stabilisation_threshold": math.radians(args.stabilisation_deg)}


def register(subparsers) -> None:
    parser = subparsers.add_parser("run", help="run or resume a Monte Carlo campaign of a scenario")
    add_campaign_arguments(parser, f"{DEFAULT_ROOT}/<scenario name>")
    parser.set_defaults(handler=_handle)


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.simulation.campaign import run_campaign
    from shiftmass.simulation.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    out = output_folder(args, scenario.name)
    return run_resumable("run", out, args, lambda: run_campaign(scenario, out, **campaign_options(args)))


def output_folder(args: argparse.Namespace, name: str) -> Path:
    """``--out``, or ``campaigns/<name>`` (never outside ``campaigns/``); checked writable before any work."""
    from shiftmass.cli.paths import check_writable_folder, output_under

    if args.out is not None:
        check_writable_folder(args.out, "--out")
        return args.out
    out = output_under(DEFAULT_ROOT, name)
    check_writable_folder(out, "the default output folder (give --out to choose another)")
    return out


def run_resumable(command: str, out: Path, args: argparse.Namespace, work) -> int:
    """Run ``work()`` (which returns the result directory) and print that directory unless ``--quiet``;
    Ctrl-C keeps the completed batches and exits 130 with a hint to resume."""
    try:
        path = work()
    except KeyboardInterrupt:
        print(f"shiftmass {command}: interrupted; the completed batches are kept in {out}; run the same command "
              "again to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    if not args.quiet:
        print(path)
    return 0
