"""The paper's 3U CubeSat on the engine: box plant (Sentman panels, gravity gradient, magnetorquers),
gain-scheduled magnetic LQR, and the closed loop detumbling and holding the orbit frame with a steady mass
bias (paper, "Practical implementation on a 3U CubeSat", Fig. 9)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shiftmass.kernels.interpolation import cubic_evaluate
from shiftmass.kernels.multibody import slider_angular_momentum, slider_derivative
from shiftmass.kernels.plugins import box_plant
from shiftmass.kernels.plugins.lqr_magnetic import DETUMBLING, ON_STATION
from shiftmass.models.aero.gas import FlowTerms, SurfaceInteraction, flow_terms
from shiftmass.models.control.lqr import LinearAttitudeModel, design_magnetic_lqr
from shiftmass.models.environment.disturbances import gravity_gradient_torque, magnetic_dipole_torque
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.track import environment_track, evaluate_environment, mean_density
from shiftmass.simulation.closed_loop import Schedule, result_dataset, simulate
from shiftmass.simulation.cubesat import (
    COM_OFFSET,
    BoxPlant,
    MAX_DIPOLE,
    control_authority,
    shift_mass_sat,
    shift_mass_sat_driver,
)
from shiftmass.simulation.tracks import body_quaternion, navigation_track, relative_flow_eci, spline_track

EPOCH = np.datetime64("2024-06-21T00:00:00", "ns")
ALTITUDE = 300e3


@pytest.fixture(scope="module")
def orbit():
    return sun_synchronous_orbit(ALTITUDE, 10.5, EPOCH)


@pytest.fixture(scope="module")
def track(orbit):
    return environment_track(orbit, 2.0 * orbit.period + 30.0, 10.0, "moderate", "corotation")


@pytest.fixture(scope="module")
def plant():
    return shift_mass_sat()


@pytest.fixture(scope="module")
def lqr(plant, track):
    r0 = track.samples.r_eci[0]
    return design_magnetic_lqr(plant.system, plant.centre, plant.face_areas, mean_density(ALTITUDE), 2.2,
                               float(np.linalg.norm(r0)), MAX_DIPOLE)


def _random_state(plant, rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    travel = rng.uniform(-0.035, 0.035, plant.n_masses)
    return np.concatenate([q, rng.normal(scale=0.01, size=3), travel, rng.normal(scale=1e-3, size=plant.n_masses)])


def _body(q_ib, vector):
    """R_IBᵀ v with SciPy (scalar-last), independent of the package's rotation kernels."""
    return Rotation.from_quat(np.roll(q_ib, -1)).inv().apply(vector)


def test_factory_reproduces_the_paper_sizing(plant):
    """Three 150 g masses, 70 mm travel, 1.82 mm CoM authority, masses at home leave the CoM unchanged."""
    np.testing.assert_allclose(control_authority(plant.system), 1.82e-3, rtol=1e-3)
    assert [m.mass for m in plant.system.masses] == [0.15] * 3
    assert all(m.s_max - m.s_min == pytest.approx(0.07) for m in plant.system.masses)
    np.testing.assert_allclose(plant.system.first_moment(np.zeros(3)), 0.0, atol=1e-15)
    np.testing.assert_allclose(plant.centre, -np.array(COM_OFFSET))
    assert plant.reference_area == pytest.approx(0.01)


def test_panel_load_matches_panel_body_for_random_attitudes(plant, track):
    """At grid nodes the interpolated channels are the samples: force and torque equal ``PanelBody`` for the
    flow rotated into the body with SciPy and the Sentman terms from ``flow_terms``; the torque about the
    box centre vanishes (the box's torque-wise centre of pressure is its centre, the controller's estimate)."""
    samples = track.samples
    truth = plant.truth_track(samples)
    p = plant.parameters()
    body = plant.body
    v_rel = relative_flow_eci(samples)
    speed = np.linalg.norm(v_rel, axis=1)
    terms = flow_terms(speed, samples.temperature, samples.number_density, SurfaceInteraction(0.9))
    rng = np.random.default_rng(3)
    env = np.zeros(truth.coefficients.shape[1])
    for k in rng.integers(0, len(samples.t_s) - 1, 20):
        cubic_evaluate(*truth.as_kernel_tuple(), float(samples.t_s[k]), env)
        y = _random_state(plant, rng)
        box_plant.aero_load(y, env, p)
        flow = _body(y[:4], v_rel[k] / speed[k])
        force, torque = body.force_torque(flow, 0.5 * samples.density[k] * speed[k] ** 2,
                                          FlowTerms(terms.speed_ratios[k], terms.vr_ratios[k], terms.weights[k]))
        np.testing.assert_allclose(p[13], force, rtol=1e-9, atol=1e-9 * np.linalg.norm(force))
        np.testing.assert_allclose(p[12], torque, rtol=1e-9, atol=1e-9 * np.linalg.norm(torque))
        np.testing.assert_allclose(p[12], np.cross(plant.centre, p[13]), rtol=0, atol=1e-12 * np.linalg.norm(torque))


