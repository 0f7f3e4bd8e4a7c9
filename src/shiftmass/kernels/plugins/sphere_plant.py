"""Plant: rigid host carrying N masses sliding along fixed body axes, under the aerodynamic force of the
truth environment (paper Eqs. 17, 29, 32) and an optional ideal torque actuator.

State ``y = [q_IB (4), ω (3), s (N), ṡ (N)]`` (the slider state of ``kernels/multibody.py``); input
``u = [s̈ (N), τ_act (3)]``. Truth channels ``env = [F_x, F_y, F_z]``: the aerodynamic force on the
spacecraft in inertial axes (N), precomputed on the track grid from density, relative flow and the truth
drag coefficient. The force acts through the centre of pressure; for a sphere any point of the flow axis
through the sphere centre gives the same torque (Eq. 32), so the torque about the host CoM is
``centre × F_B``. Navigation channels ``nav = [r (3), v (3)]`` (ECI, m and m/s).

With disturbances (``simulation/plants.py`` adds the channels only when one is switched on) ``env = [F (3),
r (3), B (3), p☉ (3), shadow margin]``: position (m), IGRF field (T), solar pressure vector
P☉ (1 AU/d)² C_R ŝ (N/m², zero when solar pressure is off) in ECI and the signed distance from the shadow
cylinder (m, < 0 in eclipse). Then the torque adds the gravity gradient 3μ/|r|⁵ r_B × (I_c r_B) (I_c about
the system CoM at the current travels; to first order the net tidal force vanishes, so it holds about the
host CoM too), the residual dipole m × B_B and the cannon-ball solar force −p☉ A through the sphere centre
(force and torque ``centre × F``), all from ``kernels/disturbances.py``.

Parameters ``p = (I0, M0, m, axis, home, In, centre, s_min, s_max, omega_max, rva, spin, tau, force, r_ib,
r_ob, mu, dipole, srp_area)`` — built by ``simulation/plants.py``; rva … r_ob are scratch arrays; ``mu``
(m³/s², 0: no gravity gradient), ``dipole`` the residual dipole (A·m², B0), ``srp_area`` the cross-section
(m²) seen by the Sun.
"""

from __future__ import annotations

from numba import njit

from shiftmass.kernels.disturbances import dipole_torque, gravity_gradient, solar_pressure_force, \
    system_inertia_about_com
from shiftmass.kernels.multibody import normalize_quaternion, slider_derivative
from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import euler321_from_dcm, quat_rotate_xyz

POSITION, FIELD, SOLAR, SHADOW = 3, 6, 9, 12
"""First index of each disturbance channel (present when ``env`` has more than 3 channels)."""

TRAVEL_TOLERANCE = 0.01
"""Allowed overshoot of a travel limit, as a fraction of the travel range, before the sample is flagged."""


INLINE_IN_LOOP = ("derivative", "derivative_disturbed")
"""Kernels the closed loop compiles into itself instead of calling them (``kernels/closed_loop.py``)."""

@njit(cache=True, error_model="numpy", inline="always")
def _body_force(y, env):
    """Truth aerodynamic force in body axes: R(q_IB)ᵀ F_I."""
    return quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), env[0], env[1], env[2])


@njit(cache=True, error_model="numpy", inline="always")
def disturbance_load(y, env, p, first):
    """Gravity gradient + residual dipole torque (N·m, B0) and the solar force (N, B0, through the sphere
    centre) for the state ``y`` (travels from ``y[first]``) and the disturbance channels; 6-tuple."""
    return _load(y, env, p[0], p[1], p[2], p[3], p[4], p[5], p[16], p[17], p[18], first)


@njit(cache=True, error_model="numpy", inline="always")
def _load(y, env, I0, M0, m, axis, home, In, mu, dipole, area, first):
    """:func:`disturbance_load` on the parameters taken out of ``p`` once by the caller (each array taken out
    of the tuple again costs reference counting: 30 % of the disturbed derivative)."""
    conj = (y[0], -y[1], -y[2], -y[3])
    rx, ry, rz = quat_rotate_xyz(conj, env[POSITION], env[POSITION + 1], env[POSITION + 2])
    a00, a01, a02, a11, a12, a22 = system_inertia_about_com(I0, M0, m, axis, home, In, y, first)
    gx, gy, gz = gravity_gradient(rx, ry, rz, a00, a01, a02, a11, a12, a22, mu)
    bx, by, bz = quat_rotate_xyz(conj, env[FIELD], env[FIELD + 1], env[FIELD + 2])
    mx, my, mz = dipole_torque(dipole[0], dipole[1], dipole[2], bx, by, bz)
    px, py, pz = quat_rotate_xyz(conj, env[SOLAR], env[SOLAR + 1], env[SOLAR + 2])
    sx, sy, sz = solar_pressure_force(px, py, pz, area, env[SHADOW])
    return gx + mx, gy + my, gz + mz, sx, sy, sz


