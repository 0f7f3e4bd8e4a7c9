"""Controller: gain-scheduled LQR on the attitude and rate errors relative to the orbit frame, allocated to
shifting masses (the torque perpendicular to the estimated aerodynamic force, Eqs. 45–46) and magnetorquers
(the rest, through the analogous law m = B × τ / |B|²) — the paper's 3U CubeSat ("Practical implementation").
Steering and hand-over: ``kernels/steering.py`` (bounded least squares of the ⟂ F̂ torque error; the
magnetorquers take the share along F̂ that they can deliver, and what the masses leave).

State feedback ``τ = −K x`` with ``x = [2 q_v, ω_e]``: q_v the vector part of q_OB (scalar part ≥ 0, the
shortest rotation; 2 q_v → the small rotation angles in rad) and the rate error ``ω_e = ω̄ − R_BI ω_O``
(rad/s, B0), ω_O = h/|r|² the orbit-frame rate.

ω̄ = ω + I_c⁻¹ h_rel is the rate of the system as a rigid body, with h_rel = Σ m_n r_n × ṙ'_n
− S × Σ m_n ṙ'_n / M_tot the masses' momentum relative to B0 about the system CoM (travels and rates are
measured): the momentum a moving mass exchanges with the host does not feed back. On a CubeSat it would
otherwise dominate: a 150 g mass 20 mm (b) off the CoM crossing its travel gives the host the angular
momentum its aerodynamic torque takes b M_tot/D ≈ 2500 s to give at 300 km, and feeding back the host rate
through the masses ends in a limit cycle.

Gain schedule with hysteresis: ``state[0]`` is 0 while detumbling (gains ``k_detumble``) and 1 on station
(``k_nominal``); it switches to 1 once |ω_e| < ``rate_on`` and the attitude error is below ``angle_on``
(|q_v| < sin(angle_on/2)), and back to 0 when |ω_e| > ``rate_off`` (> rate_on). Requiring a small attitude
error keeps the on-station gains from starting a fast slew, whose rate would throw the schedule back.

Aerodynamic estimate (the paper's): flow along the inertial velocity, mean density, nominal C_D and the
projected area of the box for that flow, ``F̂ = −½ ρ̂ Ĉ_D A_p(f) |v|² f`` with f = R_BI v/|v| and
``A_p = Σ_a A_a |f_a|`` (A_a: area of the faces normal to body axis a). Magnetometer: B_B = R_BI B (nav).

Parameters ``p = (k_detumble (3, 6), k_nominal (3, 6), rate_on, rate_off, sin_half_angle_on, drag_scale,
face_areas (3,), total_mass, travel (N,), influence (3, N), s_min, s_max, max_dipole, inertia_inv
(3, 3), masses (N,), home (N, 3), axis (N, 3), r_ib, r_ob, q_ob, scratch (5, 3), k_integral, feedforward,
period, integral_limit, steering workspace)``: rates in rad/s;
sin_half_angle_on = sin(angle_on/2); drag_scale = ½ ρ̂ Ĉ_D (kg/m³); influence = [m_n u_n] (kg); max_dipole
the per-rod limit (A·m²); inertia_inv = I_c⁻¹ with the masses at home; the masses (kg), homes (m) and unit
axes in B0; travel, r_ib, r_ob, q_ob and scratch are scratch (scratch[4] stays zero); then k_integral
(3, 3), feedforward (3,, N·m), period (s) and the integral clamp (rad·s). State ``[schedule, z (3)]``.
Command ``[s_ref (N, m), m (3, A·m²)]``.

On station ``τ = −K [α, ω_e] − K_I z + τ_ff`` with z = ∫α dt (advanced by α × period, clamped) and τ_ff
the feed-forward of the model's constant bias torque (the CoM-offset torque d × F̂₀ of the estimate and the
gravity-gradient / gyroscopic torques of products of inertia); while detumbling z is held at zero.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import dcm_to_quat, quat_rotate_xyz
from shiftmass.kernels.steering import COMPLEMENT_PLANE, SHARE_FLOOR, steer

DETUMBLING, ON_STATION = 0.0, 1.0
"""Values of the schedule state ``state[0]``."""


@njit(cache=True, error_model="numpy", inline="always")
def _internal_rate(y, p):
    """I_c⁻¹ h_rel (rad/s, B0): h_rel = Σ m_n r_n × ṙ'_n − S × L / M_tot with S = Σ m_n r_n, L = Σ m_n ṙ'_n."""
    total_mass, inertia_inv, masses, home, axis = p[7], p[13], p[14], p[15], p[16]
    n_masses = masses.shape[0]
    hx = hy = hz = sx = sy = sz = lx = ly = lz = 0.0
    for n in range(n_masses):
        travel, speed = y[7 + n], y[7 + n_masses + n]
        px = masses[n] * (home[n, 0] + travel * axis[n, 0])  # m_n r_n
        py = masses[n] * (home[n, 1] + travel * axis[n, 1])
        pz = masses[n] * (home[n, 2] + travel * axis[n, 2])
        ux, uy, uz = speed * axis[n, 0], speed * axis[n, 1], speed * axis[n, 2]  # ṙ'_n
        hx += py * uz - pz * uy
        hy += pz * ux - px * uz
        hz += px * uy - py * ux
        sx += px
        sy += py
        sz += pz
        lx += masses[n] * ux
        ly += masses[n] * uy
        lz += masses[n] * uz
    inv_mass = 1.0 / total_mass
    hx -= inv_mass * (sy * lz - sz * ly)
    hy -= inv_mass * (sz * lx - sx * lz)
    hz -= inv_mass * (sx * ly - sy * lx)
    return (inertia_inv[0, 0] * hx + inertia_inv[0, 1] * hy + inertia_inv[0, 2] * hz,
            inertia_inv[1, 0] * hx + inertia_inv[1, 1] * hy + inertia_inv[1, 2] * hz,
            inertia_inv[2, 0] * hx + inertia_inv[2, 1] * hy + inertia_inv[2, 2] * hz)


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """One update: errors, schedule, τ = −K x, mass travels (Eqs. 45–46 generalised), magnetorquer dipole."""
    k_detumble, k_nominal, rate_on, rate_off, sin_half_angle_on, drag_scale, face_areas, total_mass = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7])
    travel, influence, s_min, s_max, max_dipole, r_ib, r_ob, q_ob, scratch = (
        p[8], p[9], p[10], p[11], p[12], p[17], p[18], p[19], p[20])
    n_masses = s_min.shape[0]
    conj = (y[0], -y[1], -y[2], -y[3])
    ox, oy, oz = attitude_in_orbit_frame(y, nav, r_ib, r_ob)  # orbit-frame rate h/|r|², ECI
    dcm_to_quat(r_ob, q_ob)  # q_OB, scalar part ≥ 0
    ox, oy, oz = quat_rotate_xyz(conj, ox, oy, oz)
    cx, cy, cz = _internal_rate(y, p)
    e0, e1, e2 = y[4] + cx - ox, y[5] + cy - oy, y[6] + cz - oz  # ω̄ − R_BI ω_O
    rate = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    sin_half_angle = math.sqrt(q_ob[1] * q_ob[1] + q_ob[2] * q_ob[2] + q_ob[3] * q_ob[3])
    if state[0] == DETUMBLING and rate < rate_on and sin_half_angle < sin_half_angle_on:
        state[0] = ON_STATION
    elif state[0] == ON_STATION and rate > rate_off:
        state[0] = DETUMBLING
    gain = k_nominal if state[0] == ON_STATION else k_detumble
    a0, a1, a2 = 2.0 * q_ob[1], 2.0 * q_ob[2], 2.0 * q_ob[3]
    tx = -(gain[0, 0] * a0 + gain[0, 1] * a1 + gain[0, 2] * a2 + gain[0, 3] * e0 + gain[0, 4] * e1 + gain[0, 5] * e2)
    ty = -(gain[1, 0] * a0 + gain[1, 1] * a1 + gain[1, 2] * a2 + gain[1, 3] * e0 + gain[1, 4] * e1 + gain[1, 5] * e2)
    tz = -(gain[2, 0] * a0 + gain[2, 1] * a1 + gain[2, 2] * a2 + gain[2, 3] * e0 + gain[2, 4] * e1 + gain[2, 5] * e2)
    if state[0] == ON_STATION:
        # integral action on z = ∫α dt (clamped: anti-windup) and feed-forward of the model's bias torque
        k_integral, feedforward, period, limit = p[21], p[22], p[23], p[24]
        state[1] = min(max(state[1] + a0 * period, -limit), limit)
        state[2] = min(max(state[2] + a1 * period, -limit), limit)
        state[3] = min(max(state[3] + a2 * period, -limit), limit)
        z0, z1, z2 = state[1], state[2], state[3]
        tx += feedforward[0] - (k_integral[0, 0] * z0 + k_integral[0, 1] * z1 + k_integral[0, 2] * z2)
        ty += feedforward[1] - (k_integral[1, 0] * z0 + k_integral[1, 1] * z1 + k_integral[1, 2] * z2)
        tz += feedforward[2] - (k_integral[2, 0] * z0 + k_integral[2, 1] * z1 + k_integral[2, 2] * z2)
    else:
        state[1] = state[2] = state[3] = 0.0
    # estimated aerodynamic force in B0: flow along the inertial velocity, projected area of the box
    vx, vy, vz = nav[3], nav[4], nav[5]
    v2 = vx * vx + vy * vy + vz * vz
    vn = math.sqrt(v2)
    fx, fy, fz = quat_rotate_xyz(conj, vx / vn, vy / vn, vz / vn)
    drag = drag_scale * v2 * (face_areas[0] * abs(fx) + face_areas[1] * abs(fy) + face_areas[2] * abs(fz))
    fx, fy, fz = -drag * fx, -drag * fy, -drag * fz
    # Eqs. (45)–(46) generalised (kernels/steering.py): travels minimising the ⟂ F̂ torque error within
    # the limits; the magnetorquers (torques ⟂ B) take the share that makes the rest achievable by the
    # masses and everything the masses leave
    tau, force, field, rest, zero = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    tau[0], tau[1], tau[2] = tx, ty, tz
    force[0], force[1], force[2] = fx, fy, fz
    bx, by, bz = quat_rotate_xyz(conj, nav[6], nav[7], nav[8])
    field[0], field[1], field[2] = bx, by, bz
    steer(tau, force, total_mass, influence, zero, s_min, s_max, COMPLEMENT_PLANE, field, SHARE_FLOOR, travel, rest,
          p[25])
    for n in range(n_masses):
        command[n] = travel[n]
    # the magnetorquers: m = B_B × τ_rest / |B_B|², scaled into the per-rod limit
    rx, ry, rz = rest[0], rest[1], rest[2]
    b2 = bx * bx + by * by + bz * bz
    mx, my, mz = (by * rz - bz * ry) / b2, (bz * rx - bx * rz) / b2, (bx * ry - by * rx) / b2
    largest = max(abs(mx), abs(my), abs(mz))
    shrink = max_dipole / largest if largest > max_dipole else 1.0
    command[n_masses] = shrink * mx
    command[n_masses + 1] = shrink * my
    command[n_masses + 2] = shrink * mz
