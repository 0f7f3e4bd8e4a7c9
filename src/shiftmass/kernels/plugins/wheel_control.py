"""Controller: three reaction wheels hold the orbit frame; their momentum is managed by the shifting masses
(aerodynamic torque of a CoM bias) and/or by magnetorquers (cross-product law), for the plants of
``kernels/plugins/reaction_wheels.py`` (state ``[q_IB, ω, s (N), ṡ (N), h_w (3)]``).

Attitude (fast loop, every update). Quaternion feedback with feedback linearisation (as Eq. 43, the wheels
being the torquer): the body torque wanted is τ_PD = −k_p I q_e − k_d I ω_e (q_e the vector part of q_OB,
ω_e = ω − R_BI ω_O), and since the body feels −τ_w − ω × h_w (plant docstring) the wheels are commanded

    τ_w = −τ_PD − ω × (I ω + h_w) + τ̂_aero + m × B_B,

τ̂_aero the estimated aerodynamic torque about the system CoM at the measured travels, centre × F̂ +
F̂ × S / M_tot (Eq. 45), and m × B_B the torque of the commanded magnetorquer dipole with the magnetometer
field: the wheels take both up, so moving the masses or unloading does not disturb the pointing.

Integral action (``ki`` > 0): τ_PD gains the term −k_i I ∫q_e dt, the integral of the attitude error
updated once per controller period T (∫ ← ∫ + T q_e before the command), so a constant disturbance torque
leaves no steady attitude error. Linearised per axis (q_e ≈ θ/2, the gyroscopic terms cancelled):
θ̈ + k_d θ̇ + (k_p/2) θ + (k_i/2) ∫θ dt = τ_d/I, stable for k_i < k_d k_p (Routh–Hurwitz); without it
the steady error is q_e = τ_d/(I k_p). Anti-windup (``anti_windup`` > 0, conditional integration per
axis): an axis does not integrate when its wheel-torque command would leave ±τ_max, or when its wheel is at
the speed limit |h_w| ≥ h_max and the command drives it further, and the integration would push that way.

Momentum management (the slow loop). Wanted external torque τ_u = −k_u h_w.

* Masses (``use_masses``): the travels deliver the aerodynamic torque F̂ × (S₀ + G s)/M_tot = τ_u − centre × F̂
  in the least-squares sense ⟂ F̂ within the travel limits (``kernels/steering.py``, no complement), i.e. the
  CoM is biased so the aerodynamic torque opposes the stored momentum, as active mass translators do with
  solar pressure. The component of τ_u along the flow (≈ roll) cannot be produced, and is not handed to
  the magnetorquers: on station the body turns once per orbit about the orbit normal, so momentum stored
  about roll is inertially fixed and appears about yaw a quarter orbit later (ḣ_w = τ_ext − ω × h_w with
  ω ≈ −n j), where the masses unload it. With h = (h_x, h_z) in the orbit plane and a constant roll
  disturbance τ_x, ḣ_x = τ_x + n h_z, ḣ_z = −n h_x − k_u h_z: poles with real part −k_u/2 (k_u < 2n),
  steady h_z = −τ_x/n. Bounded as long as the masses' authority D δ_max exceeds the disturbance torques;
  where it does not (density falls with altitude) the magnetorquer fallback below takes over.
* Masses locked (``use_masses`` = 0): the travels are held at home.
* Magnetorquers (``max_dipole`` > 0): unloading with hysteresis on the largest wheel-momentum fraction
  max_n |h_n|/h_max,n — switched on above ``on_fraction`` and off below ``off_fraction`` (``state[0]`` = 1
  while unloading) — with the cross-product law m = k_m (h_w × B_B)/|B_B|², whose torque m × B_B =
  −k_m h_w⊥B opposes the momentum ⟂ B, scaled into the per-rod limit. ``dipole_output``: the command is the
  dipole (box plant); else its torque m × B_B with the magnetometer field (sphere plant, ideal torque input).
  With ``on_fraction`` = 0 the magnetorquers unload continuously.

Parameters ``p = (inertia (3, 3), kp, kd, centre (3,), drag_scale, sphere_area, face_areas (3,), total_mass,
influence (3, N), home_moment (3,), s_min, s_max, h_max (3,), tau_max (3,), use_masses, k_u, max_dipole, k_m,
on_fraction, off_fraction, dipole_output, r_ib, r_ob, q_err, scratch (5, max(N, 3)), ki, anti_windup,
period, steering workspace (``steering.workspace``))``: drag_scale =
½ ρ̂ Ĉ_D (kg/m³); the projected area is ``sphere_area`` (m², > 0: a sphere) or Σ_a A_a |f_a| with the box
``face_areas`` (as the magnetic LQR); rates in rad/s, gains k_u, k_m in 1/s; r_ib … scratch are scratch;
k_i (1/s³), anti_windup (1: on) and the controller period T (s).
State ``[unloading, ∫q_e dt (3)]``. Command ``[s_ref (N), actuator (3), τ_w (3)]``.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import dcm_to_quat, quat_rotate_xyz
from shiftmass.kernels.steering import COMPLEMENT_NONE, SHARE_FLOOR, steer


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """One update: wheel torques for the attitude, mass travels and magnetorquer dipole for the momentum."""
    inertia, kp, kd, centre, drag_scale, sphere_area, face_areas, total_mass = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7])
    influence, home_moment, s_min, s_max, h_max, tau_max = p[8], p[9], p[10], p[11], p[12], p[13]
    use_masses, k_u, max_dipole, k_m, on_fraction, off_fraction, dipole_output = (
        p[14], p[15], p[16], p[17], p[18], p[19], p[20])
    r_ib, r_ob, q_err, scratch = p[21], p[22], p[23], p[24]
    n_masses = s_min.shape[0]
    first_h = 7 + 2 * n_masses
    conj = (y[0], -y[1], -y[2], -y[3])
    w0, w1, w2 = y[4], y[5], y[6]
    h0, h1, h2 = y[first_h], y[first_h + 1], y[first_h + 2]
    # attitude and rate errors relative to the orbit frame
    ox, oy, oz = attitude_in_orbit_frame(y, nav, r_ib, r_ob)
    dcm_to_quat(r_ob, q_err)
    ox, oy, oz = quat_rotate_xyz(conj, ox, oy, oz)
    ex, ey, ez = w0 - ox, w1 - oy, w2 - oz
    # estimated aerodynamic force (body): flow along the inertial velocity
    vx, vy, vz = nav[3], nav[4], nav[5]
    v2 = vx * vx + vy * vy + vz * vz
    vn = math.sqrt(v2)
    fx, fy, fz = quat_rotate_xyz(conj, vx / vn, vy / vn, vz / vn)
    area = sphere_area
    if area <= 0.0:
        area = face_areas[0] * abs(fx) + face_areas[1] * abs(fy) + face_areas[2] * abs(fz)
    drag = drag_scale * v2 * area
    fx, fy, fz = -drag * fx, -drag * fy, -drag * fz
    # estimated aerodynamic torque about the system CoM at the measured travels: centre × F̂ + F̂ × S/M (Eq. 45)
    sx, sy, sz = home_moment[0], home_moment[1], home_moment[2]
    for n in range(n_masses):
        sx += influence[0, n] * y[7 + n]
        sy += influence[1, n] * y[7 + n]
        sz += influence[2, n] * y[7 + n]
    inv_mass = 1.0 / total_mass
    ax = centre[1] * fz - centre[2] * fy + inv_mass * (fy * sz - fz * sy)
    ay = centre[2] * fx - centre[0] * fz + inv_mass * (fz * sx - fx * sz)
    az = centre[0] * fy - centre[1] * fx + inv_mass * (fx * sy - fy * sx)
    # momentum management by the masses: aerodynamic torque F̂ × S/M = −k_u h_w − centre × F̂ (⟂ F̂ part)
    tau, force, axis, rest, travel = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    if use_masses > 0.0:
        tau[0] = -k_u * h0 - (centre[1] * fz - centre[2] * fy)
        tau[1] = -k_u * h1 - (centre[2] * fx - centre[0] * fz)
        tau[2] = -k_u * h2 - (centre[0] * fy - centre[1] * fx)
        force[0], force[1], force[2] = fx, fy, fz
        axis[0], axis[1], axis[2] = 1.0, 0.0, 0.0
        steer(tau, force, total_mass, influence, home_moment, s_min, s_max, COMPLEMENT_NONE, axis, SHARE_FLOOR,
              travel[:n_masses], rest, p[28])
        for n in range(n_masses):
            command[n] = travel[n]
    else:
        for n in range(n_masses):
            command[n] = min(max(0.0, s_min[n]), s_max[n])
    # momentum management by the magnetorquers: hysteresis on the largest momentum fraction
    fraction = max(abs(h0) / h_max[0], abs(h1) / h_max[1], abs(h2) / h_max[2])
    if max_dipole > 0.0:
        if state[0] == 0.0 and fraction > on_fraction:
            state[0] = 1.0
        elif state[0] == 1.0 and fraction < off_fraction and on_fraction > 0.0:
            state[0] = 0.0
    mx = my = mz = 0.0
    bx, by, bz = quat_rotate_xyz(conj, nav[6], nav[7], nav[8])
    if state[0] == 1.0:
        b2 = bx * bx + by * by + bz * bz
        mx = k_m * (h1 * bz - h2 * by) / b2  # m = k_m (h_w × B_B)/|B_B|²: m × B_B = −k_m h_w⊥B
        my = k_m * (h2 * bx - h0 * bz) / b2
        mz = k_m * (h0 * by - h1 * bx) / b2
        largest = max(abs(mx), abs(my), abs(mz))
        shrink = max_dipole / largest if largest > max_dipole else 1.0
        mx, my, mz = shrink * mx, shrink * my, shrink * mz
    qx, qy, qz = my * bz - mz * by, mz * bx - mx * bz, mx * by - my * bx  # m × B_B
    if dipole_output > 0.0:
        command[n_masses], command[n_masses + 1], command[n_masses + 2] = mx, my, mz
    else:
        command[n_masses], command[n_masses + 1], command[n_masses + 2] = qx, qy, qz
    # wheels: τ_w = −τ_PD − ω × (I ω + h_w) + τ̂_aero, and they also take up the magnetorquers' torque m × B_B
    # (that is how the momentum is unloaded); clipped to the torque limit
    gx = inertia[0, 0] * w0 + inertia[0, 1] * w1 + inertia[0, 2] * w2 + h0
    gy = inertia[1, 0] * w0 + inertia[1, 1] * w1 + inertia[1, 2] * w2 + h1
    gz = inertia[2, 0] * w0 + inertia[2, 1] * w1 + inertia[2, 2] * w2 + h2
    gyro = (w1 * gz - w2 * gy, w2 * gx - w0 * gz, w0 * gy - w1 * gx)
    aero, torquers = (ax, ay, az), (qx, qy, qz)
    px, py, pz = kp * q_err[1] + kd * ex, kp * q_err[2] + kd * ey, kp * q_err[3] + kd * ez  # Eq. (43), gains Eq. (44)
    ki = p[25]  # the integral term: + k_i ∫q_e dt
    if ki > 0.0:
        integrate_attitude_error(inertia, ki, p[26], p[27], q_err, px, py, pz, gyro, aero, torquers, h_max,
                                 tau_max, (h0, h1, h2), state)
        px, py, pz = px + ki * state[1], py + ki * state[2], pz + ki * state[3]
    cx, cy, cz = _body_command(inertia, px, py, pz, gyro, aero, torquers)
    command[n_masses + 3] = min(max(cx, -tau_max[0]), tau_max[0])
    command[n_masses + 4] = min(max(cy, -tau_max[1]), tau_max[1])
    command[n_masses + 5] = min(max(cz, -tau_max[2]), tau_max[2])


@njit(cache=True, error_model="numpy", inline="always")
def _body_command(inertia, px, py, pz, gyro, aero, torquers):
    """Unclipped wheel-torque command I p − ω × (I ω + h_w) + τ̂_aero + m × B_B (N·m): the feedback p (1/s²)
    through the inertia, the gyroscopic term ``gyro`` = ω × (I ω + h_w), the aerodynamic estimate and the
    magnetorquers' torque (3-tuples)."""
    return (inertia[0, 0] * px + inertia[0, 1] * py + inertia[0, 2] * pz - gyro[0] + aero[0] + torquers[0],
            inertia[1, 0] * px + inertia[1, 1] * py + inertia[1, 2] * pz - gyro[1] + aero[1] + torquers[1],
            inertia[2, 0] * px + inertia[2, 1] * py + inertia[2, 2] * pz - gyro[2] + aero[2] + torquers[2])


