"""Where reference data (HWM14 coefficient files, ...) are found.

A data set (a sub-folder named after the model, ``hwm14/``) is looked for, in this order, in

1. ``$SHIFTMASS_DATA_DIR/<name>`` (the override, e.g. another release of the files),
2. the per-user cache ``$XDG_CACHE_HOME/shiftmass/<name>`` or ``~/.cache/shiftmass/<name>`` (where
   ``shiftmass data install`` copies files),
3. the copy shipped inside the package (``shiftmass/data/<name>``), so a plain ``pip install`` works.

A source is used only when it holds a file of the data set; a source that holds only some of the files
is an incomplete installation and is reported as such by the data set's loader, never skipped silently.
Nothing here downloads anything.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

ENV_VAR = "SHIFTMASS_DATA_DIR"
PACKAGE_DATA = Path(__file__).resolve().parent / "data"


def user_cache_dir() -> Path:
    """Per-user data directory used when ``SHIFTMASS_DATA_DIR`` is not set."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "shiftmass"


def data_dir() -> Path:
    """The writable data directory (``SHIFTMASS_DATA_DIR`` or the user cache; may not exist yet): where
    ``shiftmass data install`` puts files."""
    configured = os.environ.get(ENV_VAR)
    return Path(configured) if configured else user_cache_dir()


def dataset_dir(name: str) -> Path:
    """Folder of one data set in the writable data directory, e.g. ``dataset_dir("hwm14")``."""
    return data_dir() / name


@dataclass(frozen=True)
class DataSource:
    """One place a data set may come from: ``label`` says which (``SHIFTMASS_DATA_DIR``, ``user cache``,
    ``package``)."""

    label: str
    folder: Path


def candidate_sources(name: str) -> list[DataSource]:
    """The places searched for data set ``name``, highest priority first."""
    sources = []
    configured = os.environ.get(ENV_VAR)
    if configured:
        sources.append(DataSource(ENV_VAR, Path(configured) / name))
    sources.append(DataSource("user cache", user_cache_dir() / name))
    sources.append(DataSource("package", PACKAGE_DATA / name))
    return sources


def resolve_dataset(name: str, file_names: tuple[str, ...]) -> DataSource:
    """The first source holding any of ``file_names`` (the package copy when no other does)."""
    for source in candidate_sources(name):
        if any((source.folder / f).is_file() for f in file_names):
            return source
    return candidate_sources(name)[-1]
