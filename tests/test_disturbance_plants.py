"""Disturbance torques in the plants (gravity gradient, residual dipole, solar pressure with eclipse): the
one kernel copy against the closed forms at random states, the pitch libration it drives against the linear
closed form, and the 1-DOF masses holding a constant disturbance with the bias Eq. (35) predicts."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from shiftmass.kernels.plugins import sphere_plant, yaw_plant
from shiftmass.models.environment.constants import MU_EARTH, R_EARTH
from shiftmass.models.environment.disturbances import SOLAR_PRESSURE_1AU
from shiftmass.models.mass import MassSystem, RigidHost, ShiftingMass
from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.plants import Disturbances, SpherePlant, YawPlant
from shiftmass.simulation.scenario import parse_scenario
from shiftmass.simulation.tracks import spline_track

GG = Disturbances(gravity_gradient=True)
ASYMMETRIC = np.array([[0.031, 0.0012, -0.0021], [0.0012, 0.047, 0.0009], [-0.0021, 0.0009, 0.022]])


def _system(inertia=ASYMMETRIC, home=(0.01, -0.02, 0.015), axis=(0.0, 1.0, 0.0)):
    host = RigidHost(2.0, inertia, np.array([-0.003, 0.0, 0.0]))
    return MassSystem(host, (ShiftingMass(0.06, np.array(axis), np.array(home), -0.05, 0.05, name="y"),))


def _body(q_ib, vector):
    """R_IBᵀ v with SciPy (scalar-last), independent of the package's rotation kernels."""
    return Rotation.from_quat(np.roll(q_ib, -1)).inv().apply(vector)


def _env(r, b=(0.0, 0.0, 0.0), p=(0.0, 0.0, 0.0), margin=1.0):
    return np.concatenate([np.zeros(3), r, b, p, [margin]])


def test_gravity_gradient_on_an_asymmetric_host_matches_the_closed_form_at_random_states():
    """3μ/r⁵ r × (I_c r), I_c about the system CoM at the current travel (MassSystem, numpy), r in body axes
    rotated with SciPy; the sphere plant's disturbance kernel and the derivative's ω̇ change both agree."""
    system = _system()
    plant = SpherePlant(system, 0.1, disturbances=GG)
    p = plant.parameters()
    rng = np.random.default_rng(17)
    for _ in range(25):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        s = rng.uniform(-0.05, 0.05)
        y = np.concatenate([q, rng.normal(scale=1e-3, size=3), [s, 0.0]])
        direction = rng.normal(size=3)
        r = (R_EARTH + rng.uniform(200e3, 600e3)) * direction / np.linalg.norm(direction)
        r_b = _body(q, r)
        inertia = system.inertia_about_com(np.array([s]))
        expected = 3.0 * MU_EARTH / np.linalg.norm(r_b) ** 5 * np.cross(r_b, inertia @ r_b)
        torque = np.array(sphere_plant.disturbance_load(y, _env(r), p, 7)[:3])
        np.testing.assert_allclose(torque, expected, rtol=1e-10, atol=1e-12 * np.linalg.norm(expected))
        assert np.linalg.norm(expected) > 1e-9  # products of inertia: a real torque at a random attitude
        # switched off: the plant without the disturbance sees none of it
        off = SpherePlant(system, 0.1).parameters()
        assert sphere_plant.disturbance_load(y, _env(r), off, 7)[:3] == (0.0, 0.0, 0.0)


def test_residual_dipole_and_solar_pressure_with_eclipse():
    system = _system()
    dipole = np.array([2e-3, -1e-3, 5e-4])
    plant = SpherePlant(system, 0.1, disturbances=Disturbances(residual_dipole=tuple(dipole), solar_pressure=True))
    p = plant.parameters()
    rng = np.random.default_rng(3)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    y = np.concatenate([q, np.zeros(3), [0.01, 0.0]])
    b = np.array([2e-5, -1.5e-5, 3e-5])
    pressure = SOLAR_PRESSURE_1AU * 1.3 * np.array([0.6, 0.8, 0.0])
    lit = np.array(sphere_plant.disturbance_load(y, _env(np.array([7e6, 0, 0]), b, pressure, 10.0), p, 7))
    np.testing.assert_allclose(lit[:3], np.cross(dipole, _body(q, b)), rtol=1e-12)  # μ = 0: dipole only
    np.testing.assert_allclose(lit[3:], -math.pi * 0.1**2 * _body(q, pressure), rtol=1e-12)
    dark = np.array(sphere_plant.disturbance_load(y, _env(np.array([7e6, 0, 0]), b, pressure, -10.0), p, 7))
    np.testing.assert_allclose(dark[3:], 0.0)
    # the solar force acts through the sphere centre: the derivative's torque gets centre × F
    env = _env(np.array([7e6, 0, 0]), np.zeros(3), pressure, 10.0)
    with_srp, without = np.zeros(9), np.zeros(9)
    plant.derivative(0.0, y, np.zeros(4), env, p, with_srp)
    plant.derivative(0.0, y, np.zeros(4), _env(np.array([7e6, 0, 0])), p, without)
    assert not np.allclose(with_srp[4:7], without[4:7])


