"""Controller: quaternion feedback with partial feedback linearisation (paper Eq. 43) steering shifting
masses through the estimated aerodynamic force (Eq. 46), plus an optional ideal roll actuator.

The controller sees the plant state (perfect attitude determination) and the navigation state
``nav = [r (3), v (3)]`` (ECI); it never sees the truth environment. Its aerodynamic estimate is the
paper's: flow along the inertial velocity, a mean density and the nominal C_D, folded into
``drag_scale = ½ ρ̂ Ĉ_D A_ref`` so that ``F̂_I = −drag_scale |v| v``.

Steering (``kernels/steering.py``): the travels minimise the error of the torque perpendicular to F̂
within the travel limits (bounded least squares); the ideal roll actuator takes everything about roll the
masses do not deliver, including the roll torque they create themselves.

Parameters ``p = (inertia, kp, kd, centre, drag_scale, total_mass, influence, home_moment, s_min, s_max,
roll_limit, r_ib, r_ob, q_err, scratch, max_dipole, dipole_command, steering workspace)``: ``influence`` (3, N) = [m_n u_n] (kg);
``home_moment`` = Σ m_n home_n; ``roll_limit`` the ideal roll actuator's torque limit (0 disables it);
``r_ib``, ``r_ob``, ``q_err`` and ``scratch`` (5, max(N, 3)) are scratch; ``max_dipole`` > 0 (A·m² per
rod) replaces the roll actuator by magnetorquers (torques ⟂ B, the field from the navigation channels
``nav[6:9]``), whose torque m × B_B is the commanded actuator torque. Command ``[s_ref (N), τ_act (3)]``;
with ``dipole_command`` true, ``[s_ref (N), m (3)]``: the dipole itself, for the box and mesh plants, whose
magnetorquers apply m × B of the true field.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import dcm_to_quat, quat_rotate_xyz
from shiftmass.kernels.steering import SHARE_FLOOR, steer_with_complement


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """One controller update: requested torque (Eq. 43), mass travels (Eqs. 45–46 generalised), roll."""
    inertia, kp, kd, centre, drag_scale, total_mass = p[0], p[1], p[2], p[3], p[4], p[5]
    influence, home_moment, s_min, s_max, roll_limit, r_ib, r_ob, q_err, scratch = (
        p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14])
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
    tau, force, axis, rest, travel = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    tau[0] = -(inertia[0, 0] * px + inertia[0, 1] * py + inertia[0, 2] * pz) + (w1 * gz - w2 * gy) - ax
    tau[1] = -(inertia[1, 0] * px + inertia[1, 1] * py + inertia[1, 2] * pz) + (w2 * gx - w0 * gz) - ay
    tau[2] = -(inertia[2, 0] * px + inertia[2, 1] * py + inertia[2, 2] * pz) + (w0 * gy - w1 * gx) - az
    force[0], force[1], force[2] = fx, fy, fz
    # Eqs. (45)–(46) generalised: travels minimising the ⟂ F̂ torque error within the limits; the roll
    # actuator (or the magnetorquers) takes its share along F̂ plus what the masses leave (rest)
    # (magnetorquers: m = B_B × τ_rest / |B_B|², scaled into the per-rod limit; the plant gets m × B_B, or takes
    # the dipole itself when p[16])
    max_dipole = p[15]
    bx = by = bz = 0.0
    if max_dipole > 0.0:
        bx, by, bz = quat_rotate_xyz(conj, nav[6], nav[7], nav[8])  # magnetometer, body
    steer_with_complement(tau, force, total_mass, influence, home_moment, s_min, s_max, SHARE_FLOOR, roll_limit,
                          max_dipole, bx, by, bz, p[16], axis, travel[:n_masses], rest, command, n_masses, p[17])
    for n in range(n_masses):
        command[n] = travel[n]
