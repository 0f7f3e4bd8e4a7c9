"""Reproduction benchmarks: the whole paper in one command, from a fresh process (the CLI as a user runs it,
numba caches warm).

- ``reproduce.quick``: ``shiftmass reproduce --quick`` (every figure on coarse grids). Target ≤ 30 s.
- ``reproduce.full``: ``shiftmass reproduce`` at the paper's sample counts (Figs. 5–6: 100 samples × 4 orbits
  per design point; Fig. 7: 25 samples per altitude). Target ≤ 90 s (≤ 60 s with the throughput work).
- ``reproduce.figures``: the same as ``reproduce.full`` (Figs. 2–9 at the paper's counts in one command),
  under the name the throughput issue uses. Target ≤ 60 s.
Each prints its wall time; the parts run on all cores.
"""

from __future__ import annotations

import functools
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SHIFTMASS = [sys.executable, "-m", "shiftmass.cli.main"]


def _reproduce(*options: str) -> float:
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        subprocess.run([*SHIFTMASS, "reproduce", *options, "--quiet", "--out", str(Path(folder) / "r")], check=True,
                       stdout=subprocess.DEVNULL)
        return time.perf_counter() - start


def quick() -> tuple[float, str]:
    return _reproduce("--quick"), "s"


@functools.lru_cache(maxsize=1)
def full() -> tuple[float, str]:
    """Measured once per benchmark run; ``reproduce.figures`` reports the same command."""
    return _reproduce(), "s"


BENCHMARKS = {"reproduce.quick": quick, "reproduce.full": full, "reproduce.figures": full}
