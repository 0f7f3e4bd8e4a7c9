"""Engine benchmark: compute time of one closed-loop 4-orbit run (3-DOF sphere, 2 shifting masses,
quaternion feedback at 1 Hz, driver at 1 Hz, interpolated environment, dt = 1 s), tracks prepared."""

from __future__ import annotations

import time
from pathlib import Path

from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.scenario import load_scenario, with_overrides

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "quick_sphere.toml"


def closed_loop_4orbit():
    """Best of 5 wall times (s) of the compiled loop alone, after a warm-up run."""
    scenario = with_overrides(load_scenario(EXAMPLE), {"orbit.duration_orbits": 4.0})
    run = build_sample(scenario, 0)
    run.simulate()
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        run.simulate()
        best = min(best, time.perf_counter() - start)
    return best, "s"


BENCHMARKS = {"engine.closed_loop_4orbit": closed_loop_4orbit}
