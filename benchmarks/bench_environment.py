"""Environment-track benchmark: a 4-orbit track at 10 s spacing (≈ 2,200 points) of a 300 km 10:30 LTAN SSO
with every model (NRLMSISE-00 density/composition/temperature, co-rotation + HWM14 wind, IGRF-14, Sun,
shadow) plus the cubic-spline coefficients for the integrator. Wall time of the best of 3 runs after a
warm-up (numba compilation, coefficient-file loading), in a child process with the BLAS/OpenMP thread
counts set to 1 (one core; threaded BLAS in HWM14 only adds scatter on a shared machine). Needs the HWM14
coefficient files in the data directory (``SHIFTMASS_DATA_DIR``, or ``shiftmass data install hwm14``).
Target: ≤ 0.5 s.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

SINGLE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


def _measure() -> float:
    """Seconds to build the 4-orbit environment track and its interpolant, best of 3 after a warm-up."""
    from shiftmass.models.environment.orbit import sun_synchronous_orbit
    from shiftmass.models.environment.track import environment_track

    orbit = sun_synchronous_orbit(300e3, 10.5, "2024-06-21T00:00:00")

    def build() -> None:
        environment_track(orbit, 4 * orbit.period, step_s=10.0, activity="moderate", wind="hwm14").interpolant()

    build()
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        build()
        best = min(best, time.perf_counter() - start)
    return best


def track_4orbit() -> tuple[float, str]:
    """Seconds for the 4-orbit track (one core)."""
    result = subprocess.run([sys.executable, __file__], env={**os.environ, **SINGLE_THREAD}, capture_output=True,
                            text=True)
    if result.returncode != 0:
        raise RuntimeError(f"environment.track_4orbit failed:\n{result.stderr}")
    return float(result.stdout.strip()), "s"


BENCHMARKS = {"environment.track_4orbit": track_4orbit}


if __name__ == "__main__":
    print(_measure())
