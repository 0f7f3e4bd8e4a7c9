"""Plant: the paper's one-rotational-degree-of-freedom yaw model (Eq. 35, full form) with one point mass
sliding along the pitch axis j, under the truth aerodynamic force.

State ``y = [ψ, ψ̇, s, ṡ]`` (yaw of B0 relative to the orbit frame, rad and rad/s; mass travel along j from
its home (x0, y0), m and m/s); input ``u = [s̈, τ_act (3)]`` (the actuator torque is unused: the paper's
1-DOF study has the mass alone). Truth channels ``env = [F_x, F_y, F_z]`` in the *orbit* frame (N); the
body is the orbit frame turned by ψ about k, so ``F_B = R_z(ψ)ᵀ F_O``. Eq. (35), with the mass
accelerations in its last bracket:
``[I_z + μ(x² + y²)] ψ̈ + μ[2(x ẋ + y ẏ) ψ̇ + x ÿ − y ẍ] = τ_z + (μ/M)(F_x y − F_y x)``.

Parameters ``p = (Iz, M0, m, x0, y0, centre, s_min, s_max, rate_max)``.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.plugins.sphere_plant import TRAVEL_TOLERANCE


@njit(cache=True, error_model="numpy", inline="always")
def _body_force(psi, env):
    c, s = math.cos(psi), math.sin(psi)
    return c * env[0] + s * env[1], -s * env[0] + c * env[1]


@njit(cache=True, error_model="numpy")
def derivative(t, y, u, env, p, dy):
    """ẏ from Eq. (35)."""
    Iz, M0, m, x0, y0, centre = p[0], p[1], p[2], p[3], p[4], p[5]
    psi, psi_dot, s, s_dot = y[0], y[1], y[2], y[3]
    fx, fy = _body_force(psi, env)
    tau_z = centre[0] * fy - centre[1] * fx  # Eq. (32), z component
    mu = m * M0 / (M0 + m)  # Eq. (19)
    x, yy = x0, y0 + s
    psi_ddot = (tau_z + mu / M0 * (fx * yy - fy * x) - mu * (2.0 * yy * s_dot * psi_dot + x * u[0])) / (
        Iz + mu * (x * x + yy * yy))  # Eq. (35) with ẋ = ẍ = 0
    dy[0] = psi_dot
    dy[1] = psi_ddot
    dy[2] = s_dot
    dy[3] = u[0]


@njit(cache=True, error_model="numpy")
def post_step(y, p):
    """Flag |ψ̇| above ``rate_max`` or the travel beyond its limits (by > 1 % of the range)."""
    s_min, s_max, rate_max = p[6], p[7], p[8]
    if abs(y[1]) > rate_max:
        return 2
    margin = TRAVEL_TOLERANCE * (s_max[0] - s_min[0])
    if y[2] < s_min[0] - margin or y[2] > s_max[0] + margin:
        return 2
    return 0


@njit(cache=True, error_model="numpy")
def record(t, y, u, env, nav, p, row):
    """Output row in the layout of the 3-DOF plant: Euler (0, 0, ψ), ω (0, 0, ψ̇), s, ṡ, actuator torque,
    aerodynamic torque about the host CoM."""
    centre = p[5]
    for c in range(row.shape[0]):
        row[c] = 0.0
    row[2] = y[0]
    row[5] = y[1]
    row[6] = y[2]
    row[7] = y[3]
    fx, fy = _body_force(y[0], env)
    row[13] = centre[0] * fy - centre[1] * fx
