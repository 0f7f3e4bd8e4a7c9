"""``shiftmass reproduce [--quick] [--profile paper|realistic] [--out DIR] [--executor serial|processes]``:
run every analysis behind the paper's figures and write ``report.html`` / ``report.md`` with a verdict per
claim (``shiftmass.reports``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DEFAULT_OUT = Path("reproduction")


def register(subparsers) -> None:
    parser = subparsers.add_parser("reproduce", help="reproduce the whole paper and write a claim-by-claim report")
    parser.add_argument("--quick", action="store_true", help="coarse grids and few samples (a smoke test, ~30 s)")
    parser.add_argument("--profile", choices=("paper", "realistic"), default="realistic",
                        help="uncertainty profile of the Monte Carlo studies (default: realistic)")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"output folder (default: {DEFAULT_OUT})")
    parser.add_argument("--executor", choices=("serial", "processes"), default="processes",
                        help="run the parts one after the other or in worker processes (default: processes)")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    parser.add_argument("--parts", default="all", help="comma-separated parts to run (fig2 … fig9, size, savings), "
                        "'paper' for the paper's figures only, or 'all' (default)")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing report in --out")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors and the report path")
    parser.set_defaults(handler=_handle)


def _handle(args: argparse.Namespace) -> int:
    from shiftmass.reports.reproduce import PAPER_PARTS, PARTS, reproduce

    from shiftmass.cli.paths import check_writable_folder

    out: Path = args.out
    check_writable_folder(out, "--out")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers}: need an integer ≥ 1")
    if (out / "report.html").exists() and not args.overwrite:
        raise FileExistsError(f"{out / 'report.html'} exists; pass --overwrite to replace the reproduction in {out}, "
                              "or choose another --out")
    parts = _parts(args.parts, PARTS, PAPER_PARTS)
    workers = 1 if args.executor == "serial" else args.workers
    command = ("shiftmass reproduce" + (" --quick" if args.quick else "") + f" --profile {args.profile}"
               + ("" if parts == PARTS else f" --parts {','.join(parts)}"))
    if args.quiet:
        result = reproduce(out, quick=args.quick, profile=args.profile, workers=workers, parts=parts, command=command)
    else:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(TextColumn("reproduce"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.description}"),
                      TimeElapsedColumn(), transient=False) as bar:
            task = bar.add_task("starting", total=len(parts))

            def progress(done: int, total: int, name: str) -> None:
                bar.update(task, completed=done, total=total, description=f"{name} done")

            result = reproduce(out, quick=args.quick, profile=args.profile, workers=workers, parts=parts,
                               progress=progress, command=command)
    counts = result.verdict_counts()
    failed = [part.name for part in result.parts if part.status != "ok"]
    if not args.quiet:
        print("verdicts: " + ", ".join(f"{n} {v}" for v, n in counts.items() if n)
              + (f"; failed parts: {', '.join(failed)}" if failed else ""), file=sys.stderr)
    print(out / "report.html")
    return 1 if failed else 0


def _parts(text: str, known: tuple[str, ...], paper: tuple[str, ...]) -> tuple[str, ...]:
    """The parts named by ``--parts`` in report order ('all', 'paper' or a comma-separated list)."""
    if text == "all":
        return known
    if text == "paper":
        return paper
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in known]
    if unknown or not names:
        raise ValueError(f"--parts {text!r}: unknown part {unknown[0] if unknown else '(none given)'!r}; choose from "
                         f"{', '.join(known)}, or 'paper' / 'all'")
    return tuple(name for name in known if name in names)
