"""Closed-loop engine core: physics of the coupled loop, truth/estimate separation, discrete-time tasks,
divergence flags, interpolation accuracy, and the paper's two controllers doing their job."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from shiftmass.kernels.interpolation import cubic_evaluate
from shiftmass.kernels.multibody import slider_angular_momentum
from shiftmass.models.control.mass_driver import MassDriver
from shiftmass.models.control.pid_yaw import PidYaw, YawModel, design_pid
from shiftmass.models.control.quaternion_feedback import (
    QuaternionFeedback,
    aerodynamic_natural_frequency,
    gains_from_bandwidth,
)
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.track import environment_track, evaluate_environment
from shiftmass.models.mass import MassSystem, ShiftingMass, SphereHost
from shiftmass.simulation.closed_loop import Schedule, result_dataset, simulate
from shiftmass.simulation.plants import SpherePlant, YawPlant, aerodynamic_force_eci
from shiftmass.simulation.tracks import body_quaternion, navigation_track, spline_track

EPOCH = np.datetime64("2024-06-21T00:00:00", "ns")
RADIUS = 0.25
SPEED = 7730.0


@pytest.fixture(scope="module")
def orbit():
    return sun_synchronous_orbit(300e3, 10.5, EPOCH)


@pytest.fixture(scope="module")
def track(orbit):
    return environment_track(orbit, 6.0 * orbit.period + 30.0, 10.0, "moderate", "corotation")


def sphere_setup(n_axes=("pitch", "yaw"), radius=RADIUS):
    host = SphereHost(500.0, radius, 0.1, 0.03 * radius * 1.1 / 0.1)
    axes = {"roll": [1, 0, 0], "pitch": [0, 1, 0], "yaw": [0, 0, 1]}
    masses = [ShiftingMass(0.03 * host.mass, axes[name], s_min=-0.5 * radius, s_max=0.5 * radius, name=name)
              for name in n_axes]
    system = MassSystem(host, masses)
    return host, system, SpherePlant(system, radius)


def qf_controller(host, system, plant, density=2e-11, roll_limit=1e-5):
    drag_scale = 0.5 * density * 2.2 * plant.reference_area
    inertia = system.inertia_about_com(np.zeros(len(system.masses)))
    omega_n = aerodynamic_natural_frequency(drag_scale * SPEED**2, host.d_c, inertia[1, 1])
    kp, kd = gains_from_bandwidth(2.0 * omega_n, 0.7)
    return QuaternionFeedback(system, kp, kd, host.reference_point, drag_scale, roll_limit)


def driver_for(system, radius=RADIUS):
    return MassDriver(system, natural_frequency=0.3, damping=1.0, max_accel=radius / 10, max_speed=radius)


def test_internal_motion_under_control_conserves_momentum(track):
    """No external force, no roll actuator: the controller still moves the masses (its estimate sees drag), so
    the total angular momentum about the system CoM must stay constant while the host rate changes; the
    drift is the RK4 truncation error and falls 16× per halving of dt."""
    host, system, plant = sphere_setup()
    zero_force = spline_track(track.samples.t_s, np.zeros((len(track.samples.t_s), 3)))
    nav = navigation_track(track.samples)
    controller = qf_controller(host, system, plant, density=2e-9, roll_limit=0.0)
    q = np.array([0.9, 0.3, -0.2, 0.25]) / np.linalg.norm([0.9, 0.3, -0.2, 0.25])
    y0 = plant.initial_state(body_quaternion(q, track.samples.r_eci[0], track.samples.v_eci[0]), [0.003, -0.004, 0.002])
    arrays = system.kernel_arrays()
    rva = np.zeros((3, 2, 3))
    h0 = np.zeros(3)
    slider_angular_momentum(y0, *arrays, rva, h0)
    drift = []
    for dt in (0.5, 0.25):
        result = simulate(plant, controller, driver_for(system), zero_force, nav, y0, Schedule(dt, 1500.0, 1.0, 1.0, 10.0))
        assert result.status == 0
        h1 = np.zeros(3)
        slider_angular_momentum(result.final_state, *arrays, rva, h1)
        drift.append(np.linalg.norm(h1 - h0) / np.linalg.norm(h0))
    assert float(np.abs(result_dataset(plant, result).travel).max()) > 0.01  # the masses really moved (> 1 cm)
    assert np.linalg.norm(result.final_state[4:7] - y0[4:7]) > 1e-4  # and the host rate changed
    assert drift[1] < 1e-8
    assert 12.0 < drift[0] / drift[1] < 20.0, drift


def test_controller_sees_estimate_not_truth(track):
    """Doubling the truth drag changes the aerodynamic torque but not the first command (computed from the
    state and navigation only); changing the on-board density estimate changes it."""
    host, system, plant = sphere_setup()
    nav = navigation_track(track.samples)
    schedule = Schedule(1.0, 20.0, 1.0, 1.0, 1.0)
    q = body_quaternion([math.cos(0.1), 0.0, 0.0, math.sin(0.1)], track.samples.r_eci[0], track.samples.v_eci[0])
    y0 = plant.initial_state(q, [0.0, -0.0011, 0.0])
    runs = {}
    for label, scale, density in (("base", 1.0, 2e-11), ("truth x2", 2.0, 2e-11), ("estimate x2", 1.0, 4e-11)):
        truth = plant.truth_track(track.samples, 2.2 * scale)
        controller = qf_controller(host, system, plant, density=density)
        runs[label] = result_dataset(plant, simulate(plant, controller, driver_for(system), truth, nav, y0, schedule))
    base, truth2, estimate2 = runs["base"], runs["truth x2"], runs["estimate x2"]
    np.testing.assert_allclose(truth2.aero_torque[0], 2.0 * base.aero_torque[0], rtol=1e-12)
    np.testing.assert_array_equal(truth2.actuator_torque[1], base.actuator_torque[1])
    assert not np.allclose(estimate2.actuator_torque[1], base.actuator_torque[1], rtol=1e-3)
    assert not np.allclose(truth2.euler[-1], base.euler[-1], rtol=0, atol=1e-12)


def test_controller_runs_at_its_own_rate_with_zero_order_hold(track):
    host, system, plant = sphere_setup()
    nav = navigation_track(track.samples)
    truth = plant.truth_track(track.samples, 2.2)
    q = body_quaternion([math.cos(0.2), 0.1, 0.0, math.sin(0.2)] / np.linalg.norm([math.cos(0.2), 0.1, 0.0, math.sin(0.2)]),
                        track.samples.r_eci[0], track.samples.v_eci[0])
    y0 = plant.initial_state(q, [0.001, -0.002, 0.001])
    result = simulate(plant, qf_controller(host, system, plant), driver_for(system), truth, nav, y0,
                      Schedule(0.5, 60.0, 10.0, 0.5, 0.5))
    assert result.status == 0
    roll = result_dataset(plant, result).actuator_torque.sel(axis="roll").values
    changes = np.flatnonzero(np.diff(roll) != 0.0) + 1  # rows where the held value changed
    times = result.times[changes]
    assert len(times) >= 4
    np.testing.assert_allclose(np.mod(times, 10.0), 0.5, atol=1e-12)  # first recorded 1 step after each update


def test_outputs_are_decimated_and_sized_by_interval(track):
    host, system, plant = sphere_setup()
    schedule = Schedule(1.0, 600.0, 1.0, 1.0, 60.0)
    result = simulate(plant, qf_controller(host, system, plant), driver_for(system), plant.truth_track(track.samples, 2.2),
                      navigation_track(track.samples), plant.initial_state([1.0, 0, 0, 0], np.zeros(3)), schedule)
    assert result.rows.shape == (11, 12 + 2 * 2)
    np.testing.assert_allclose(result.times, np.arange(0.0, 601.0, 60.0))


def test_divergence_is_flagged_with_reason_and_time(track):
    host, system, _ = sphere_setup()
    plant = SpherePlant(system, RADIUS, omega_max=0.01)
    nav = navigation_track(track.samples)
    y0 = plant.initial_state([1.0, 0, 0, 0], [0.0, 0.0, 0.0])
    # a huge truth force spins the body up past omega_max
    strong = spline_track(track.samples.t_s, np.tile([0.0, 0.0, 50.0], (len(track.samples.t_s), 1)))
    tilted = SpherePlant(MassSystem(SphereHost(500.0, RADIUS, 0.1, 0.2), system.masses), RADIUS, omega_max=0.01)
    result = simulate(tilted, qf_controller(host, system, plant), driver_for(system), strong, nav, y0,
                      Schedule(1.0, 600.0, 1.0, 1.0, 10.0))
    data = result_dataset(tilted, result)
    assert result.status == 2 and "envelope" in data.attrs["reason"]
    assert 0.0 < result.failure_time < 600.0
    after = result.times > result.failure_time
    assert np.all(np.isnan(data.euler.values[after])) and np.all(np.isfinite(data.euler.values[~after]))
    # a non-finite environment value makes the state non-finite
    values = np.zeros((len(track.samples.t_s), 3))
    values[5:, 0] = np.nan
    broken = spline_track(track.samples.t_s, values)
    result = simulate(plant, qf_controller(host, system, plant), driver_for(system), broken, nav, y0,
                      Schedule(1.0, 600.0, 1.0, 1.0, 10.0))
    assert result.status == 1 and result_dataset(plant, result).attrs["reason"] == "non-finite state"


def test_truth_force_interpolation_matches_direct_evaluation(orbit, track):
    _, _, plant = sphere_setup()
    truth = plant.truth_track(track.samples, 2.2)
    rng = np.random.default_rng(4)
    t = np.sort(rng.uniform(0.0, 2.0 * orbit.period, 200))
    direct = aerodynamic_force_eci(evaluate_environment(orbit, t, track.activity, "corotation"), plant.reference_area, 2.2)
    out = np.zeros(3)
    worst = 0.0
    for k, time in enumerate(t):
        cubic_evaluate(*truth.as_kernel_tuple(), time, out)
        worst = max(worst, np.linalg.norm(out - direct[k]) / np.linalg.norm(direct[k]))
    assert worst < 1e-3, worst


def test_body_aligned_with_orbit_frame_and_orbital_rate_stays_aligned(track):
    """No torque and the orbital rate about the (principal) pitch axis: the body turns with the orbit frame,
    so the recorded Euler angles stay zero; checks the initial-attitude conversion and the recorder."""
    host, system, plant = sphere_setup()
    nav = navigation_track(track.samples)
    zero = spline_track(track.samples.t_s, np.zeros((len(track.samples.t_s), 3)))
    r0, v0 = track.samples.r_eci[0], track.samples.v_eci[0]
    rate = np.linalg.norm(np.cross(r0, v0)) / np.dot(r0, r0)
    y0 = plant.initial_state(body_quaternion([1.0, 0, 0, 0], r0, v0), [0.0, -rate, 0.0])
    controller = qf_controller(host, system, plant, roll_limit=0.0)
    result = simulate(plant, controller, driver_for(system), zero, nav, y0, Schedule(1.0, 3000.0, 1.0, 1.0, 100.0))
    euler = result_dataset(plant, result).euler.values
    assert np.abs(euler).max() < 2e-3  # rad; the J2 orbit frame is not exactly uniform rotation


def test_quaternion_feedback_detumbles_from_random_attitude(track):
    """Paper 3-DOF case: 25 cm sphere, 2 × 3 % masses, CoM leading by 3 % R, 0.5 deg/s initial rate."""
    host, system, plant = sphere_setup()
    nav = navigation_track(track.samples)
    truth = plant.truth_track(track.samples, 2.2)
    rng = np.random.default_rng(1)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w = rng.normal(size=3)
    w *= math.radians(0.5) / np.linalg.norm(w)
    y0 = plant.initial_state(body_quaternion(q, track.samples.r_eci[0], track.samples.v_eci[0]), w)
    result = simulate(plant, qf_controller(host, system, plant), driver_for(system), truth, nav, y0,
                      Schedule(1.0, 6.0 * 5430.0, 1.0, 1.0, 60.0))
    data = result_dataset(plant, result)
    assert result.status == 0
    final = np.degrees(np.abs(data.euler.values[-10:])).max()
    initial = np.degrees(np.abs(data.euler.values[0])).max()
    assert initial > 20.0 and final < 2.0, (initial, final)


def test_pid_design_meets_bandwidth_and_phase_margin_and_holds_yaw(track):
    radius = 0.1
    host = SphereHost(500.0, radius, 0.1, 0.03 * radius * 1.1 / 0.1)
    mass = ShiftingMass(0.03 * host.mass, [0, 1, 0], s_min=-0.5 * radius, s_max=0.5 * radius, name="y")
    system = MassSystem(host, [mass])
    plant = YawPlant(system, radius)
    drag = 0.5 * 2e-11 * 2.2 * plant.reference_area * SPEED**2
    model = YawModel.from_paper(host.inertia[2, 2], host.mass, mass.mass, 0.0, 0.0, drag, host.d_c)
    crossover = 4.0 * model.natural_frequency
    kp, ki, kd = design_pid(model, crossover, math.radians(30.0))
    loop = control.tf([kd, kp, ki], [1, 0]) * control.tf([model.gain], [model.inertia, 0, model.stiffness])
    _, phase_margin, _, crossover_found = control.margin(loop)
    assert phase_margin == pytest.approx(30.0, abs=1e-6)
    assert crossover_found == pytest.approx(crossover, rel=1e-9)
    assert np.all(np.real(control.poles(control.feedback(loop, 1))) < 0)
    truth = plant.truth_track(track.samples, 2.2 * 1.1)  # truth C_D 10 % off the design value
    result = simulate(plant, PidYaw(kp, ki, kd, 1.0, mass.s_min, mass.s_max), driver_for(system, radius), truth,
                      navigation_track(track.samples), plant.initial_state(0.0, 0.0), Schedule(1.0, 2 * 5430.0, 1.0, 1.0, 60.0))
    data = result_dataset(plant, result)
    assert result.status == 0
    assert np.degrees(np.abs(data.euler.sel(axis="yaw"))).max() < 1.0
    assert 1e-4 < float(np.abs(data.travel).max()) < 0.5 * radius
