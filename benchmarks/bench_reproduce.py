"""Reproduction benchmarks: the whole paper in one command, from a fresh process (the CLI as a user runs it,
numba caches warm).

- ``reproduce.quick``: ``shiftmass reproduce --quick`` (every figure on coarse grids). Target ≤ 30 s.
- ``reproduce.full``: ``shiftmass reproduce`` at the paper's sample counts (Figs. 5–6: 100 samples × 4 orbits
  per design point; Fig. 7: 25 samples per altitude) with the new studies (vehicle size; actuator savings:
  25 samples × 4 orbits × 4 actuator sets × 2 vehicles × 5 altitudes). Target ≤ 90 s (≤ 60 s with the
  throughput work).
- ``reproduce.figures``: ``shiftmass reproduce --parts paper`` (the paper's Figs. 2–9 only, at its counts),
  the name the throughput issue uses. Target ≤ 60 s.
Each prints its wall time; the parts run on all cores. Beside it, on stderr, the machine's busy CPU seconds over
the run (all cores, /proc/stat where there is one): the wall time follows that CPU over the core count while
the pool is full, and the CPU drifts less than the wall time with the other tenants' load, so the two together
tell a slower window from slower code.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SHIFTMASS = [sys.executable, "-m", "shiftmass.cli.main"]


def _busy_cpu_seconds() -> float | None:
    """Busy CPU time of the whole machine so far (s; user, nice, system, irq, softirq and steal of every core from
    the first line of /proc/stat), None where there is no /proc/stat."""
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]
    except OSError:
        return None
    user, nice, system, _idle, _iowait, irq, softirq, steal = (int(value) for value in fields[:8])
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _reproduce(*options: str) -> float:
    with tempfile.TemporaryDirectory() as folder:
        busy, start = _busy_cpu_seconds(), time.perf_counter()
        subprocess.run([*SHIFTMASS, "reproduce", *options, "--quiet", "--out", str(Path(folder) / "r")], check=True,
                       stdout=subprocess.DEVNULL)
        wall, after = time.perf_counter() - start, _busy_cpu_seconds()
        if busy is not None and after is not None:
            print(f"# {' '.join(['shiftmass reproduce', *options])}: {wall:.1f} s wall, {after - busy:.1f} s busy CPU of "
                  f"the machine ({os.cpu_count()} cores)", file=sys.stderr, flush=True)
        return wall


def quick() -> tuple[float, str]:
    return _reproduce("--quick"), "s"


def full() -> tuple[float, str]:
    return _reproduce(), "s"


def figures() -> tuple[float, str]:
    return _reproduce("--parts", "paper"), "s"


BENCHMARKS = {"reproduce.quick": quick, "reproduce.full": full, "reproduce.figures": figures}
