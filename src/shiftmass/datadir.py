"""Where reference data (HWM14 coefficient files, ...) are found.

Order: the ``SHIFTMASS_DATA_DIR`` environment variable, then the per-user cache
(``$XDG_CACHE_HOME/shiftmass`` or ``~/.cache/shiftmass``). Data sets live in sub-folders named
after the model (``hwm14/``). Nothing here downloads anything.
"""

from __future__ import annotations

import os
from pathlib import Path

ENV_VAR = "SHIFTMASS_DATA_DIR"


def user_cache_dir() -> Path:
    """Per-user data directory used when ``SHIFTMASS_DATA_DIR`` is not set."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "shiftmass"


def data_dir() -> Path:
    """The active data directory (may not exist yet)."""
    configured = os.environ.get(ENV_VAR)
    return Path(configured) if configured else user_cache_dir()


def dataset_dir(name: str) -> Path:
    """Folder of one data set, e.g. ``dataset_dir("hwm14")``."""
    return data_dir() / name
