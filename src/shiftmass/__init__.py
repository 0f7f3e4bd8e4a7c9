"""shiftmass: attitude control with internal shifting masses in very low Earth orbit.

Layers (imports point one way only): ``kernels`` (numba physics) -> ``models`` (typed objects)
-> ``simulation`` -> ``analyses`` -> ``cli``. See docs/architecture.md.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"


_digest: list[str] = []


def source_digest() -> str:
    """First 16 hex digits of the SHA-256 of the version and every source file of the package (once per process)."""
    if not _digest:
        digest = hashlib.sha256(__version__.encode())
        for path in sorted(Path(__file__).parent.rglob("*.py")):
            digest.update(path.read_bytes())
        _digest.append(digest.hexdigest()[:16])
    return _digest[0]


def _configure_numba_cache() -> None:
    """Point numba's on-disk cache at a folder keyed by a hash of this package's sources.

    numba invalidates a cached function only when *its own* file changes, not when a kernel it calls
    (and inlines) changes, so a stale cache could silently run old physics. Keying the folder by the
    source hash makes every change of the package recompile once. ``NUMBA_CACHE_DIR`` set by the user
    wins.
    """
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    from shiftmass.datadir import user_cache_dir

    folder = str(user_cache_dir() / "numba" / source_digest())
    os.environ["NUMBA_CACHE_DIR"] = folder
    if "numba" in sys.modules:  # imported before us: its config is already loaded
        sys.modules["numba"].config.CACHE_DIR = folder


_configure_numba_cache()
