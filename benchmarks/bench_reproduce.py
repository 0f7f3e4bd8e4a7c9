"""Reproduction benchmarks: the whole paper in one command, from a fresh process (the CLI as a user runs it,
numba caches warm).

- ``reproduce.quick``: ``shiftmass reproduce --quick`` (every figure on coarse grids). Target ≤ 30 s.
- ``reproduce.full``: ``shiftmass reproduce`` at the paper's sample counts (Figs. 5–6: 100 samples × 4 orbits
  per design point; Fig. 7: 25 samples per altitude) with the new studies (vehicle size; actuator savings:
  25 samples × 4 orbits × 4 actuator sets × 2 vehicles × 5 altitudes). Target ≤ 90 s (≤ 60 s with the
  throughput work).
- ``reproduce.figures``: ``shiftmass reproduce --parts paper`` (the paper's Figs. 2–9 only, at its counts),
  the name the throughput issue uses. Target ≤ 60 s.
Each prints its wall time; the parts run on all cores.
"""

from __future__ import annotations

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


def full() -> tuple[float, str]:
    return _reproduce(), "s"


def figures() -> tuple[float, str]:
    return _reproduce("--parts", "paper"), "s"


BENCHMARKS = {"reproduce.quick": quick, "reproduce.full": full, "reproduce.figures": figures}
