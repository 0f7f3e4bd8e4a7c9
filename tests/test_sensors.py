"""Sensors: the controller is handed measurements (star tracker, gyro, magnetometer, mass encoder), which
differ from the truth by the drawn bias plus the drawn noise at every control step; with every error zero
the run is bit-identical to truth feedback; the driver lag is a first-order lag of the reference."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sensor_support import Probe
from shiftmass.kernels.interpolation import cubic_evaluate
from shiftmass.models.control.sensors import PerfectSensors, Sensors
from shiftmass.models.environment.frames import orbit_frame
from shiftmass.simulation.dispersions import NOISE_STREAM, draw_sample
from shiftmass.simulation.engine import build_sample, simulate_sample
from shiftmass.simulation.scenario import parse_scenario

BASE = {
    "scenario": {"name": "sensors"},
    "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
    "masses": [
        {"name": "pitch", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.5, 0.5]},
        {"name": "yaw", "mass_fraction": 0.03, "axis": [0.0, 0.0, 1.0], "travel_over_radius": [-0.5, 0.5]},
    ],
    "orbit": {"altitude_km": 300.0, "duration_s": 300.0},
    "environment": {"wind": "corotation"},
    "aerodynamics": {"model": "fixed_cd"},
    "estimate": {"density": 2e-11},
    "controller": {"kind": "quaternion_feedback", "rate_hz": 1.0},
    "driver": {"rate_hz": 1.0, "max_speed_m_s": 0.01, "max_accel_m_s2": 0.001},
    "integrator": {"dt_s": 1.0},
    "outputs": {"interval_s": 1.0},
    "campaign": {"samples": 4, "seed": 3},
    "dispersions": {"initial_attitude": "uniform_so3", "initial_rate_deg_s": 0.05},
}
NOISY = {"attitude_noise_arcsec": 20.0, "attitude_bias_arcsec": 30.0, "rate_noise_deg_s": 0.003,
         "rate_bias_deg_h": 10.0, "magnetometer_noise_nt": 200.0, "magnetometer_bias_nt": 500.0,
         "travel_resolution_m": 1e-4}


def scenario_with(sensors=None, **sections):
    document = copy.deepcopy(BASE)
    document["sensors"] = sensors or {}
    for name, values in sections.items():
        document.setdefault(name, {}).update(values)
    return parse_scenario(document)


def _rotvec(q_from, q_to):
    """Rotation vector of q_fromᶜ ⊗ q_to (body axes), SciPy, scalar-first inputs."""
    a = Rotation.from_quat(np.roll(q_from, -1))
    b = Rotation.from_quat(np.roll(q_to, -1))
    return (a.inv() * b).as_rotvec()


def test_the_controller_sees_truth_plus_the_drawn_errors_at_every_control_step():
    scenario = scenario_with(NOISY)
    index = 2
    run = build_sample(scenario, index)
    sensors = run.sensors
    assert isinstance(sensors, Sensors) and not sensors.yaw
    updates = run.schedule.n_steps + 1
    probe = Probe(updates, run.initial_state.size)
    result = dataclasses.replace(run, controller=probe).simulate()
    assert result.status == 0
    # the drawn errors, rebuilt from the documented streams: biases from the sample's slots, noise per update
    draw = draw_sample(scenario, index)
    arcsec = math.radians(1.0 / 3600.0)
    sigma_bias = np.repeat([30.0 * arcsec, math.radians(10.0) / 3600.0, 500e-9], 3)
    bias = sigma_bias * np.array(draw.sensor_normals)
    sigma_noise = np.repeat([20.0 * arcsec, math.radians(0.003), 200e-9], 3)
    stream = np.random.SeedSequence(3, spawn_key=(index, NOISE_STREAM))
    noise = np.random.default_rng(stream).standard_normal((updates, 9)) * sigma_noise
    nav = np.zeros(9)
    n_rows = run.schedule.n_steps  # every step records and controls (the last row is the end state)
    assert np.all(np.abs(bias) > 0.0)
    for k in range(n_rows):
        t = float(result.times[k])
        measured = probe.log[k]
        row = result.rows[k]
        cubic_evaluate(*run.navigation.as_kernel_tuple(), t, nav)
        r_io = orbit_frame(nav[:3], nav[3:6])
        r_ob = Rotation.from_euler("ZYX", row[2::-1]).as_matrix()
        q_truth = np.roll(Rotation.from_matrix(r_io @ r_ob).as_quat(), 1)
        error = bias + noise[k]
        np.testing.assert_allclose(_rotvec(q_truth, measured[:4]), error[:3], rtol=0, atol=1e-9 * arcsec + 1e-12)
        np.testing.assert_allclose(measured[4:7] - row[3:6], error[3:6], rtol=0, atol=1e-15)
        travel = row[6:8]
        np.testing.assert_allclose(measured[7:9], 1e-4 * np.round(travel / 1e-4), rtol=0, atol=1e-15)
        np.testing.assert_array_equal(measured[9:11], row[8:10])  # rates of travel as they are
        # magnetometer: the field the controller gets, rotated into its measured body axes, is the reading
        b_body_truth = (r_io @ r_ob).T @ nav[6:9]
        b_read = Rotation.from_quat(np.roll(measured[:4], -1)).inv().apply(measured[11 + 6:11 + 9])
        np.testing.assert_allclose(b_read, b_body_truth + error[6:9], rtol=0, atol=1e-15)
    assert np.ptp(probe.log[:n_rows, 7]) > 0.005  # the mass really moved through many encoder steps


def test_zero_sensor_errors_are_bit_identical_to_truth_feedback():
    for document in (BASE, {**BASE, "masses": BASE["masses"][:1], "controller": {"kind": "pid_yaw", "rate_hz": 1.0}}):
        scenario = parse_scenario(copy.deepcopy(document))
        run = build_sample(scenario, 1)
        assert isinstance(run.sensors, PerfectSensors)
        truth = run.simulate()
        zero = Sensors(np.zeros(9), np.zeros((run.schedule.n_steps + 1, 9)), 0.0, yaw=len(run.initial_state) == 4)
        measured = dataclasses.replace(run, sensors=zero).simulate()
        assert np.array_equal(truth.rows, measured.rows, equal_nan=True)
        assert np.array_equal(truth.final_state, measured.final_state)
        assert np.abs(truth.rows[:, 6]).max() > 0.0  # the masses moved


def test_sensor_errors_change_the_run_and_the_yaw_plant_sees_its_error():
    noisy = simulate_sample(scenario_with(NOISY), 0)
    clean = simulate_sample(scenario_with(), 0)
    assert not np.allclose(noisy.travel.values, clean.travel.values, rtol=0, atol=1e-9)
    document = {**copy.deepcopy(BASE), "masses": BASE["masses"][:1], "controller": {"kind": "pid_yaw", "rate_hz": 1.0},
                "sensors": {"attitude_bias_arcsec": 60.0, "rate_bias_deg_h": 5.0}}
    scenario = parse_scenario(document)
    run = build_sample(scenario, 0)
    probe = Probe(run.schedule.n_steps + 1, 4)
    result = dataclasses.replace(run, controller=probe).simulate()
    draw = draw_sample(scenario, 0)
    bias_yaw = math.radians(60.0 / 3600.0) * draw.sensor_normals[2]
    bias_rate = math.radians(5.0) / 3600.0 * draw.sensor_normals[5]
    n_rows = run.schedule.n_steps
    np.testing.assert_allclose(probe.log[:n_rows, 0] - result.rows[:n_rows, 2], bias_yaw, rtol=0, atol=1e-15)
    np.testing.assert_allclose(probe.log[:n_rows, 1] - result.rows[:n_rows, 5], bias_rate, rtol=0, atol=1e-15)


def test_driver_lag_is_a_first_order_lag_of_the_reference():
    """A step command of the reference: with the lag τ the followed reference is 1 − e^(−t/τ) of the step at
    the driver updates (the discrete first-order hold of the kernel), seen in the driver state."""
    from shiftmass.models.control.mass_driver import MassDriver

    run = build_sample(scenario_with(driver={"rate_hz": 1.0}), 0)
    driver = MassDriver(run.plant.system, 0.5, 1.0, 1.0, 1.0, lag=20.0)
    p, state = driver.parameters(7), driver.state()
    y = np.zeros(11)
    command, u = np.array([0.01, 0.0, 0.0, 0.0, 0.0]), np.zeros(5)
    for k in range(1, 61):
        driver.kernel(1.0, y, command, p, state, u)
        assert state[2] == pytest.approx(0.01 * (1.0 - math.exp(-k / 20.0)), rel=1e-12)
    # the factor 1 − e^(−h/τ) is kept with its h (state[4], state[5]) and taken again when h changes
    assert (state[4], state[5]) == (1.0, 1.0 - math.exp(-1.0 / 20.0))
    before = state[2]
    driver.kernel(2.0, y, command, p, state, u)
    assert (state[4], state[5]) == (2.0, 1.0 - math.exp(-2.0 / 20.0))
    assert state[2] == pytest.approx(before + (1.0 - math.exp(-0.1)) * (0.01 - before), rel=1e-14)
