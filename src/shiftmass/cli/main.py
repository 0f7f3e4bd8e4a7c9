"""Entry point of the ``shiftmass`` console script.

Each command lives in its own module under ``shiftmass.cli`` and exposes ``register(subparsers)``,
which adds one sub-parser and sets ``handler`` (a callable taking the parsed namespace and returning an
exit code). Registration must stay cheap: heavy imports belong inside the handlers.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from shiftmass import __version__

COMMAND_MODULES: tuple[str, ...] = (
    "shiftmass.cli.tour",
    "shiftmass.cli.figure",
    "shiftmass.cli.data",
    "shiftmass.cli.check",
    "shiftmass.cli.run",
    "shiftmass.cli.sweep",
    "shiftmass.cli.summary",
    "shiftmass.cli.reproduce",
    "shiftmass.cli.size",
    "shiftmass.cli.aero",
)

EXIT_USAGE = 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="shiftmass",
        description="Attitude control with internal shifting masses in very low Earth orbit.",
    )
    parser.add_argument("--version", action="version", version=f"shiftmass {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "handler", None) is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.handler(args) or 0)
    except KeyboardInterrupt:  # outside a campaign (which handles its own signals): nothing to keep
        print(f"shiftmass {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, MemoryError) as exc:
        from shiftmass.cli.errors import describe

        message = describe(exc)
        if message is None:
            raise
        print(f"shiftmass {args.command}: error: {message}", file=sys.stderr)
        return EXIT_USAGE


def console() -> None:
    """The console script: :func:`main`, then exit. After a stop signal (exit code > 128) the process leaves
    at once once its output is flushed and the multiprocessing finalizers have run: the campaign's files are
    complete and its workers stopped by then, and the interpreter's ordinary teardown (seconds with numba
    and the models loaded) would only delay the exit the user asked for."""
    code = main()
    if code > 128:
        import os

        sys.stdout.flush()
        sys.stderr.flush()
        try:
            from multiprocessing import util

            util._exit_function()  # release the pool's semaphores and pipes (no leak warnings)
        except Exception:  # noqa: BLE001 - leaving anyway
            pass
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    console()