def test_the_yaw_plant_takes_the_yaw_component_of_the_same_torques():
    """The 1-DOF plant: τ_z of gravity gradient (vanishing for r along the nadir yaw axis) and dipole, the body
    turned by ψ about k from the orbit frame."""
    system = _system(inertia=np.diag([0.031, 0.047, 0.022]), home=(0.004, 0.0, 0.0))
    dipole = np.array([2e-3, -1e-3, 5e-4])
    plant = YawPlant(system, 0.1, disturbances=Disturbances(True, tuple(dipole)))
    p = plant.parameters()
    rng = np.random.default_rng(5)
    for _ in range(10):
        psi, s = rng.uniform(-math.pi, math.pi), rng.uniform(-0.05, 0.05)
        y = np.array([psi, 0.0, s, 0.0])
        r = rng.normal(size=3) * 7e6
        b = rng.normal(size=3) * 3e-5
        rz = Rotation.from_euler("z", psi).inv()
        r_b, b_b = rz.apply(r), rz.apply(b)
        inertia = system.inertia_about_com(np.array([s]))
        expected = 3.0 * MU_EARTH / np.linalg.norm(r_b) ** 5 * np.cross(r_b, inertia @ r_b)[2] + np.cross(dipole, b_b)[2]
        assert yaw_plant.disturbance_load(y, _env(r, b), p)[0] == pytest.approx(expected, rel=1e-10)
        nadir = np.array([0.0, 0.0, np.linalg.norm(r)])
        assert abs(yaw_plant.disturbance_load(y, _env(nadir), YawPlant(system, 0.1, disturbances=GG).parameters())[0]) < 1e-25


def test_gravity_gradient_pitch_libration_follows_the_closed_form():
    """Masses off (at home on the CoM, at rest), no aerodynamics, circular Kepler orbit, body aligned with
    the orbit frame and co-rotating: with I_xz ≠ 0 the gravity gradient pitches the body. Planar pitch
    motion, I_yy θ̈ = 3n²[I_xz cos 2θ − (I_xx − I_zz) sin θ cos θ], so to first order
    θ(t) = θ_eq (1 − cos √k t), θ_eq = I_xz/(I_xx − I_zz), k = 3n² (I_xx − I_zz)/I_yy."""
    ixx, iyy, izz, ixz = 0.05, 0.06, 0.02, 3e-5
    inertia = np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])
    system = _system(inertia=inertia, home=(0.0, 0.0, 0.0))
    plant = SpherePlant(system, 0.1, disturbances=GG)
    p = plant.parameters()
    radius = R_EARTH + 300e3
    n = math.sqrt(MU_EARTH / radius**3)

    def state(t):
        r = radius * np.array([math.cos(n * t), math.sin(n * t), 0.0])
        v = radius * n * np.array([-math.sin(n * t), math.cos(n * t), 0.0])
        i = v / np.linalg.norm(v)
        j = -np.cross(r, v) / np.linalg.norm(np.cross(r, v))
        return r, np.column_stack([i, j, np.cross(i, j)])  # R_IO

    def rhs(t, y):
        dy = np.zeros(9)
        plant.derivative(t, y, np.zeros(4), _env(state(t)[0]), p, dy)
        return dy

    _, r_io = state(0.0)
    q0 = np.roll(Rotation.from_matrix(r_io).as_quat(), 1)
    omega0 = r_io.T @ np.array([0.0, 0.0, n])  # the orbit frame's rate, body axes
    y0 = np.concatenate([q0, omega0, [0.0, 0.0]])
    times = np.linspace(0.0, 0.4 * 2 * math.pi / n, 9)[1:]
    solution = solve_ivp(rhs, (0.0, times[-1]), y0, t_eval=times, rtol=1e-11, atol=1e-14, method="DOP853")
    k = 3.0 * n**2 * (ixx - izz) / iyy
    theta_eq = ixz / (ixx - izz)
    for t, y in zip(solution.t, solution.y.T):
        q = y[:4] / np.linalg.norm(y[:4])
        r_ob = state(t)[1].T @ Rotation.from_quat(np.roll(q, -1)).as_matrix()
        pitch = math.asin(r_ob[0, 2])  # R_OB = R_y(θ): element (0, 2) = sin θ
        expected = theta_eq * (1.0 - math.cos(math.sqrt(k) * t))
        assert pitch == pytest.approx(expected, rel=1e-2, abs=1e-4 * theta_eq)