def test_truth_channels_interpolate_to_the_direct_environment(orbit, plant, track):
    """Between grid nodes the splined channels give the panel force of the directly evaluated environment
    within 1e-3 (the environment grid is 10 s)."""
    truth = plant.truth_track(track.samples)
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0.0, orbit.period, 30))
    direct = plant.truth_values(evaluate_environment(orbit, t, track.activity, "corotation"))
    p = plant.parameters()
    env = np.zeros(truth.coefficients.shape[1])
    assert direct.shape[1] == env.size
    y = np.concatenate([[0.9, 0.1, -0.3, 0.2] / np.linalg.norm([0.9, 0.1, -0.3, 0.2]), np.zeros(9)])
    worst = 0.0
    for k, time_s in enumerate(t):
        cubic_evaluate(*truth.as_kernel_tuple(), time_s, env)
        box_plant.aero_load(y, env, p)
        interpolated = p[13].copy()
        box_plant.aero_load(y, direct[k], p)
        worst = max(worst, np.linalg.norm(interpolated - p[13]) / np.linalg.norm(p[13]))
    assert worst < 1e-3, worst


def test_fixed_drag_coefficient_scales_the_end_on_drag(plant, track):
    """With a fixed C_D the end-on drag (roll axis along the relative flow) is ½ ρ v² A_ref C_D."""
    samples = track.samples
    values = plant.truth_values(samples, drag_coefficient=2.2)
    flow = relative_flow_eci(samples)[0]
    roll = flow / np.linalg.norm(flow)
    pitch = np.cross([0.0, 0.0, 1.0], roll)
    pitch /= np.linalg.norm(pitch)
    r_ib = np.column_stack([roll, pitch, np.cross(roll, pitch)])
    y = np.concatenate([np.roll(Rotation.from_matrix(r_ib).as_quat(), 1), np.zeros(9)])
    p = plant.parameters()
    box_plant.aero_load(y, values[0], p)
    dynamic = 0.5 * samples.density[0] * np.linalg.norm(flow) ** 2
    assert -p[13][0] / (dynamic * plant.reference_area) == pytest.approx(2.2, rel=1e-12)
    np.testing.assert_allclose(p[13][1:], 0.0, atol=1e-12 * abs(p[13][0]))


def test_gravity_gradient_matches_disturbance_model(plant, track):
    """About the system CoM with the inertia at the current travels: equals ``gravity_gradient_torque``."""
    rng = np.random.default_rng(7)
    p = plant.parameters()
    env = plant.truth_values(track.samples)[0].copy()
    for _ in range(20):
        y = _random_state(plant, rng)
        r = rng.normal(size=3)
        env[4:7] = (6.678e6 + rng.uniform(0.0, 2e5)) * r / np.linalg.norm(r)
        expected = gravity_gradient_torque(_body(y[:4], env[4:7]), plant.system.inertia_about_com(y[7:10]))
        np.testing.assert_allclose(box_plant.gravity_gradient(y, env, p), expected, rtol=1e-10,
                                   atol=1e-12 * np.linalg.norm(expected))


def test_magnetorquer_torque_is_dipole_cross_field(plant, track):
    rng = np.random.default_rng(11)
    p = plant.parameters()
    env = plant.truth_values(track.samples)[0]
    b_body = None
    for _ in range(20):
        y = _random_state(plant, rng)
        u = np.concatenate([np.zeros(3), rng.uniform(-MAX_DIPOLE, MAX_DIPOLE, 3)])
        torque = np.array(box_plant.magnetic_torque(y, u, env, p))
        b_body = _body(y[:4], env[7:10])
        np.testing.assert_allclose(torque, magnetic_dipole_torque(u[3:], b_body), rtol=1e-12)
        assert abs(torque @ b_body) < 1e-12 * np.linalg.norm(torque) * np.linalg.norm(b_body)
    assert 1e-5 < np.linalg.norm(b_body) < 6e-5  # T, IGRF at 300 km


