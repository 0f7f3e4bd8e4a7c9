"""Test-suite configuration: reference data come from ``../shared/data`` via the data-directory setting."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"

# Tests read reference data through the project's data-directory setting, never from copies.
os.environ.setdefault("SHIFTMASS_DATA_DIR", str(SHARED_DATA))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Folder holding the reference data sets (hwm14/, nrlmsise00/)."""
    path = Path(os.environ["SHIFTMASS_DATA_DIR"])
    if not path.is_dir():
        raise RuntimeError(f"reference data directory {path} not found (set SHIFTMASS_DATA_DIR)")
    return path
