"""HWM14 benchmark: vectorised quiet + DWM07 evaluation throughput on one core.

The timing runs in a child process with the BLAS/OpenMP thread counts set to 1 (the only threaded
step is the level-wind matrix product), so the number is a single-core figure. Needs the coefficient
files in the data directory (``SHIFTMASS_DATA_DIR``, or ``shiftmass data install hwm14``).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

POINTS = 20_000
SINGLE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


def _measure() -> float:
    """Points/s of one ``hwm14`` call on POINTS random inputs (ap ≥ 0, so DWM07 runs too), best of 3."""
    import numpy as np

    from shiftmass.environment import hwm14

    rng = np.random.default_rng(2014)
    inputs = (
        rng.integers(0, 366, POINTS),
        rng.uniform(0.0, 86400.0, POINTS),
        rng.uniform(0.0, 600.0, POINTS),
        rng.uniform(-90.0, 90.0, POINTS),
        rng.uniform(-180.0, 180.0, POINTS),
        rng.uniform(0.0, 300.0, POINTS),
    )
    hwm14(*inputs)  # warm-up: loads and verifies the coefficient files
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        hwm14(*inputs)
        best = min(best, time.perf_counter() - start)
    return POINTS / best


def hwm14_throughput() -> tuple[float, str]:
    """HWM14 (quiet + DWM07) points per second, vectorised, one core."""
    result = subprocess.run(
        [sys.executable, __file__],
        env={**os.environ, **SINGLE_THREAD},
        capture_output=True,
        text=True,
        check=True,
    )
    return float(result.stdout.strip()), "points/s"


BENCHMARKS = {"environment.hwm14": hwm14_throughput}


if __name__ == "__main__":
    print(_measure())
