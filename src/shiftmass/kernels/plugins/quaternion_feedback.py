"""Controller: quaternion feedback with partial feedback linearisation (paper Eq. 43) steering shifting
masses through the estimated aerodynamic force (Eq. 46), plus an optional ideal roll actuator.

The controller sees the plant state (perfect attitude determination) and the navigation state
``nav = [r (3), v (3)]`` (ECI); it never sees the truth environment. Its aerodynamic estimate is the
paper's: flow along the inertial velocity, a mean density and the nominal C_D, folded into
``drag_scale = ½ ρ̂ Ĉ_D A_ref`` so that ``F̂_I = −drag_scale |v| v``.

Parameters ``p = (inertia, kp, kd, centre, drag_scale, total_mass, allocation, home_moment, s_min, s_max,
roll_limit, r_ib, r_ob, q_err)``: ``allocation`` (N, 3) maps a desired first moment of mass change to
travels (pseudo-inverse of [m_n u_n]); ``home_moment`` = Σ m_n home_n; ``roll_limit`` the ideal roll
actuator's torque limit (0 disables it); the last three are scratch. Command ``[s_ref (N), τ_act (3)]``.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import dcm_to_quat, quat_rotate_xyz


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """One controller update: requested torque (Eq. 43), roll share, mass travels (Eq. 46)."""
    inertia, kp, kd, centre, drag_scale, total_mass = p[0], p[1], p[2], p[3], p[4], p[5]
    allocation, home_moment, s_min, s_max, roll_limit, r_ib, r_ob, q_err = (
        p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13])
    n_masses = s_min.shape[0]
    conj = (y[0], -y[1], -y[2], -y[3])
    w0, w1, w2 = y[4], y[5], y[6]
    # target attitude: the orbit frame; q_OB with scalar part ≥ 0 is the shortest rotation to it
    hx, hy, hz = attitude_in_orbit_frame(y, nav, r_ib, r_ob)  # orbit-frame rate h/|r|², ECI
    dcm_to_quat(r_ob, q_err)
    # rate error: ω − ω_target (the orbit-frame rate, in body axes)
    ox, oy, oz = quat_rotate_xyz(conj, hx, hy, hz)
    ex, ey, ez = w0 - ox, w1 - oy, w2 - oz
    # estimated aerodynamic force (body) and the host's own aerodynamic torque about its CoM
    vx, vy, vz = nav[3], nav[4], nav[5]
    vn = math.sqrt(vx * vx + vy * vy + vz * vz)
    fx, fy, fz = quat_rotate_xyz(conj, -drag_scale * vn * vx, -drag_scale * vn * vy, -drag_scale * vn * vz)
    ax = centre[1] * fz - centre[2] * fy
    ay = centre[2] * fx - centre[0] * fz
    az = centre[0] * fy - centre[1] * fx
    # Eq. (43): T = −kp I q_e − kd I ω_e + ω × I ω − τ̂_aero
    px, py, pz = kp * q_err[1] + kd * ex, kp * q_err[2] + kd * ey, kp * q_err[3] + kd * ez
    gx = inertia[0, 0] * w0 + inertia[0, 1] * w1 + inertia[0, 2] * w2
    gy = inertia[1, 0] * w0 + inertia[1, 1] * w1 + inertia[1, 2] * w2
    gz = inertia[2, 0] * w0 + inertia[2, 1] * w1 + inertia[2, 2] * w2
    tx = -(inertia[0, 0] * px + inertia[0, 1] * py + inertia[0, 2] * pz) + (w1 * gz - w2 * gy) - ax
    ty = -(inertia[1, 0] * px + inertia[1, 1] * py + inertia[1, 2] * pz) + (w2 * gx - w0 * gz) - ay
    tz = -(inertia[2, 0] * px + inertia[2, 1] * py + inertia[2, 2] * pz) + (w0 * gy - w1 * gx) - az
    # the ideal roll actuator takes the roll component; the masses the rest
    roll = min(max(tx, -roll_limit), roll_limit)
    tx -= roll
    # Eq. (46): first moment of mass that makes F̂/M_tot × S produce the torque perpendicular to F̂
    scale = total_mass / (fx * fx + fy * fy + fz * fz)
    sx = scale * (ty * fz - tz * fy) - home_moment[0]
    sy = scale * (tz * fx - tx * fz) - home_moment[1]
    sz = scale * (tx * fy - ty * fx) - home_moment[2]
    for n in range(n_masses):
        travel = allocation[n, 0] * sx + allocation[n, 1] * sy + allocation[n, 2] * sz
        command[n] = min(max(travel, s_min[n]), s_max[n])
    command[n_masses] = roll
    command[n_masses + 1] = 0.0
    command[n_masses + 2] = 0.0
