"""Three shifting masses and magnetorquers, no ideal roll actuator, on the paper's sphere (the Shift-Mass
Sat's actuator set on the 3-DOF host): quaternion feedback with roll_actuator = "magnetorquers"."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from shiftmass.kernels.interpolation import cubic_evaluate
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.engine import build_sample, prepare, required_channels
from shiftmass.simulation.scenario import load_scenario, parse_scenario

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "qf_detumble_sphere.toml"
DIPOLE = 0.05  # A·m² per rod


@pytest.fixture(scope="module")
def scenario():
    return _scenario()


@pytest.fixture(scope="module")
def context(scenario):
    return prepare(scenario)


def _scenario():
    given = copy.deepcopy(dict(load_scenario(EXAMPLE).given))
    roll = dict(given["masses"][0], name="roll", axis=[1.0, 0.0, 0.0])
    given["masses"] = [roll] + given["masses"]
    given["controller"].update(roll_actuator="magnetorquers", magnetorquer_dipole_am2=DIPOLE)
    given["environment"]["wind"] = "corotation"
    given["orbit"]["duration_orbits"] = 4.0
    given["integrator"] = {"dt_s": 1.0}
    given["driver"]["rate_hz"] = 1.0
    return parse_scenario(given)


def test_magnetorquer_commands_are_perpendicular_to_the_field_and_within_the_dipole_limit(scenario, context):
    assert required_channels(scenario) == frozenset({"magnetic_field"})
    run = build_sample(scenario, 0, context)
    controller, samples = run.controller, run.navigation
    p, state = controller.parameters(), controller.state()
    nav = np.zeros(9)
    rng = np.random.default_rng(4)
    command = np.zeros(6)
    for k in range(200):
        cubic_evaluate(*samples.as_kernel_tuple(), float(rng.uniform(0.0, 4000.0)), nav)
        q = rng.normal(size=4)
        y = np.concatenate([q / np.linalg.norm(q), rng.normal(scale=3e-3, size=3), np.zeros(6)])
        controller.kernel(0.0, y, nav, p, state, command)
        w, x, yy, z = y[:4]
        r_ib = np.array([[1 - 2 * (yy * yy + z * z), 2 * (x * yy - w * z), 2 * (x * z + w * yy)],
                         [2 * (x * yy + w * z), 1 - 2 * (x * x + z * z), 2 * (yy * z - w * x)],
                         [2 * (x * z - w * yy), 2 * (yy * z + w * x), 1 - 2 * (x * x + yy * yy)]])
        field = r_ib.T @ nav[6:9]  # B in the body
        torque = command[3:]
        assert abs(torque @ field) <= 1e-12 * np.linalg.norm(torque) * np.linalg.norm(field)
        dipole = np.cross(field, torque) / (field @ field)  # the dipole ⟂ B that gives this torque
        assert np.abs(dipole).max() <= DIPOLE * (1.0 + 1e-12)
        assert np.all(command[:3] >= [m.s_min for m in controller.system.masses])
        assert np.all(command[:3] <= [m.s_max for m in controller.system.masses])


def test_sphere_with_three_masses_and_magnetorquers_detumbles(scenario, context):
    """From the example's random attitude and rate (sample 0): within 2° of the orbit frame at the end of 4
    orbits, and the magnetorquers did work (the masses alone have no roll authority)."""
    run = build_sample(scenario, 0, context)
    result = run.simulate()
    assert result.status == 0
    data = result_dataset(run.plant, result)
    euler = np.degrees(np.abs(data.euler.values))
    assert euler[0].max() > 20.0
    assert euler[-10:].max() < 2.0, euler[-10:].max()
    assert np.abs(data.actuator_torque.values).max() > 0.0
