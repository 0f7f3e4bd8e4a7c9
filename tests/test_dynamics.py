"""Equations of motion with shifting masses (paper Eqs. 2–20, 35): conservation, a second formulation,
reductions and force checks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics_support import random_inertia, second_formulation, skew_square
from shiftmass.kernels import multibody
from shiftmass.kernels.prescribed import propagate_sinusoidal, sinusoidal_initial_state
from shiftmass.models.mass import MassSystem, RigidHost, ShiftingMass, SphereHost


def three_mass_system():
    """A 0.1 m sphere host (ρ 500 kg/m³, κ 0.1) with three 60 g masses on the body axes, off-centre homes."""
    host = SphereHost(density=500.0, radius=0.1, kappa=0.1, d_mp=0.033)
    axes = np.eye(3)
    homes = [[0.0, 0.02, -0.01], [0.015, 0.0, 0.02], [-0.02, 0.01, 0.0]]
    masses = [ShiftingMass(0.06, axes[k], homes[k], -0.05, 0.05, name=f"m{k}") for k in range(3)]
    return MassSystem(host, masses)


def conservation_run(h, duration, sample_every=1):
    system = three_mass_system()
    I0, M0, m, axis, home, In = system.kernel_arrays()
    amplitude = np.array([0.03, 0.025, 0.02])
    frequency = 2 * np.pi / np.array([60.0, 85.0, 110.0])
    phase = np.array([0.3, 1.1, -0.7])
    q = np.array([0.9, 0.1, -0.3, 0.2])
    q /= np.linalg.norm(q)
    y0 = sinusoidal_initial_state(q, np.array([0.05, -0.04, 0.03]), amplitude, frequency, phase)
    steps = int(round(duration / h))
    _, momentum = propagate_sinusoidal(y0, h, steps, amplitude, frequency, phase, I0, M0, m, axis, home, In,
                                       sample_every)
    return momentum


def test_internal_motion_conserves_momentum_to_1e10_over_2000s():
    momentum = conservation_run(0.02, 2000.0, sample_every=500)
    drift = np.linalg.norm(momentum - momentum[0], axis=1).max() / np.linalg.norm(momentum[0])
    # the masses really exchange momentum with the host: the body-frame split changes by O(1) percent
    assert drift <= 1e-10


def test_momentum_drift_converges_at_fourth_order():
    steps = np.array([0.4, 0.2, 0.1, 0.05])
    drift = []
    for h in steps:
        momentum = conservation_run(h, 400.0)
        drift.append(np.linalg.norm(momentum[-1] - momentum[0]) / np.linalg.norm(momentum[0]))
    slope = np.polyfit(np.log(steps), np.log(drift), 1)[0]
    assert 3.6 < slope < 4.4, (slope, drift)


def test_masses_exchange_momentum_with_host():
    """Guard against a trivial pass: host-only momentum I0 ω is not conserved, the total is."""
    system = three_mass_system()
    I0, M0, m, axis, home, In = system.kernel_arrays()
    amplitude = np.array([0.03, 0.025, 0.02])
    frequency = 2 * np.pi / np.array([60.0, 85.0, 110.0])
    phase = np.zeros(3)
    y0 = sinusoidal_initial_state(np.array([1.0, 0, 0, 0]), np.array([0.05, -0.04, 0.03]), amplitude, frequency, phase)
    y, _ = propagate_sinusoidal(y0, 0.05, 400, amplitude, frequency, phase, I0, M0, m, axis, home, In, 400)
    host_only_change = np.linalg.norm(I0 @ y[4:7] - I0 @ y0[4:7]) / np.linalg.norm(I0 @ y0[4:7])
    assert host_only_change > 1e-3


def random_state(rng, n_masses=3, with_inertia=True):
    I0 = random_inertia(rng, rng.uniform(0.05, 2.0))
    M0 = rng.uniform(2.0, 40.0)
    m = rng.uniform(0.01, 0.2, n_masses) * M0
    In = np.zeros((n_masses, 3, 3))
    if with_inertia:
        for n in range(n_masses):
            In[n] = random_inertia(rng, 1e-3 * rng.uniform(0.1, 1.0))
    r = rng.normal(scale=0.1, size=(n_masses, 3))
    v = rng.normal(scale=0.01, size=(n_masses, 3))
    a = rng.normal(scale=0.001, size=(n_masses, 3))
    wrel = rng.normal(scale=0.5, size=(n_masses, 3)) if with_inertia else np.zeros((n_masses, 3))
    wdrel = rng.normal(scale=0.05, size=(n_masses, 3)) if with_inertia else np.zeros((n_masses, 3))
    omega = rng.normal(scale=0.1, size=3)
    tau = rng.normal(scale=1e-4, size=3)
    force = rng.normal(scale=1e-2, size=3)
    return I0, M0, m, In, r, v, a, wrel, wdrel, omega, tau, force


def pack(I0, M0, m, In, r, v, a, wrel, wdrel, omega, tau, force):
    """Arguments of the kernel from the separate quantities."""
    return (I0, M0, m, In, np.ascontiguousarray(np.stack([r, v, a])), np.ascontiguousarray(np.stack([wrel, wdrel])),
            omega[0], omega[1], omega[2], tau, force)


def kernel_omega_dot(*args):
    return np.array(multibody.angular_acceleration(*pack(*args)))


def test_second_formulation_agrees_at_1000_random_states():
    rng = np.random.default_rng(20261214)
    worst = 0.0
    for _ in range(1000):
        args = random_state(rng)
        ours = kernel_omega_dot(*args)
        theirs = second_formulation(*args)
        worst = max(worst, np.linalg.norm(ours - theirs) / np.linalg.norm(theirs))
    assert worst <= 1e-10, worst


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_masses=st.integers(0, 4), with_inertia=st.booleans())
def test_second_formulation_property(seed, n_masses, with_inertia):
    args = random_state(np.random.default_rng(seed), n_masses, with_inertia)
    ours = kernel_omega_dot(*args)
    theirs = second_formulation(*args)
    assert np.linalg.norm(ours - theirs) <= 1e-10 * np.linalg.norm(theirs) + 1e-300


def test_compiled_kernel_matches_plain_python_path():
    rng = np.random.default_rng(7)
    for _ in range(20):
        args = random_state(rng)
        compiled = kernel_omega_dot(*args)
        plain = np.array(multibody.angular_acceleration.py_func(*pack(*args)))
        np.testing.assert_allclose(compiled, plain, rtol=1e-13, atol=1e-18)


def test_single_point_mass_reduces_to_eq20_with_reduced_mass():
    rng = np.random.default_rng(3)
    for _ in range(100):
        I0, M0, m, In, r, v, a, wrel, wdrel, omega, tau, force = random_state(rng, 1, with_inertia=False)
        omega_dot = kernel_omega_dot(I0, M0, m, In, r, v, a, wrel, wdrel, omega, tau, force)
        mu = m[0] * M0 / (M0 + m[0])  # Eq. (19)
        rn, vn, an = r[0], v[0], a[0]
        r_ddot = (np.cross(omega, np.cross(omega, rn)) + np.cross(omega_dot, rn) + 2 * np.cross(omega, vn) + an)
        lhs = I0 @ omega_dot + np.cross(omega, I0 @ omega) + mu * np.cross(rn, r_ddot)  # Eq. (20)
        rhs = tau + mu / M0 * np.cross(force, rn)
        assert np.linalg.norm(lhs - rhs) <= 1e-12 * (np.linalg.norm(I0 @ omega_dot) + np.linalg.norm(rhs))


def test_planar_yaw_reduces_to_eq35():
    """Eq. (35) with the mass accelerations x'', y'' in the last bracket (the paper prints first derivatives,
    which is dimensionally inconsistent)."""
    rng = np.random.default_rng(11)
    for _ in range(100):
        Ix, Iy, Iz = rng.uniform(0.5, 1.5, 3)
        I0 = np.diag([Ix, Iy, min(Iz, Ix + Iy)])
        M0, mass = rng.uniform(5, 20), rng.uniform(0.05, 0.5)
        x, y, xd, yd, xdd, ydd = rng.normal(scale=[0.1, 0.1, 0.01, 0.01, 1e-3, 1e-3])
        psi_dot = rng.normal(scale=0.05)
        tau_z, Fx, Fy = rng.normal(scale=[1e-4, 1e-2, 1e-2])
        omega_dot = kernel_omega_dot(
            I0, M0, np.array([mass]), np.zeros((1, 3, 3)), np.array([[x, y, 0.0]]), np.array([[xd, yd, 0.0]]),
            np.array([[xdd, ydd, 0.0]]), np.zeros((1, 3)), np.zeros((1, 3)), np.array([0.0, 0.0, psi_dot]),
            np.array([0.0, 0.0, tau_z]), np.array([Fx, Fy, 0.0]))
        mu = mass * M0 / (M0 + mass)
        psi_ddot = (tau_z + mu / M0 * (Fx * y - Fy * x) - mu * (2 * (x * xd + y * yd) * psi_dot + x * ydd - y * xdd)) / (
            I0[2, 2] + mu * (x**2 + y**2))  # Eq. (35)
        assert abs(omega_dot[0]) < 1e-15 and abs(omega_dot[1]) < 1e-15
        assert omega_dot[2] == pytest.approx(psi_ddot, rel=1e-12, abs=1e-18)


def test_frozen_masses_precess_like_axisymmetric_rigid_body():
    """Masses locked on the symmetry axis: torque-free motion follows ω⊥(t) = ω⊥(0) e^{iλt}, λ = (Ia−It)ωa/It,
    with Ia, It the composite inertia about the system CoM."""
    host = SphereHost(density=500.0, radius=0.1, kappa=0.1, d_mp=0.0)
    It_host = host.inertia[0, 0]
    rigid = RigidHost(host.mass, np.diag([It_host, It_host, 1.4 * It_host]))
    masses = [ShiftingMass(0.05, [0, 0, 1], [0, 0, 0.04], name="a"), ShiftingMass(0.08, [0, 0, 1], [0, 0, -0.02], name="b")]
    system = MassSystem(rigid, masses)
    s_frozen = np.array([0.01, -0.015])
    A = system.inertia_about_com(s_frozen)
    It, Ia = A[0, 0], A[2, 2]
    assert np.allclose(A, np.diag([It, It, Ia]), atol=1e-15)
    I0, M0, m, axis, home, In = system.kernel_arrays()
    omega0 = np.array([0.02, -0.01, 0.3])
    y0 = np.concatenate([[1.0, 0, 0, 0], omega0, s_frozen, [0.0, 0.0]])
    h, steps = 0.025, 8000
    y, _ = propagate_sinusoidal(y0, h, steps, np.zeros(2), np.zeros(2), np.zeros(2), I0, M0, m, axis, home, In, steps)
    lam = (Ia - It) / It * omega0[2]
    expected = (omega0[0] + 1j * omega0[1]) * np.exp(1j * lam * h * steps)
    assert y[6] == pytest.approx(omega0[2], rel=1e-13)
    assert abs((y[4] + 1j * y[5]) - expected) < 1e-10 * abs(expected)
    assert np.allclose(y[7:9], s_frozen, atol=1e-15)


def test_force_through_system_com_produces_no_rotation_and_offset_gives_offset_cross_force():
    rng = np.random.default_rng(5)
    for _ in range(200):
        I0, M0, m, In, r, v, a, wrel, wdrel, omega, _, force = random_state(rng)
        free = kernel_omega_dot(I0, M0, m, In, r, v, a, wrel, wdrel, omega, np.zeros(3), np.zeros(3))
        com = (m[:, None] * r).sum(0) / (M0 + m.sum())
        # a force whose line of action passes through the system CoM: torque about B0's origin is r_c × F
        through_com = kernel_omega_dot(I0, M0, m, In, r, v, a, wrel, wdrel, omega, np.cross(com, force), force)
        np.testing.assert_allclose(through_com, free, rtol=1e-12, atol=1e-15 * np.abs(free).max())
        offset = rng.normal(scale=0.05, size=3)
        at_offset = kernel_omega_dot(I0, M0, m, In, r, v, a, wrel, wdrel, omega, np.cross(com + offset, force), force)
        A = I0 + In.sum(0) + sum(mn * skew_square(rn) for mn, rn in zip(m, r)) - (M0 + m.sum()) * skew_square(com)
        np.testing.assert_allclose(A @ (at_offset - free), np.cross(offset, force), rtol=1e-10, atol=1e-18)