def test_derivative_is_eq17_under_the_sum_of_the_loads(plant, track):
    """ẏ equals the slider dynamics (Eq. 17) driven by panel force/torque + gravity gradient + m × B."""
    rng = np.random.default_rng(13)
    p = plant.parameters()
    env = plant.truth_values(track.samples)[5]
    I0, M0, m, axis, home, In = plant.system.kernel_arrays()
    for _ in range(5):
        y = _random_state(plant, rng)
        u = np.concatenate([rng.normal(scale=1e-4, size=3), rng.uniform(-MAX_DIPOLE, MAX_DIPOLE, 3)])
        dy = np.zeros(y.size)
        plant.derivative(0.0, y, u, env, p, dy)
        box_plant.aero_load(y, env, p)
        force, tau = p[13].copy(), p[12].copy()
        tau += np.array(box_plant.gravity_gradient(y, env, p)) + np.array(box_plant.magnetic_torque(y, u, env, p))
        expected = np.zeros(y.size)
        slider_derivative(y, u, tau, force, I0, M0, m, axis, home, In, np.zeros((3, 3, 3)), np.zeros((2, 3, 3)),
                          expected)
        np.testing.assert_allclose(dy, expected, rtol=1e-13, atol=1e-20)


def test_internal_motion_without_external_loads_conserves_momentum(plant, track, lqr):
    """Zero aerodynamics, zero field, no gravity gradient: the controller still moves the masses (its estimate
    sees drag), the total angular momentum stays constant and the RK4 drift falls ~16× per halving of dt."""
    free = BoxPlant(plant.system, plant.size, mu=0.0)
    samples = track.samples
    values = free.truth_values(samples)
    values[:, 3] = 0.0  # dynamic pressure
    values[:, 7:10] = 0.0  # geomagnetic field
    truth = spline_track(samples.t_s, values)
    nav = navigation_track(samples)
    q = np.array([0.9, 0.3, -0.2, 0.25]) / np.linalg.norm([0.9, 0.3, -0.2, 0.25])
    y0 = free.initial_state(body_quaternion(q, samples.r_eci[0], samples.v_eci[0]), [0.004, -0.003, 0.002])
    arrays = plant.system.kernel_arrays()
    rva = np.zeros((3, 3, 3))
    h0 = np.zeros(3)
    slider_angular_momentum(y0, *arrays, rva, h0)
    drift = []
    for dt in (1.0, 0.5):
        result = simulate(free, lqr[0], shift_mass_sat_driver(free.system), truth, nav, y0,
                          Schedule(dt, 1200.0, 1.0, 1.0, 10.0))
        assert result.status == 0
        h1 = np.zeros(3)
        slider_angular_momentum(result.final_state, *arrays, rva, h1)
        drift.append(np.linalg.norm(h1 - h0) / np.linalg.norm(h0))
    data = result_dataset(free, result)
    assert float(np.ptp(data.travel.values, axis=0).max()) > 0.03  # the masses really moved (> 3 cm)
    assert np.linalg.norm(result.final_state[4:7] - y0[4:7]) > 1e-5  # and the host rate changed
    assert drift[1] < 1e-8
    assert 12.0 < drift[0] / drift[1] < 20.0, drift


def _jacobian_of_nonlinear_dynamics(inertia, n, drag, lever, step=1e-7):
    """Central differences of the nonlinear relative attitude dynamics, written independently of the design:
    x = [2 q_v, ω_e] with q_OB from q_v, ω = R_BO ω_O + ω_e, Euler's equation under 3n² ô × I ô and d × F̂."""
    omega_o = np.array([0.0, -n, 0.0])
    inv = np.linalg.inv(inertia)

    def f(x, tau):
        q_v = 0.5 * x[:3]
        q = np.array([math.sqrt(1.0 - q_v @ q_v), *q_v])
        r_bo = Rotation.from_quat(np.roll(q, -1)).inv()
        w_ob = r_bo.apply(omega_o)
        we = x[3:]
        w = w_ob + we
        nadir = r_bo.apply([0.0, 0.0, 1.0])
        force = -drag * r_bo.apply([1.0, 0.0, 0.0])
        torque = 3 * n**2 * np.cross(nadir, inertia @ nadir) + np.cross(lever, force) + tau
        w_dot = inv @ (torque - np.cross(w, inertia @ w))
        return np.concatenate([q[0] * we + np.cross(q_v, we), w_dot + np.cross(we, w_ob)])

    x0, u0 = np.zeros(6), np.zeros(3)
    a = np.column_stack([(f(x0 + step * e, u0) - f(x0 - step * e, u0)) / (2 * step) for e in np.eye(6)])
    b = np.column_stack([(f(x0, u0 + 1e-9 * e) - f(x0, u0 - 1e-9 * e)) / 2e-9 for e in np.eye(3)])
    return a, b