@njit(cache=True, error_model="numpy", inline="always")
def integrate_attitude_error(inertia, ki, anti_windup, period, q_err, px, py, pz, gyro, aero, torquers, h_max,
                             tau_max, momentum, state):
    """∫q_e dt (``state[1:4]``) ← ∫ + T q_e, axis by axis unless (``anti_windup``) the wheel-torque command
    with the new integral would leave ±τ_max, or drive a wheel at its speed limit further, in the direction
    the integration pushes it (conditional integration)."""
    step_x, step_y, step_z = period * q_err[1], period * q_err[2], period * q_err[3]
    if anti_windup > 0.0:
        old = _body_command(inertia, px + ki * state[1], py + ki * state[2], pz + ki * state[3], gyro, aero,
                            torquers)
        zero = (0.0, 0.0, 0.0)
        push = _body_command(inertia, ki * step_x, ki * step_y, ki * step_z, zero, zero, zero)
        for c in range(3):
            wanted = old[c] + push[c]
            saturated = abs(wanted) > tau_max[c] or (momentum[c] >= h_max[c] and wanted > 0.0) or (
                momentum[c] <= -h_max[c] and wanted < 0.0)
            if saturated and push[c] * wanted > 0.0:
                if c == 0:
                    step_x = 0.0
                elif c == 1:
                    step_y = 0.0
                else:
                    step_z = 0.0
    state[1] += step_x
    state[2] += step_y
    state[3] += step_z
