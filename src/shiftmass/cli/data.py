"""``shiftmass data install hwm14 --from DIR``: install reference data files into the data directory.

The files are checked against the known release (size and sha256) before anything is copied; a
missing or mismatching file stops the command with exit code 2 and copies nothing. The destination is
``shiftmass.datadir.dataset_dir("hwm14")`` (``SHIFTMASS_DATA_DIR`` or the per-user cache). Nothing is
downloaded.
"""

from __future__ import annotations

import argparse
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


def _install(args: argparse.Namespace) -> int:
    import os
    import shutil

    from shiftmass.datadir import dataset_dir
    from shiftmass.models.environment.hwm14_files import KNOWN_FILES, missing_files, verify_file

    source: Path = args.source
    if not source.is_dir():
        raise FileNotFoundError(f"source folder {source} does not exist")
    missing = missing_files(source)
    if missing:
        raise FileNotFoundError(
            f"{args.dataset} file(s) missing in {source}: {', '.join(p.name for p in missing)}; nothing copied"
        )
    for known in KNOWN_FILES:
        verify_file(source / known.name, known)  # HWM14ChecksumError (a ValueError) → exit code 2

    target = dataset_dir(args.dataset)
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