def test_linear_model_is_the_jacobian_and_both_schedules_are_stable(plant, lqr):
    controller, model = lqr
    inertia = plant.system.inertia_about_com(np.zeros(3)) + np.array([[0, 2e-5, -1e-5], [2e-5, 0, 3e-5],
                                                                       [-1e-5, 3e-5, 0]])
    n, drag, lever = 1.16e-3, 1.1e-5, np.array([-0.005, 0.0005, -0.0003])
    linear = LinearAttitudeModel.about_orbit_frame(inertia, n, drag, lever)
    a, b = _jacobian_of_nonlinear_dynamics(inertia, n, drag, lever)
    np.testing.assert_allclose(linear.a, a, rtol=0, atol=1e-6 * np.abs(linear.a).max())
    np.testing.assert_allclose(linear.b, b, rtol=1e-6)
    assert np.max(np.real(np.linalg.eigvals(model.a))) > 0.0  # the open loop is unstable (gravity gradient)
    nominal = model.closed_loop_poles(controller.k_nominal)
    detumble = model.closed_loop_poles(controller.k_detumble)
    assert np.all(np.real(nominal) < 0.0) and np.all(np.real(detumble) < 0.0)
    # detumbling is the less aggressive design: each pole slower (sorted by magnitude), weaker attitude gains
    assert np.all(np.sort(np.abs(detumble)) < np.sort(np.abs(nominal)))
    assert np.all(np.diag(controller.k_detumble[:, :3]) < 0.5 * np.diag(controller.k_nominal[:, :3]))


def _controller_inputs(track, q_ob, rate_error):
    """A state at the first grid node with the given attitude relative to O and rate error (masses at rest)."""
    samples = track.samples
    nav = np.concatenate([samples.r_eci[0], samples.v_eci[0], samples.b_eci[0]])
    q_ib = body_quaternion(q_ob, nav[:3], nav[3:6])
    orbit_rate = _body(q_ib, np.cross(nav[:3], nav[3:6]) / (nav[:3] @ nav[:3]))
    return np.concatenate([q_ib, orbit_rate + rate_error, np.zeros(6)]), nav


def test_gain_schedule_switches_with_hysteresis(track, lqr):
    controller = lqr[0]
    p = controller.parameters()
    state = controller.state()
    assert state[0] == DETUMBLING
    command = np.zeros(6)
    aligned = [1.0, 0.0, 0.0, 0.0]
    tilted = [math.cos(math.radians(10.0)), 0.0, math.sin(math.radians(10.0)), 0.0]  # 20° off
    sequence = [  # (attitude, |rate error| rad/s, expected schedule after the update)
        (aligned, 3e-3, DETUMBLING), (tilted, 5e-4, DETUMBLING), (aligned, 5e-4, ON_STATION),
        (aligned, 3e-3, ON_STATION), (aligned, 6e-3, DETUMBLING), (aligned, 3e-3, DETUMBLING),
        (aligned, 9e-4, ON_STATION)]
    for attitude, rate, expected in sequence:
        y, nav = _controller_inputs(track, attitude, rate * np.array([0.6, 0.0, 0.8]))
        controller.kernel(0.0, y, nav, p, state, command)
        assert state[0] == expected, (attitude, rate)
    # the schedule picks the gains: the same state gives another command in each mode
    y, nav = _controller_inputs(track, tilted, np.array([2e-4, 0.0, -1e-4]))
    commands = []
    for mode in (DETUMBLING, ON_STATION):
        state[0] = mode
        controller.kernel(0.0, y, nav, p, state, command)
        commands.append(command.copy())
    assert not np.allclose(commands[0][3:], commands[1][3:])


