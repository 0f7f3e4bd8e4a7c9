"""Quaternion / DCM / Euler 3-2-1 conventions of docs/conventions.md."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from shiftmass.kernels import rotations as rot

unit_quaternions = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda v: np.linalg.norm(v) > 0.1).map(lambda v: np.array(v) / np.linalg.norm(v))


def dcm(q):
    out = np.zeros((3, 3))
    rot.quat_to_dcm(q, out)
    return out


def product(a, b):
    out = np.zeros(4)
    rot.quat_multiply(a, b, out)
    return out


def test_elementary_rotation_about_z_scalar_first():
    angle = 0.3
    q = np.array([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)])  # scalar first
    # q_AB maps B components to A components: B's x-axis seen in A is (cos, sin, 0)
    np.testing.assert_allclose(dcm(q) @ [1, 0, 0], [math.cos(angle), math.sin(angle), 0], atol=1e-15)
    # independent reference: scipy (scalar-last, same active convention)
    np.testing.assert_allclose(dcm(q), Rotation.from_quat(np.roll(q, -1)).as_matrix(), atol=1e-15)


@settings(max_examples=200, deadline=None)
@given(a=unit_quaternions, b=unit_quaternions, v=st.lists(st.floats(-10, 10), min_size=3, max_size=3))
def test_hamilton_product_composes_and_rotation_matches_sandwich(a, b, v):
    v = np.array(v)
    np.testing.assert_allclose(dcm(product(a, b)), dcm(a) @ dcm(b), atol=1e-13)
    sandwich = product(product(a, np.concatenate([[0.0], v])), a * [1, -1, -1, -1])
    out = np.zeros(3)
    rot.quat_rotate(a, v, out)
    np.testing.assert_allclose(out, sandwich[1:], atol=1e-12)
    np.testing.assert_allclose(out, dcm(a) @ v, atol=1e-12)
    back = np.zeros(3)
    rot.quat_rotate_inverse(a, out, back)
    np.testing.assert_allclose(back, v, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(q=unit_quaternions)
def test_dcm_to_quaternion_round_trip(q):
    out = np.zeros(4)
    rot.dcm_to_quat(dcm(q), out)
    assert out[0] >= 0.0
    sign = 1.0 if np.dot(out, q) >= 0 else -1.0  # q and −q are the same rotation
    np.testing.assert_allclose(out, sign * q, atol=1e-12)
    np.testing.assert_allclose(dcm(out), dcm(q), atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(roll=st.floats(-3.1, 3.1), pitch=st.floats(-1.55, 1.55), yaw=st.floats(-3.1, 3.1))
def test_euler321_round_trip_and_sequence(roll, pitch, yaw):
    R = np.zeros((3, 3))
    rot.dcm_from_euler321(roll, pitch, yaw, R)
    # R_AB = R_z(ψ) R_y(θ) R_x(φ): scipy's intrinsic "ZYX" sequence is the same matrix
    np.testing.assert_allclose(R, Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix(), atol=1e-13)
    angles = np.zeros(3)
    rot.euler321_from_dcm(R, angles)
    np.testing.assert_allclose(angles, [roll, pitch, yaw], atol=1e-9)


def test_euler_relative_to_reference_frame():
    rng = np.random.default_rng(2)
    n = 50
    r_io = Rotation.random(n, random_state=3).as_matrix()
    angles = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-3, 3, n)])
    r_ob = Rotation.from_euler("ZYX", angles[:, ::-1]).as_matrix()
    q_ib = np.roll(Rotation.from_matrix(r_io @ r_ob).as_quat(), 1, axis=1)
    out = np.zeros((n, 3))
    rot.euler321_relative(q_ib, r_io, out)
    np.testing.assert_allclose(out, angles, atol=1e-10)


def test_quaternion_kinematics_constant_rate_matches_exponential():
    """q̇ = ½ q ⊗ [0, ω] with ω in body axes: q(t) = q0 ⊗ exp(ω t / 2)."""
    q0 = np.array([0.8, 0.2, -0.4, 0.4])
    q0 /= np.linalg.norm(q0)
    omega = np.array([0.3, -0.2, 0.5])
    qdot = np.zeros(4)
    rot.quat_kinematics(q0, omega, qdot)
    h = 1e-6
    angle = np.linalg.norm(omega) * h
    step = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * omega / np.linalg.norm(omega)])
    np.testing.assert_allclose((product(q0, step) - q0) / h, qdot, atol=1e-6)
