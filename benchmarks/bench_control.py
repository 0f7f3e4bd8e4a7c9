"""Controller benchmarks: a 4-orbit closed loop with the quaternion feedback written in Python
(examples/controllers/qf_python.py) called at 1 Hz (10 cm sphere, 2 shifting masses, dt = 1 s), tracks
prepared; best of 3 wall times after a warm-up run."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path

from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.python_controller import PythonController, simulate_python
from shiftmass.simulation.scenario import load_scenario, with_overrides

ROOT = Path(__file__).resolve().parents[1]


def python_controller_4orbit():
    spec = importlib.util.spec_from_file_location("qf_python", ROOT / "examples" / "controllers" / "qf_python.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    scenario = with_overrides(load_scenario(ROOT / "examples" / "quick_sphere.toml"), {"orbit.duration_orbits": 4.0})
    run = build_sample(scenario, 0)
    controller = PythonController(module.step, run.controller.parameters())

    def once():
        return simulate_python(run.plant, controller, run.driver, run.truth, run.navigation, run.initial_state,
                               run.schedule, sensors=run.sensors)

    once()
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        once()
        best = min(best, time.perf_counter() - start)
    return best, "s"


BENCHMARKS = {"control.python_controller_4orbit": python_controller_4orbit}