def test_allocation_masses_perpendicular_to_the_estimated_force_magnetorquers_the_rest(track, lqr, plant):
    """Unsaturated: the magnetorquers' share of the request along F̂ is its part ⟂ B_B, c = P⊥B (τ∥F̂); the
    masses' torque F̂ × ΔS / M_tot (Eq. 45, ΔS ⟂ F̂: the smallest travels) is the rest's part ⟂ F̂, and the
    magnetorquers' m × B_B all they can deliver of what the masses leave, P⊥B (τ − τ_masses)."""
    controller = lqr[0]
    p = controller.parameters()
    state = controller.state()
    state[0] = ON_STATION
    command = np.zeros(6)
    q_ob = np.array([1.0, 0.002, -0.003, 0.001]) / np.linalg.norm([1.0, 0.002, -0.003, 0.001])
    rate_error = np.array([1e-5, -2e-5, 1.5e-5])
    y, nav = _controller_inputs(track, q_ob, rate_error)
    controller.kernel(0.0, y, nav, p, state, command)
    integral = 2.0 * q_ob[1:] * controller.period  # z after the first on-station update
    tau = (-controller.k_nominal @ np.concatenate([2.0 * q_ob[1:], rate_error]) - controller.k_integral @ integral
           + controller.feedforward)
    flow = _body(y[:4], nav[3:6] / np.linalg.norm(nav[3:6]))
    area = controller.face_areas @ np.abs(flow)
    force = -controller.drag_scale * area * (nav[3:6] @ nav[3:6]) * flow
    moment = sum(m.mass * s * m.axis for m, s in zip(plant.system.masses, command[:3]))
    assert np.all(np.abs(command[:3]) < 0.035)
    assert abs(moment @ force) < 1e-9 * np.linalg.norm(moment) * np.linalg.norm(force)
    masses = np.cross(force, moment) / plant.system.total_mass
    b_body = _body(y[:4], nav[6:9])
    magnetic = np.cross(command[3:], b_body)

    def across(vector, direction):
        return vector - (vector @ direction) / (direction @ direction) * direction

    share = across((tau @ force) / (force @ force) * force, b_body)
    np.testing.assert_allclose(masses, across(tau - share, force), rtol=1e-9, atol=1e-20)
    np.testing.assert_allclose(magnetic, across(tau - masses, b_body), rtol=1e-9, atol=1e-20)
    # better than the masses taking P⊥F̂ τ alone: the total misses less of the request
    old_miss = np.linalg.norm(tau - across(tau, force) - across(tau - across(tau, force), b_body))
    assert np.linalg.norm(tau - masses - magnetic) <= old_miss


def test_closed_loop_detumbles_holds_the_orbit_frame_with_a_mass_bias(orbit, track, plant, lqr):
    """Paper case: 300 km, 0.01 rad/s on all axes, co-rotating atmosphere. The LQR detumbles within a
    third of an orbit, holds the orbit frame within a degree, and the pitch/yaw masses settle where the
    static torque balance puts them: the system CoM back on the flow line through the box centre (the
    torque-wise centre of pressure), s = −M_tot δ_⊥/m for the host CoM offset δ_⊥ off the roll axis."""
    samples = track.samples
    r0, v0 = samples.r_eci[0], samples.v_eci[0]
    q_ib = body_quaternion([1.0, 0.0, 0.0, 0.0], r0, v0)
    rate = np.full(3, 0.01) + _body(q_ib, np.cross(r0, v0) / (r0 @ r0))
    result = simulate(plant, lqr[0], shift_mass_sat_driver(plant.system), plant.truth_track(samples),
                      navigation_track(samples), plant.initial_state(q_ib, rate),
                      Schedule(1.0, 2.0 * orbit.period, 1.0, 1.0, 10.0))
    assert result.status == 0
    data = result_dataset(plant, result)
    t = data.time.values
    euler = np.degrees(np.abs(data.euler.values)).max(axis=1)
    assert euler[t < 600.0].max() > 45.0  # it really tumbled
    settled = t > orbit.period
    assert euler[settled].max() < 1.0, euler[settled].max()
    hold = data.omega.values[settled] - data.omega.values[settled].mean(axis=0)
    assert np.abs(hold).max() < 1e-4  # rad/s: no limit cycle
    bias = data.travel.values[settled].mean(axis=0)
    predicted = -plant.system.total_mass * np.array(COM_OFFSET[1:]) / 0.15  # pitch (j), yaw (k) masses
    np.testing.assert_array_equal(np.sign(bias[1:]), np.sign(predicted))
    np.testing.assert_allclose(bias[1:], predicted, rtol=0.15)
    assert abs(bias[0]) < 1e-3  # the roll mass (along the flow) stays near home


