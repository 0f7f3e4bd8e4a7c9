"""Engine: scenario → sample. Every dispersed quantity reaches the plant (checked against a direct evaluation
of the drawn value), samples are deterministic and independent of the campaign size, failures are flagged."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import xarray as xr

from shiftmass import aero
from shiftmass.kernels.rotations import euler321_from_dcm, quat_to_dcm
from shiftmass.models.environment.track import evaluate_environment
from shiftmass.simulation.dispersions import draw_sample
from shiftmass.simulation.engine import prepare, simulate_sample
from shiftmass.simulation.plants import aerodynamic_force_eci
from shiftmass.simulation.scenario import build_orbit, parse_scenario
from shiftmass.simulation.tracks import body_quaternion
from scenario_support import TWO_MASS_SPHERE, document_with, scenario_from



BASE = document_with(TWO_MASS_SPHERE, scenario={"name": "engine-test"})


def scenario_with(**sections):
    return scenario_from(BASE, **sections)


def expected_aero_torque(scenario, draw, cd):
    """Aerodynamic torque about the host CoM at t = 0 computed directly (no track, no spline, no kernel loop)."""
    orbit = build_orbit(scenario, draw.epoch_offset_s, draw.argument_of_latitude_rad)
    samples = evaluate_environment(orbit, np.array([0.0]), draw.activity, scenario.environment.wind)
    force_eci = aerodynamic_force_eci(samples, math.pi * scenario.host.radius**2, cd)[0]
    r_ib = np.zeros((3, 3))
    quat_to_dcm(body_quaternion(draw.q_OB, samples.r_eci[0], samples.v_eci[0]), r_ib)
    return np.cross(scenario.host.centre, r_ib.T @ force_eci), samples


@pytest.mark.parametrize("dispersion", [
    {"cd": {"distribution": "normal", "mean": 2.2, "std": 0.22}},
    {"epoch_offset_days": {"distribution": "uniform", "low": 0.0, "high": 180.0}},
    {"orbit_phase_deg": {"distribution": "uniform", "low": 0.0, "high": 360.0}},
    {"f107": {"distribution": "uniform", "low": 70.0, "high": 250.0}},
    {"ap": {"distribution": "uniform", "low": 0.0, "high": 80.0}},
    {"initial_attitude": "uniform_so3"},
])
def test_dispersion_reaches_the_plant(dispersion):
    scenario = scenario_with(dispersions=dispersion)
    nominal = scenario_with()
    context = prepare(scenario)
    for index in (1, 2):
        draw = draw_sample(scenario, index)
        data = simulate_sample(scenario, index, context)
        reference = simulate_sample(nominal, index)
        expected, _ = expected_aero_torque(scenario, draw, draw.cd)
        np.testing.assert_allclose(data.aero_torque.values[0], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
        assert not np.allclose(data.aero_torque.values[0], reference.aero_torque.values[0], rtol=1e-6, atol=0)
        assert not np.allclose(data.euler.values[-1], reference.euler.values[-1], rtol=0, atol=1e-9)


def test_accommodation_dispersion_changes_the_sentman_drag():
    scenario = scenario_with(aerodynamics={"model": "sentman"},
                             dispersions={"accommodation": {"distribution": "uniform", "low": 0.8, "high": 1.0}})
    torques, coefficients = [], []
    for index in (0, 3):
        draw = draw_sample(scenario, index)
        data = simulate_sample(scenario, index)
        _, samples = expected_aero_torque(scenario, draw, 1.0)
        speed = np.linalg.norm(samples.v_eci - samples.air_velocity_eci, axis=1)
        cd = aero.sphere_cd(speed, samples.temperature, samples.number_density, draw.accommodation)[0]
        expected, _ = expected_aero_torque(scenario, draw, cd)
        np.testing.assert_allclose(data.aero_torque.values[0], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
        torques.append(np.linalg.norm(data.aero_torque.values[0]))
        coefficients.append(cd)
        assert data.attrs["draw_accommodation"] == draw.accommodation
    assert torques[0] / torques[1] == pytest.approx(coefficients[0] / coefficients[1], rel=1e-9)
    assert abs(coefficients[0] - coefficients[1]) > 1e-3


def test_initial_rate_dispersion_reaches_the_plant():
    scenario = scenario_with(dispersions={"initial_rate_deg_s": {"distribution": "uniform", "low": 0.0, "high": 0.5},
                                          "initial_attitude": "uniform_so3"})
    draw = draw_sample(scenario, 5)
    data = simulate_sample(scenario, 5)
    _, samples = expected_aero_torque(scenario, draw, 2.2)
    r0, v0 = samples.r_eci[0], samples.v_eci[0]
    r_ib = np.zeros((3, 3))
    quat_to_dcm(body_quaternion(draw.q_OB, r0, v0), r_ib)
    expected = np.asarray(draw.initial_rate_rad_s) + r_ib.T @ (np.cross(r0, v0) / (r0 @ r0))
    np.testing.assert_allclose(data.omega.values[0], expected, rtol=1e-12)
    r_ob = np.zeros((3, 3))
    quat_to_dcm(np.asarray(draw.q_OB), r_ob)
    angles = np.zeros(3)
    euler321_from_dcm(r_ob, angles)
    np.testing.assert_allclose(data.euler.values[0], angles, atol=1e-7)  # nav spline at a knot


def test_samples_are_deterministic_and_independent_of_campaign_size():
    scenario = scenario_with(dispersions={"cd": {"distribution": "normal", "mean": 2.2, "std": 0.22},
                                          "initial_attitude": "uniform_so3"})
    bigger = scenario_with(campaign={"samples": 500},
                           dispersions={"cd": {"distribution": "normal", "mean": 2.2, "std": 0.22},
                                        "initial_attitude": "uniform_so3"})
    first = simulate_sample(scenario, 3)
    xr.testing.assert_identical(first, simulate_sample(scenario, 3, prepare(scenario)))
    xr.testing.assert_identical(first, simulate_sample(bigger, 3))
    assert not first.equals(simulate_sample(scenario, 4))


def test_output_layout_and_attributes():
    data = simulate_sample(scenario_with(), 0)
    assert data.sizes == {"time": 11, "axis": 3, "mass": 2}
    assert list(data.mass.values) == ["pitch", "yaw"]
    assert data.attrs["status"] == 0 and data.attrs["reason"] == "" and math.isnan(data.attrs["failure_time"])
    for name, units in (("euler", "rad"), ("omega", "rad s-1"), ("travel", "m"), ("aero_torque", "N m")):
        assert data[name].attrs["units"] == units


def test_sample_leaving_the_envelope_is_flagged():
    scenario = scenario_with(dispersions={"initial_rate_deg_s": 80.0})  # above the 1 rad/s envelope
    data = simulate_sample(scenario, 0)
    assert data.attrs["status"] == 2 and "envelope" in data.attrs["reason"]
    assert data.attrs["failure_time"] == 1.0
    assert np.isnan(data.euler.values[1:]).all()


def test_pid_yaw_scenario_runs_the_one_dof_plant():
    scenario = parse_scenario({
        **copy.deepcopy(BASE),
        "masses": [{"name": "y", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.5, 0.5]}],
        "controller": {"kind": "pid_yaw", "rate_hz": 1.0},
        "dispersions": {"cd": {"distribution": "normal", "mean": 2.2, "std": 0.22}},
    })
    data = simulate_sample(scenario, 0)
    assert data.attrs["status"] == 0
    assert np.all(data.euler.sel(axis=["roll", "pitch"]).values == 0.0)
    assert np.degrees(np.abs(data.euler.sel(axis="yaw")).max()) < 1.0


def test_cubesat_scenario_runs_the_box_plant_with_lqr_and_magnetorquers():
    """The shipped CubeSat example on the same engine core: detumbles from ~1 deg/s, masses hold a bias."""
    from pathlib import Path

    from shiftmass.simulation.scenario import load_scenario, with_overrides

    example = Path(__file__).resolve().parents[1] / "examples" / "lqr_cubesat.toml"
    scenario = with_overrides(load_scenario(example), {"environment.wind": "corotation", "orbit.duration_orbits": 2.0})
    data = simulate_sample(scenario, 0)
    assert data.attrs["status"] == 0
    error = np.degrees(np.abs(data.euler.values)).max(axis=1)
    assert error[0] > 10.0 and error[-20:].max() < 2.0
    assert np.abs(data.actuator_torque.values).max() > 0.0  # magnetorquers worked during detumbling
    bias = data.travel.values[-20:].mean(axis=0)
    assert np.abs(bias[1:]).min() > 1e-3  # pitch and yaw masses offset the CoM that sits off the roll axis
