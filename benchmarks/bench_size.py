"""Sizing benchmarks (issue 14), from a fresh process as a user runs the CLI (numba caches warm).

- ``size.estimate``: ``shiftmass size examples/pid_yaw_sphere.toml --estimate`` at the scenario's altitude (the
  static balance of Eq. 37 over the nominal environment track of its 4 orbits). Target ≤ 1 s.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

SHIFTMASS = [sys.executable, "-m", "shiftmass.cli.main"]
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "pid_yaw_sphere.toml"


def estimate() -> tuple[float, str]:
    start = time.perf_counter()
    subprocess.run([*SHIFTMASS, "size", str(EXAMPLE), "--estimate", "--json"], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start, "s"


BENCHMARKS = {"size.estimate": estimate}
