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
EXIT_INTERRUPTED = 130  # as a shell reports SIGINT (SIGTERM 143, SIGHUP 129)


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
    from shiftmass.simulation.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    out = output_folder(args, scenario.name)
    start_workers_early(args, scenario)
    from shiftmass.simulation.campaign import run_campaign

    announce_estimate(args, scenario, out)
    return run_resumable("run", out, args, lambda: run_campaign(scenario, out, **campaign_options(args)))


def start_workers_early(args: argparse.Namespace, scenario, points: int = 1) -> None:
    """When the campaign will use local worker processes (more than one batch, or ``--workers`` given), start
    their forkserver now: it imports the package while this process imports the campaign machinery."""
    if args.executor != "processes":
        return
    samples = args.samples if args.samples is not None else scenario.campaign.samples
    if points * -(-samples // scenario.campaign.batch_size) > 1 or args.workers is not None:
        from shiftmass.simulation.executors import start_forkserver

        start_forkserver()


def output_folder(args: argparse.Namespace, name: str) -> Path:
    """``--out``, or ``campaigns/<name>`` (never outside ``campaigns/``); checked writable before any work."""
    from shiftmass.cli.paths import check_writable_folder, output_under

    if args.out is not None:
        check_writable_folder(args.out, "--out")
        return args.out
    out = output_under(DEFAULT_ROOT, name)
    check_writable_folder(out, "the default output folder (give --out to choose another)")
    return out


def announce_estimate(args: argparse.Namespace, scenario, out: Path, points: int = 1) -> None:
    """Refuse a campaign that cannot fit (ResourceError: the estimate and the key to change); print the
    estimate of a large one on stderr (unless ``--quiet``)."""
    from shiftmass.simulation.resources import check_fits, is_large
    from shiftmass.simulation.scenario import with_overrides
    from shiftmass.simulation.storage import BATCH_DIR

    if args.samples is not None:
        scenario = with_overrides(scenario, {"campaign.samples": args.samples})
    batches = Path(out) / BATCH_DIR
    written = sum(path.stat().st_size for path in batches.rglob("*") if path.is_file()) if batches.is_dir() else 0
    found = check_fits(scenario, out, args.workers, points, written)
    if is_large(found) and not args.quiet:
        print("shiftmass: a large campaign; estimate:\n" + "\n".join(f"  {line}" for line in found.lines()),
              file=sys.stderr)


class Interrupted(KeyboardInterrupt):
    """A stop signal (SIGINT, SIGTERM, SIGHUP) received during a campaign."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


STOP_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


class _StopSignals:
    """While active, SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` in the main thread (the campaign
    then stops its workers and keeps what is committed); a second signal during that clean-up stops the
    workers and exits at once (128 + the first signal's number), so Ctrl-C twice never hangs."""

    def __init__(self):
        self.received: int | None = None
        self._previous = {}

    def _handle(self, signum, frame):
        import os

        if self.received is not None:
            from shiftmass.simulation.executors import terminate_all

            terminate_all()
            os.write(2, b"shiftmass: interrupted again; stopped at once (the committed batches are kept)\n")
            os._exit(128 + self.received)
        self.received = signum
        raise Interrupted(signum)

    def __enter__(self):
        import signal

        for name in STOP_SIGNALS:
            number = getattr(signal, name, None)
            if number is not None:
                self._previous[number] = signal.signal(number, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        import signal

        for number, previous in self._previous.items():
            signal.signal(number, previous)


def _kept_text(out: Path) -> str:
    """What an interrupted campaign keeps, e.g. ``9 of 96 samples``."""
    from shiftmass.simulation.storage import CampaignStore

    try:
        store = CampaignStore(out)
        identity = store.read_manifest()["identity"]
        size, total = identity["batch_size"], identity["samples"]
        kept = sum(min(size, total - number * size) for number in store.completed_batches())
        return f"{kept} of {total} samples are kept in {out}"
    except (OSError, ValueError, KeyError):
        return f"the completed batches are kept in {out}"


def run_resumable(command: str, out: Path, args: argparse.Namespace, work) -> int:
    """Run ``work()`` (which returns the result directory) and print that directory unless ``--quiet``.
    SIGINT, SIGTERM and SIGHUP stop the workers, keep the committed batches and exit 130, 143 or 129 (as a
    shell reports the signal) with a hint to resume."""
    import signal

    with _StopSignals() as signals:
        try:
            path = work()
        except BaseException as exc:
            if signals.received is None and not isinstance(exc, KeyboardInterrupt):
                raise
            number = signals.received or signal.SIGINT
            name = signal.Signals(number).name
            print(f"shiftmass {command}: interrupted ({name}); {_kept_text(out)}; run the same command again to "
                  "resume", file=sys.stderr)
            return 128 + number
    if not args.quiet:
        print(path)
    return 0