def test_rate_error_uses_the_system_momentum_not_the_host_rate(track, lqr, plant):
    """Two states with the same total angular momentum — masses at rest, or masses moving with the host
    counter-rotating — give the same command: momentum exchanged inside does not feed back."""
    controller = lqr[0]
    p = controller.parameters()
    y_rest, nav = _controller_inputs(track, [1.0, 0.0, 0.0, 0.0], np.array([2e-5, -1e-5, 3e-5]))
    arrays = plant.system.kernel_arrays()
    rva = np.zeros((3, 3, 3))
    momentum = np.zeros(3)
    slider_angular_momentum(y_rest, *arrays, rva, momentum)
    y_moving = y_rest.copy()
    y_moving[10:13] = [1.5e-3, -2e-3, 1e-3]  # m/s
    relative = np.zeros(3)
    y_still = y_moving.copy()
    y_still[4:7] = 0.0
    slider_angular_momentum(y_still, *arrays, rva, relative)  # the masses' own share, ω = 0
    inertia = plant.system.inertia_about_com(np.zeros(3))
    y_moving[4:7] = np.linalg.solve(inertia, _body(y_rest[:4], momentum - relative))
    moved = np.zeros(3)
    slider_angular_momentum(y_moving, *arrays, rva, moved)
    np.testing.assert_allclose(moved, momentum, rtol=1e-12)
    assert np.linalg.norm(y_moving[4:7] - y_rest[4:7]) > 1e-4  # the host rates differ by far more than ω_e
    commands = []
    for y in (y_rest, y_moving):
        command = np.zeros(6)
        state = controller.state()
        state[0] = ON_STATION
        controller.kernel(0.0, y, nav, p, state, command)
        commands.append(command)
    np.testing.assert_allclose(commands[1], commands[0], rtol=1e-9, atol=1e-15)


def test_integral_action_and_feedforward_remove_the_steady_attitude_error(orbit, plant):
    """300 km, 0.01 rad/s on all axes: with integral action and the feed-forward of the estimated bias torque
    (CoM offset d × F̂₀ and products of inertia) the mean attitude error over the third orbit is ≤ 0.02° per
    axis, where the plain state feedback keeps the bias its linear model predicts (−(A − BK)⁻¹ B bias,
    tenths of a degree in pitch and yaw); the detumbling still ends within about an hour (rate error < 1e-3 rad/s and
    within 1° of the orbit frame by 4000 s)."""
    duration = 3.0 * orbit.period
    samples = environment_track(orbit, duration + 30.0, 10.0, "moderate", "corotation").samples
    r0, v0 = samples.r_eci[0], samples.v_eci[0]
    q_ib = body_quaternion([1.0, 0.0, 0.0, 0.0], r0, v0)
    rate = np.full(3, 0.01) + _body(q_ib, np.cross(r0, v0) / (r0 @ r0))
    means = {}
    for integral in (True, False):
        controller, model = design_magnetic_lqr(plant.system, plant.centre, plant.face_areas, mean_density(ALTITUDE),
                                                2.2, float(np.linalg.norm(r0)), MAX_DIPOLE, integral=integral)
        result = simulate(plant, controller, shift_mass_sat_driver(plant.system), plant.truth_track(samples),
                          navigation_track(samples), plant.initial_state(q_ib, rate),
                          Schedule(1.0, duration, 1.0, 1.0, 10.0))
        assert result.status == 0
        data = result_dataset(plant, result)
        t = data.time.values
        euler = np.degrees(data.euler.values)
        means[integral] = euler[t > 2.0 * orbit.period].mean(axis=0)
        if integral:
            late = t > 4000.0
            assert np.abs(euler[late]).max() < 1.0
            orbit_rate = np.cross(samples.r_eci[0], samples.v_eci[0]) / (r0 @ r0)
            assert np.linalg.norm(orbit_rate) * 0.5 < 1e-3  # the rate criterion below is meaningful
            rates = data.omega.values[late]
            assert np.abs(rates - rates.mean(axis=0)).max() < 1e-3
    assert np.all(np.abs(means[True]) <= 0.02), means[True]
    # the plain feedback's bias: the closed-loop static prediction −(A − B K)⁻¹ B bias in pitch and yaw
    predicted = np.degrees(-np.linalg.solve(model.a - model.b @ controller.k_nominal, model.b @ model.bias)[:3])
    assert np.abs(means[False][1:]).min() > 0.1
    np.testing.assert_allclose(means[False][1:], predicted[1:], rtol=0.25)
