"""Sensors: what the flight software measures of the plant state, run just before each controller update
(slot ``sensor_step`` of ``kernels/closed_loop.py``). ``measured`` has the layout of the plant state.

``perfect``: the measured state is the truth (``p = (first,)``).

``rigid`` (3-DOF plants, ``y = [q_IB (4), ω (3), s (N), ṡ (N), extra]``) and ``yaw`` (1-DOF plant,
``y = [ψ, ψ̇, s, ṡ]``): ``p = (bias (9,), noise (rows, 9), resolution, first, extra)`` with, in fixed columns,
star-tracker attitude error (rotation vector, rad, B0), gyro rate error (rad/s, B0) and magnetometer error
(T, B0): the per-sample ``bias`` plus row k of ``noise`` at the k-th update (the last row is reused when
the table is shorter, e.g. one row of zeros without noise); ``resolution`` the mass-encoder step (m,
0 = exact), ``first`` the index of s_1, ``extra`` the number of plant states after the mass rates (the
reaction wheels' momenta; measured exactly). ``state = [updates so far]``.

* attitude: q_meas = q ⊗ δq(e), δq the rotation by the error vector e (body axes); the yaw plant takes
  e_z, ψ_meas = ψ + e_z;
* rates: ω_meas = ω + b_g + n_g (yaw: ψ̇ + the k component);
* travels: s_meas = resolution · round(s / resolution); ṡ as is;
* magnetometer (rigid only): the field read in body axes B_B = R_IBᵀ B + b_m + n_m is handed to the
  controller as nav[6:9] = R(q_meas) B_meas, so that a controller rotating nav's field with its measured
  attitude gets the magnetometer reading.

With every error zero the measured state is the truth bit for bit.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.rotations import quat_rotate_xyz

FIELD = 6
"""First index of the geomagnetic field (ECI, T) in the navigation channels."""


@njit(cache=True, error_model="numpy")
def perfect(t, y, nav, p, state, measured):
    """The controller sees the truth."""
    for i in range(y.shape[0]):
        measured[i] = y[i]


@njit(cache=True, error_model="numpy", inline="always")
def _row(p, state):
    noise = p[1]
    row = int(state[0])
    state[0] += 1.0
    return min(row, noise.shape[0] - 1)


@njit(cache=True, error_model="numpy", inline="always")
def _quantise(y, p, measured, n_masses):
    resolution, first = p[2], p[3]
    if resolution > 0.0:
        for n in range(n_masses):
            measured[first + n] = resolution * math.floor(y[first + n] / resolution + 0.5)


@njit(cache=True, error_model="numpy")
def rigid(t, y, nav, p, state, measured):
    """Star tracker, gyro, magnetometer and mass encoders of a 3-DOF plant."""
    bias, noise = p[0], p[1]
    row = _row(p, state)
    for i in range(y.shape[0]):
        measured[i] = y[i]
    ex, ey, ez = bias[0] + noise[row, 0], bias[1] + noise[row, 1], bias[2] + noise[row, 2]
    angle = math.sqrt(ex * ex + ey * ey + ez * ez)
    if angle > 0.0:
        c, s = math.cos(0.5 * angle), math.sin(0.5 * angle) / angle
        b0, b1, b2, b3 = c, s * ex, s * ey, s * ez
        a0, a1, a2, a3 = y[0], y[1], y[2], y[3]
        measured[0] = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3  # q ⊗ δq
        measured[1] = a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2
        measured[2] = a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1
        measured[3] = a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0
    for c in range(3):
        measured[4 + c] = y[4 + c] + (bias[3 + c] + noise[row, 3 + c])
    _quantise(y, p, measured, (y.shape[0] - p[3] - p[4]) // 2)
    mx, my, mz = bias[6] + noise[row, 6], bias[7] + noise[row, 7], bias[8] + noise[row, 8]
    if angle > 0.0 or mx != 0.0 or my != 0.0 or mz != 0.0:
        bx, by, bz = quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), nav[FIELD], nav[FIELD + 1], nav[FIELD + 2])
        q = (measured[0], measured[1], measured[2], measured[3])
        nav[FIELD], nav[FIELD + 1], nav[FIELD + 2] = quat_rotate_xyz(q, bx + mx, by + my, bz + mz)


@njit(cache=True, error_model="numpy")
def yaw(t, y, nav, p, state, measured):
    """Yaw angle, yaw rate and the mass encoder of the 1-DOF plant."""
    bias, noise = p[0], p[1]
    row = _row(p, state)
    for i in range(y.shape[0]):
        measured[i] = y[i]
    measured[0] = y[0] + (bias[2] + noise[row, 2])
    measured[1] = y[1] + (bias[5] + noise[row, 5])
    _quantise(y, p, measured, 1)
