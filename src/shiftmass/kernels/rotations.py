"""Rotation kernels: quaternions (scalar-first, Hamilton product), direction-cosine matrices, Euler 3-2-1.

Conventions (docs/conventions.md): ``q_AB`` maps B-components to A-components,
``v_A = q_AB ⊗ [0, v_B] ⊗ q_AB*``; ``R_AB`` is the matching direction-cosine matrix, ``v_A = R_AB v_B``.
Euler angles (roll φ, pitch θ, yaw ψ) of B relative to A use the 3-2-1 sequence
``R_AB = R_z(ψ) R_y(θ) R_x(φ)``.

All functions are numba kernels writing into caller-provided ``out`` arrays; the scalar ones are
allocation-free (the batched ``euler321_relative`` allocates two 3×3 scratch matrices per call).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def quat_multiply(a, b, out):
    """Hamilton product ``out = a ⊗ b`` of scalar-first quaternions."""
    a0, a1, a2, a3 = a[0], a[1], a[2], a[3]
    b0, b1, b2, b3 = b[0], b[1], b[2], b[3]
    out[0] = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3
    out[1] = a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2
    out[2] = a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1
    out[3] = a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0


@njit(cache=True, error_model="numpy")
def quat_to_dcm(q, out):
    """Direction-cosine matrix ``R_AB`` of the unit quaternion ``q_AB`` (3×3 into ``out``)."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    out[0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    out[0, 1] = 2.0 * (q1 * q2 - q0 * q3)
    out[0, 2] = 2.0 * (q1 * q3 + q0 * q2)
    out[1, 0] = 2.0 * (q1 * q2 + q0 * q3)
    out[1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    out[1, 2] = 2.0 * (q2 * q3 - q0 * q1)
    out[2, 0] = 2.0 * (q1 * q3 - q0 * q2)
    out[2, 1] = 2.0 * (q2 * q3 + q0 * q1)
    out[2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3


@njit(cache=True, error_model="numpy", inline="always")
def quat_rotate_xyz(q, x, y, z):
    """Components in A of the B-vector (x, y, z), for ``q = q_AB``; returns a 3-tuple (no allocation)."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    # t = 2 q_v × v ; R(q) v = v + q0 t + q_v × t
    t0 = 2.0 * (q2 * z - q3 * y)
    t1 = 2.0 * (q3 * x - q1 * z)
    t2 = 2.0 * (q1 * y - q2 * x)
    return (
        x + q0 * t0 + (q2 * t2 - q3 * t1),
        y + q0 * t1 + (q3 * t0 - q1 * t2),
        z + q0 * t2 + (q1 * t1 - q2 * t0),
    )


@njit(cache=True, error_model="numpy")
def quat_rotate(q, v, out):
    """``out = R(q) v``: components in A of a vector given in B, for ``q = q_AB``."""
    out[0], out[1], out[2] = quat_rotate_xyz(q, v[0], v[1], v[2])


@njit(cache=True, error_model="numpy")
def quat_rotate_inverse(q, v, out):
    """``out = R(q)ᵀ v``: components in B of a vector given in A, for ``q = q_AB``."""
    conj = (q[0], -q[1], -q[2], -q[3])
    out[0], out[1], out[2] = quat_rotate_xyz(conj, v[0], v[1], v[2])


@njit(cache=True, error_model="numpy")
def dcm_to_quat(R, out):
    """Unit quaternion ``q_AB`` (scalar part ≥ 0) of the direction-cosine matrix ``R_AB`` (Shepperd)."""
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    if trace >= R[0, 0] and trace >= R[1, 1] and trace >= R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + trace)
        out[0] = 0.25 * s
        out[1] = (R[2, 1] - R[1, 2]) / s
        out[2] = (R[0, 2] - R[2, 0]) / s
        out[3] = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] >= R[1, 1] and R[0, 0] >= R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        out[0] = (R[2, 1] - R[1, 2]) / s
        out[1] = 0.25 * s
        out[2] = (R[0, 1] + R[1, 0]) / s
        out[3] = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] >= R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        out[0] = (R[0, 2] - R[2, 0]) / s
        out[1] = (R[0, 1] + R[1, 0]) / s
        out[2] = 0.25 * s
        out[3] = (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        out[0] = (R[1, 0] - R[0, 1]) / s
        out[1] = (R[0, 2] + R[2, 0]) / s
        out[2] = (R[1, 2] + R[2, 1]) / s
        out[3] = 0.25 * s
    if out[0] < 0.0:
        for i in range(4):
            out[i] = -out[i]


@njit(cache=True, error_model="numpy")
def euler321_from_dcm(R, out):
    """Roll φ, pitch θ, yaw ψ (rad) of B relative to A from ``R_AB = R_z(ψ) R_y(θ) R_x(φ)``."""
    sin_pitch = -R[2, 0]
    if sin_pitch > 1.0:
        sin_pitch = 1.0
    elif sin_pitch < -1.0:
        sin_pitch = -1.0
    out[0] = math.atan2(R[2, 1], R[2, 2])
    out[1] = math.asin(sin_pitch)
    out[2] = math.atan2(R[1, 0], R[0, 0])


@njit(cache=True, error_model="numpy")
def dcm_from_euler321(roll, pitch, yaw, out):
    """``R_AB = R_z(yaw) R_y(pitch) R_x(roll)`` (angles in rad) into ``out``."""
    cf, sf = math.cos(roll), math.sin(roll)
    ct, st = math.cos(pitch), math.sin(pitch)
    cp, sp = math.cos(yaw), math.sin(yaw)
    out[0, 0] = cp * ct
    out[0, 1] = cp * st * sf - sp * cf
    out[0, 2] = cp * st * cf + sp * sf
    out[1, 0] = sp * ct
    out[1, 1] = sp * st * sf + cp * cf
    out[1, 2] = sp * st * cf - cp * sf
    out[2, 0] = -st
    out[2, 1] = ct * sf
    out[2, 2] = ct * cf


@njit(cache=True, error_model="numpy", inline="always")
def quat_rates(q0, q1, q2, q3, w0, w1, w2):
    """Attitude kinematics ``q̇_IB = ½ q_IB ⊗ [0, ω]`` (ω in body components, rad/s) as a 4-tuple."""
    return (
        -0.5 * (q1 * w0 + q2 * w1 + q3 * w2),
        0.5 * (q0 * w0 + q2 * w2 - q3 * w1),
        0.5 * (q0 * w1 + q3 * w0 - q1 * w2),
        0.5 * (q0 * w2 + q1 * w1 - q2 * w0),
    )


@njit(cache=True, error_model="numpy")
def quat_kinematics(q, omega, out):
    """Attitude kinematics ``q̇_IB = ½ q_IB ⊗ [0, ω]`` into ``out`` (4,)."""
    out[0], out[1], out[2], out[3] = quat_rates(q[0], q[1], q[2], q[3], omega[0], omega[1], omega[2])


@njit(cache=True, error_model="numpy")
def euler321_relative(q_ib, r_io, out):
    """Roll, pitch, yaw (rad) of the body relative to a reference frame O, for a stack of samples.

    ``q_ib`` (n, 4): attitude quaternions (body → inertial); ``r_io`` (n, 3, 3): direction-cosine
    matrices of O (O → inertial; columns are O's axes in inertial components); ``out`` (n, 3).
    """
    r_ib = np.empty((3, 3))
    r_ob = np.empty((3, 3))
    for k in range(q_ib.shape[0]):
        quat_to_dcm(q_ib[k], r_ib)
        for i in range(3):
            for j in range(3):
                r_ob[i, j] = r_io[k, 0, i] * r_ib[0, j] + r_io[k, 1, i] * r_ib[1, j] + r_io[k, 2, i] * r_ib[2, j]
        euler321_from_dcm(r_ob, out[k])
