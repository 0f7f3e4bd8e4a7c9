"""``shiftmass data status`` and ``shiftmass data install hwm14 --from DIR``.

``status`` says, per data set, which copy is in use (``SHIFTMASS_DATA_DIR``, the user cache or the copy
shipped inside the package), where it is, and whether every file matches the known release.

``install`` copies another copy of the files into the data directory (for example to test a release).

The files are checked against the known release (size and sha256) before anything is copied; a
missing or mismatching file stops the command with exit code 2 and copies nothing. The destination is
``shiftmass.datadir.dataset_dir("hwm14")`` (``SHIFTMASS_DATA_DIR`` or the per-user cache). Nothing is
downloaded.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DATASETS = ("hwm14",)


def register(subparsers) -> None:
    parser = subparsers.add_parser("data", help="manage reference data files (HWM14 coefficients)")
    actions = parser.add_subparsers(dest="data_action", metavar="ACTION", required=True)
    install = actions.add_parser("install", help="verify and copy a data set into the data directory")
    install.add_argument("dataset", choices=DATASETS, help="data set to install")
    install.add_argument(
        "--from", dest="source", type=Path, required=True, metavar="DIR", help="folder holding the files"
    )
    install.set_defaults(handler=_install)
    status = actions.add_parser("status", help="show which copy of each data set is used, from where, checksums")
    status.set_defaults(handler=_status)


def _status(args: argparse.Namespace) -> int:
    from shiftmass.datadir import candidate_sources
    from shiftmass.models.environment.hwm14_files import DATASET, KNOWN_FILES, active_source, sha256_of

    active = active_source()
    problems = 0
    print(f"{DATASET}: using the {active.label} copy in {active.folder}")
    for known in KNOWN_FILES:
        path = active.folder / known.name
        if not path.is_file():
            verdict, problems = "MISSING", problems + 1
        elif sha256_of(path) != known.sha256 or path.stat().st_size != known.size:
            verdict, problems = f"MISMATCH (sha256 {sha256_of(path)})", problems + 1
        else:
            verdict = "ok"
        print(f"  {known.name:16s} {known.size:7d} B  sha256 {known.sha256}  {verdict}")
    searched = ", ".join(f"{s.label} ({s.folder})" for s in candidate_sources(DATASET))
    print(f"  searched in order: {searched}")
    if problems:
        print(f"{DATASET}: {problems} file(s) of the copy in {active.folder} are missing or not the known release; "
              "repair it with `shiftmass data install hwm14 --from DIR` or remove it to use the packaged files",
              file=sys.stderr)
        return 2
    return 0


def _install(args: argparse.Namespace) -> int:
    import os
    import shutil

    from shiftmass.cli.paths import check_writable_folder
    from shiftmass.datadir import dataset_dir
    from shiftmass.models.environment.hwm14_files import KNOWN_FILES, missing_files, verify_file

    source: Path = args.source
    if source.exists() and not source.is_dir():
        raise FileNotFoundError(f"--from {source} is a file; give the folder that holds "
                                + ", ".join(f.name for f in KNOWN_FILES))
    if not source.is_dir():
        raise FileNotFoundError(f"source folder {source} does not exist; give the folder that holds "
                                + ", ".join(f.name for f in KNOWN_FILES))
    missing = missing_files(source)
    if missing:
        raise FileNotFoundError(
            f"{args.dataset} file(s) missing in {source}: {', '.join(p.name for p in missing)}; nothing copied"
        )
    for known in KNOWN_FILES:
        verify_file(source / known.name, known)  # HWM14ChecksumError (a ValueError) → exit code 2

    target = dataset_dir(args.dataset)
    check_writable_folder(target, "data folder (SHIFTMASS_DATA_DIR or the user cache)")
    target.mkdir(parents=True, exist_ok=True)
    for known in KNOWN_FILES:
        origin, destination = source / known.name, target / known.name
        if destination.exists() and os.path.samefile(origin, destination):
            continue
        partial = destination.with_name(destination.name + ".partial")
        try:
            shutil.copyfile(origin, partial)
            verify_file(partial, known)
        except BaseException:
            partial.unlink(missing_ok=True)
            raise
        os.replace(partial, destination)
        print(f"installed {destination}")
    print(f"{args.dataset}: {len(KNOWN_FILES)} files verified in {target}")
    return 0