HOLD = {
    "scenario": {"name": "hold"},
    "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
    "masses": [{"name": "y", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.9, 0.9]}],
    "orbit": {"altitude_km": 300.0, "duration_orbits": 2.0},
    "aerodynamics": {"model": "fixed_cd"},
    "controller": {"kind": "pid_yaw", "rate_hz": 1.0},
    "driver": {"rate_hz": 1.0},
    "environment": {"wind": "corotation"},
    "integrator": {"dt_s": 1.0},
    "disturbances": {"residual_dipole_am2": [1e-3, 0.0, 0.0]},
}


def test_the_mass_holds_a_constant_disturbance_with_the_eq35_bias():
    """1-DOF plant, PID with integral action, drag F along −i and a field B along j constant in the orbit
    frame: the dipole torque τ = m_x B_y is held at ψ = 0 by the mass at s = −τ / (F_x μ/M) (Eq. 35)."""
    scenario = parse_scenario(HOLD)
    run = build_sample(scenario, 0)
    plant = run.plant
    assert isinstance(plant, YawPlant) and plant.disturbances.residual_dipole == (1e-3, 0.0, 0.0)
    n_grid = 400
    t = np.arange(n_grid) * 100.0
    drag = 0.5 * 2e-11 * 7700.0**2 * 2.2 * plant.reference_area
    values = np.zeros((n_grid, 13))
    values[:, 0] = -drag
    values[:, 5] = -7e6  # r along −k (zenith opposite to nadir)
    values[:, 7] = 3e-5  # B along j
    values[:, 12] = 1.0
    result = dataclasses.replace(run, truth=spline_track(t, values)).simulate()
    assert result.status == 0
    mass = plant.system.masses[0]
    host_mass = plant.system.host.mass
    reduced = mass.mass * host_mass / (host_mass + mass.mass)  # Eq. (19)
    torque = 1e-3 * 3e-5
    expected = -torque / (-drag * reduced / host_mass) - mass.home[1]
    travel = result.final_state[2]
    assert abs(expected) > 0.1 * mass.s_max  # a real bias, well inside the travel
    assert travel == pytest.approx(expected, rel=1e-2)
    assert abs(result.final_state[0]) < 1e-3
    # off: the same run without the dipole keeps the mass at home
    quiet = build_sample(parse_scenario({**HOLD, "disturbances": {}}), 0)
    rest = dataclasses.replace(quiet, truth=spline_track(t, values[:, :3])).simulate()
    assert abs(rest.final_state[2]) < 1e-3 * abs(expected)


@pytest.mark.parametrize("switches", [{"gravity_gradient": True}, {"solar_pressure": True},
                                      {"gravity_gradient": True, "solar_pressure": True}])
def test_gravity_gradient_or_solar_pressure_without_a_residual_dipole_fly(switches):
    """No residual dipole and no magnetic actuator: the track does not evaluate the IGRF field (its channel is
    NaN) and the dipole torque is exactly zero, so the run flies (it once ended at t = 1 s with a non-finite
    state)."""
    from shiftmass.simulation.engine import required_channels

    document = {**HOLD, "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
                "masses": [{"name": "pitch", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0],
                            "travel_over_radius": [-0.5, 0.5]},
                           {"name": "yaw", "mass_fraction": 0.03, "axis": [0.0, 0.0, 1.0],
                            "travel_over_radius": [-0.5, 0.5]}],
                "controller": {"kind": "quaternion_feedback", "rate_hz": 1.0}, "orbit": {"altitude_km": 300.0,
                                                                                       "duration_orbits": 0.25},
                "disturbances": switches}
    scenario = parse_scenario(document)
    assert "magnetic_field" not in required_channels(scenario)
    run = build_sample(scenario, 0)
    assert np.isnan(run.truth_samples.b_eci).all()
    result = run.simulate()
    assert result.status == 0, result.reason
    assert np.isfinite(result.rows).all()
    # the kernel: a NaN field (not evaluated) gives exactly the load of a zero field
    p = run.plant.parameters()
    y = run.initial_state
    env = _env(6.7e6 * np.array([0.6, 0.0, 0.8]))
    env[sphere_plant.FIELD:sphere_plant.FIELD + 3] = 0.0
    blank = env.copy()
    blank[sphere_plant.FIELD:sphere_plant.FIELD + 3] = np.nan
    load = sphere_plant.disturbance_load(y, blank, p, 7)
    assert np.isfinite(load).all() and load == sphere_plant.disturbance_load(y, env, p, 7)
    assert any(load[:3]) == bool(switches.get("gravity_gradient"))