@njit(cache=True, error_model="numpy", _nrt=False)
def derivative(t, y, u, env, p, dy):
    """ẏ with the aerodynamic force and torque about the host CoM and the ideal actuator torque; no
    disturbances (channels ``[F (3)]``). Compiled without numba's reference counting (``_nrt=False``, as the mesh
    plant): it never allocates, and counting the arrays taken out of ``p`` cost a third of the disturbed
    derivative (225 → 154 ns per evaluation). The closed loop compiles it into itself (``INLINE_IN_LOOP``):
    the call's hand-over of the parameter tuple was half of the 4-orbit detumbling run."""
    _derivative(t, y, u, env, p, dy, False)


@njit(cache=True, error_model="numpy", _nrt=False)
def derivative_disturbed(t, y, u, env, p, dy):
    """:func:`derivative` plus the disturbances (when their channels are present). A separate kernel: the mere
    presence of the disturbance branch made the undisturbed derivative 8× slower (0.2 → 1.6 µs)."""
    _derivative(t, y, u, env, p, dy, True)


@njit(cache=True, error_model="numpy", inline="always")
def _derivative(t, y, u, env, p, dy, disturbed):
    """ẏ with the aerodynamic force and torque about the host CoM, the disturbances (``disturbed``, a constant
    of each caller, and their channels present) and the ideal actuator torque."""
    I0, M0, m, axis, home, In, centre = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    rva, spin, tau, force = p[10], p[11], p[12], p[13]
    mu, dipole, area = p[16], p[17], p[18]
    n_masses = m.shape[0]
    fx, fy, fz = _body_force(y, env)
    dx = dy_ = dz = 0.0
    if disturbed and env.shape[0] > POSITION:
        dx, dy_, dz, sx, sy, sz = _load(y, env, I0, M0, m, axis, home, In, mu, dipole, area, 7)
        fx, fy, fz = fx + sx, fy + sy, fz + sz  # the solar force also acts through the sphere centre
    force[0], force[1], force[2] = fx, fy, fz
    tau[0] = centre[1] * fz - centre[2] * fy + u[n_masses] + dx  # Eq. (32) + actuator + disturbances
    tau[1] = centre[2] * fx - centre[0] * fz + u[n_masses + 1] + dy_
    tau[2] = centre[0] * fy - centre[1] * fx + u[n_masses + 2] + dz
    slider_derivative(y, u, tau, force, I0, M0, m, axis, home, In, rva, spin, dy)


@njit(cache=True, error_model="numpy")
def post_step(y, p):
    """Renormalise q; flag rates above ``omega_max`` or travel beyond the limits (by > 1 % of the range)."""
    m, s_min, s_max, omega_max = p[2], p[7], p[8], p[9]
    normalize_quaternion(y)
    if y[4] * y[4] + y[5] * y[5] + y[6] * y[6] > omega_max * omega_max:
        return 2
    for n in range(m.shape[0]):
        margin = TRAVEL_TOLERANCE * (s_max[n] - s_min[n])
        if y[7 + n] < s_min[n] - margin or y[7 + n] > s_max[n] + margin:
            return 2
    return 0


@njit(cache=True, error_model="numpy", inline="always")
def record_state(y, nav, n_masses, r_ib, r_ob, row):
    """Columns shared by the 3-DOF plants: Euler 3-2-1 of B0 relative to the orbit frame (3, rad), ω (3, rad/s),
    s (N, m), ṡ (N, m/s). Returns the index of the next free column."""
    attitude_in_orbit_frame(y, nav, r_ib, r_ob)
    euler321_from_dcm(r_ob, row)  # row[0:3] = roll, pitch, yaw
    for c in range(3):
        row[3 + c] = y[4 + c]
    for n in range(n_masses):
        row[6 + n] = y[7 + n]
        row[6 + n_masses + n] = y[7 + n_masses + n]
    return 6 + 2 * n_masses


@njit(cache=True, error_model="numpy")
def record(t, y, u, env, nav, p, row):
    """Output row: Euler 3-2-1 of B0 relative to the orbit frame (3, rad), ω (3, rad/s), s (N, m), ṡ (N, m/s),
    actuator torque (3, N·m), aerodynamic torque about the host CoM (3, N·m)."""
    m, centre, r_ib, r_ob = p[2], p[6], p[14], p[15]
    n_masses = m.shape[0]
    base = record_state(y, nav, n_masses, r_ib, r_ob, row)
    for c in range(3):
        row[base + c] = u[n_masses + c]
    fx, fy, fz = _body_force(y, env)
    row[base + 3] = centre[1] * fz - centre[2] * fy
    row[base + 4] = centre[2] * fx - centre[0] * fz
    row[base + 5] = centre[0] * fy - centre[1] * fx
