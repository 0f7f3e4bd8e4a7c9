"""Plant: the paper's one-rotational-degree-of-freedom yaw model (Eq. 35, full form) with one point mass
sliding along the pitch axis j (or a rail misaligned from it; its in-plane direction (a_x, a_y) is used,
x = x0 + s a_x, y = y0 + s a_y), under the truth aerodynamic force.

State ``y = [ψ, ψ̇, s, ṡ]`` (yaw of B0 relative to the orbit frame, rad and rad/s; mass travel along j from
its home (x0, y0), m and m/s); input ``u = [s̈, τ_act (3)]`` (the actuator torque is unused: the paper's
1-DOF study has the mass alone). Truth channels ``env = [F_x, F_y, F_z]`` in the *orbit* frame (N); the
body is the orbit frame turned by ψ about k, so ``F_B = R_z(ψ)ᵀ F_O``. Eq. (35), with the mass
accelerations in its last bracket:
``[I_z + μ(x² + y²)] ψ̈ + μ[2(x ẋ + y ẏ) ψ̇ + x ÿ − y ẍ] = τ_z + (μ/M)(F_x y − F_y x)``.

With disturbances (channels added by ``simulation/plants.py`` only when one is on) ``env = [F (3), r (3),
B (3), p☉ (3), shadow margin]`` in the orbit frame (layout of ``sphere_plant``) and τ_z gains the yaw
components of the gravity gradient (I_c about the system CoM; about the nadir axis k it vanishes for
r ∥ k, so only the small flight-path angle of the J2 orbit leaves a trace), of the residual dipole m × B_B
and of the solar force through the sphere centre (``kernels/disturbances.py``).

Parameters ``p = (Iz, M0, m, x0, y0, centre, s_min, s_max, rate_max, mu, dipole, srp_area, I0, masses,
axis, home, In)``: ``mu`` (m³/s², 0: no gravity gradient), ``dipole`` (A·m², B0), ``srp_area`` (m²) and the
mass-model arrays of ``MassSystem.kernel_arrays`` (for I_c).
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.disturbances import dipole_torque, gravity_gradient, solar_pressure_force, \
    system_inertia_about_com
from shiftmass.kernels.plugins.sphere_plant import FIELD, POSITION, SHADOW, SOLAR, TRAVEL_TOLERANCE


INLINE_IN_LOOP = ("derivative", "derivative_disturbed")
"""Kernels the closed loop compiles into itself instead of calling them (``kernels/closed_loop.py``)."""

@njit(cache=True, error_model="numpy", inline="always")
def _body_force(psi, env):
    c, s = math.cos(psi), math.sin(psi)
    return c * env[0] + s * env[1], -s * env[0] + c * env[1]


@njit(cache=True, error_model="numpy", inline="always")
def _body(c, s, env, first):
    return c * env[first] + s * env[first + 1], -s * env[first] + c * env[first + 1], env[first + 2]


@njit(cache=True, error_model="numpy", inline="always")
def disturbance_load(y, env, p):
    """Yaw torque of gravity gradient + residual dipole (N·m) and the solar force (N, B0 x and y, through the
    sphere centre); 3-tuple."""
    mu, dipole, area, I0, M0, masses, axis, home, In = p[9], p[10], p[11], p[12], p[1], p[13], p[14], p[15], p[16]
    c, s = math.cos(y[0]), math.sin(y[0])
    rx, ry, rz = _body(c, s, env, POSITION)
    a00, a01, a02, a11, a12, a22 = system_inertia_about_com(I0, M0, masses, axis, home, In, y, 2)
    gz = gravity_gradient(rx, ry, rz, a00, a01, a02, a11, a12, a22, mu)[2]
    bx, by, bz = _body(c, s, env, FIELD)
    mz = dipole_torque(dipole[0], dipole[1], dipole[2], bx, by, bz)[2]
    px, py, pz = _body(c, s, env, SOLAR)
    sx, sy, _ = solar_pressure_force(px, py, pz, area, env[SHADOW])
    return gz + mz, sx, sy


@njit(cache=True, error_model="numpy", _nrt=False)
def derivative(t, y, u, env, p, dy):
    """ẏ from Eq. (35), no disturbances (channels ``[F (3)]``)."""
    _derivative(t, y, u, env, p, dy, False)


@njit(cache=True, error_model="numpy", _nrt=False)
def derivative_disturbed(t, y, u, env, p, dy):
    """:func:`derivative` plus the disturbances (when their channels are present); a separate kernel so that
    the undisturbed one carries no disturbance code (see ``sphere_plant.derivative_disturbed``)."""
    _derivative(t, y, u, env, p, dy, True)


@njit(cache=True, error_model="numpy", inline="always")
def _derivative(t, y, u, env, p, dy, disturbed):
    """ẏ from Eq. (35), with the disturbances when ``disturbed`` (a constant of each caller)."""
    Iz, M0, m, x0, y0, centre = p[0], p[1], p[2], p[3], p[4], p[5]
    psi, psi_dot, s, s_dot = y[0], y[1], y[2], y[3]
    fx, fy = _body_force(psi, env)
    disturbance = 0.0
    if disturbed and env.shape[0] > POSITION:
        disturbance, sx, sy = disturbance_load(y, env, p)
        fx, fy = fx + sx, fy + sy
    tau_z = centre[0] * fy - centre[1] * fx + disturbance  # Eq. (32), z component
    mu = m * M0 / (M0 + m)  # Eq. (19)
    ax, ay = p[14][0, 0], p[14][0, 1]  # rail direction in the plane (j when aligned)
    x, yy = x0 + s * ax, y0 + s * ay
    x_dot, y_dot = s_dot * ax, s_dot * ay
    psi_ddot = (tau_z + mu / M0 * (fx * yy - fy * x)
                - mu * (2.0 * (x * x_dot + yy * y_dot) * psi_dot + x * (u[0] * ay) - yy * (u[0] * ax))) / (
        Iz + mu * (x * x + yy * yy))  # Eq. (35)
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
