"""Python controllers: the quaternion-feedback law written in numpy (examples/controllers/qf_python.py)
flies the same trajectory as the compiled kernel over 4 orbits."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.python_controller import PythonController, simulate_python
from shiftmass.simulation.python_function import load_function
from shiftmass.simulation.scenario import ScenarioError, load_scenario, parse_scenario, with_overrides

ROOT = Path(__file__).resolve().parents[1]


def _example():
    spec = importlib.util.spec_from_file_location("qf_python", ROOT / "examples" / "controllers" / "qf_python.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_python_quaternion_feedback_matches_the_compiled_kernel_over_four_orbits():
    scenario = with_overrides(load_scenario(ROOT / "examples" / "quick_sphere.toml"), {"orbit.duration_orbits": 4.0,
                                                                                        "outputs.interval_s": 10.0})
    run = build_sample(scenario, 1)
    compiled = run.simulate()
    python = simulate_python(run.plant, PythonController(_example().step, run.controller.parameters()), run.driver,
                             run.truth, run.navigation, run.initial_state, run.schedule, sensors=run.sensors)
    assert compiled.status == python.status == 0
    scale = np.nanmax(np.abs(compiled.rows), axis=0)
    scale[scale == 0.0] = 1.0
    assert np.abs(compiled.rows).max() > 0.0
    np.testing.assert_allclose(python.rows / scale, compiled.rows / scale, rtol=0, atol=1e-9)
    np.testing.assert_allclose(python.final_state, compiled.final_state, rtol=1e-9, atol=1e-12)


def test_bad_function_names_are_reported():
    with pytest.raises(ValueError, match="module:function"):
        load_function("no_colon")
    with pytest.raises(ValueError, match="cannot import"):
        load_function("shiftmass_no_such_module:step")
    with pytest.raises(ValueError, match="has no function"):
        load_function("shiftmass.kernels.steering:no_such_function")


def test_python_controller_sees_the_sensors_output_like_a_compiled_one():
    """Noisy star tracker and gyro (one orbit): the Python controller is handed the same measurements (the
    sensors run just before it, as in the compiled loop's sensor slot), so the trajectories agree."""
    scenario = with_overrides(load_scenario(ROOT / "examples" / "quick_sphere.toml"),
                              {"sensors.attitude_noise_arcsec": 20.0, "sensors.rate_noise_deg_s": 1e-4,
                               "sensors.rate_bias_deg_h": 1.0})
    run = build_sample(scenario, 2)
    assert run.sensors is not None and type(run.sensors).__name__ != "PerfectSensors"
    compiled = run.simulate()
    python = simulate_python(run.plant, PythonController(_example().step, run.controller.parameters()), run.driver,
                             run.truth, run.navigation, run.initial_state, run.schedule, sensors=run.sensors)
    perfect = simulate_python(run.plant, PythonController(_example().step, run.controller.parameters()), run.driver,
                              run.truth, run.navigation, run.initial_state, run.schedule)
    scale = np.nanmax(np.abs(compiled.rows), axis=0)
    scale[scale == 0.0] = 1.0
    np.testing.assert_allclose(python.rows / scale, compiled.rows / scale, rtol=0, atol=1e-9)
    assert np.abs(perfect.rows / scale - compiled.rows / scale).max() > 1e-6  # the noise mattered


def test_scenario_kind_python_runs_the_function_with_the_design_parameters(monkeypatch):
    """controller.kind = "python", function = "qf_python:step" (examples/controllers on the path): the engine
    hands it the parameters of the default quaternion-feedback design and flies the compiled trajectory."""
    monkeypatch.syspath_prepend(str(ROOT / "examples" / "controllers"))
    base = with_overrides(load_scenario(ROOT / "examples" / "quick_sphere.toml"), {"orbit.duration_orbits": 2.0})
    given = dict(base.given)
    given["controller"] = {"kind": "python", "rate_hz": 1.0, "function": "qf_python:step"}
    python = parse_scenario(given)
    assert python.controller.parameters_from == "quaternion_feedback"
    assert python.to_dict()["controller"]["parameters_from"] == "quaternion_feedback"
    compiled, flown = build_sample(base, 3).simulate(), build_sample(python, 3).simulate()
    assert compiled.status == flown.status == 0
    scale = np.nanmax(np.abs(compiled.rows), axis=0)
    scale[scale == 0.0] = 1.0
    np.testing.assert_allclose(flown.rows / scale, compiled.rows / scale, rtol=0, atol=1e-9)
    given["controller"] = {"kind": "python", "rate_hz": 1.0, "function": "qf_python:no_such_step"}
    with pytest.raises(ScenarioError, match="controller.function"):
        parse_scenario(given)
