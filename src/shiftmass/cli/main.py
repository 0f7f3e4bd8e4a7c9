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
    """The console script: :func:`main`, then :func:`leave` with its exit code."""
    leave(main())


def leave(code: int) -> None:
    """Exit with ``code`` doing what the interpreter's shutdown does that keeps anything — join the threads
    that are not daemons and run their exit hooks (``concurrent.futures`` shuts its pools down there), run the
    ``atexit`` callbacks (multiprocessing's finalizers stop the workers and release their semaphores,
    ``weakref.finalize`` removes temporary folders, logging flushes), flush stdout and stderr — and then
    leave at once, without the teardown of every module and object that follows (0.03–0.45 s once numba
    and LLVM are loaded, measured on a 1-sample run; it writes nothing: every file of ours is written by a
    ``with`` block or ``Path.write_*`` and closed before this point). After a stop signal (code > 128) only
    multiprocessing's finalizers run: the campaign's files are complete and its workers stopped by then, and
    nothing is left to wait for."""
    import atexit
    import os
    import threading

    try:
        if code > 128:  # stopped: the workers are told to stop, nothing left to wait for
            from multiprocessing import util

            util._exit_function()  # release the pool's semaphores and pipes (no leak warnings)
        else:
            shutdown = getattr(threading, "_shutdown", None)  # what Py_Finalize calls first (CPython 3.8+)
            if shutdown is not None:
                shutdown()
            atexit._run_exitfuncs()
    except Exception:  # noqa: BLE001 - leaving anyway, with the code the command returned
        pass
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):  # a closed or broken pipe: nothing more can be said there
                pass
        os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    console()
