"""Controller: adaptive attitude control by centre-of-mass shifting in the line of Chesi, Gong & Romano (2017,
J. Guidance, Control, and Dynamics, "Aerodynamic three-axis attitude stabilization of a spacecraft by
center-of-mass shifting"): the drag scale ρ C_D and the offset of the centre of pressure are estimated on
line by a Lyapunov-based update, the shifting masses take the torque ⟂ the estimated flow and the
magnetorquers (or an ideal roll actuator) the rest. Derivation, gains and measured performance:
docs/controllers.md ("Adaptive control") and ``models/control/adaptive.py``; the equation numbers (A1)–(A13)
are those of that derivation.

Model (body axes B0, SI): F = k f with ``f = −R_BI |v_a| v_a`` (m²/s²; v_a = v − Ω × r relative to the
atmosphere co-rotating at ``earth_rate`` Ω (ECI); Ω = 0: the inertial velocity, the paper's estimate) and
k = ½ ρ C_D A_ref unknown, acting through the torque-wise CoP c = c₀ + δc; with the masses' first moment S
(Eqs. 32, 45)

    τ_aero = k f × (S/M − c₀) − f × (k δc) = k₀ Y θ,   Y = [u, −[f]×],   u = f × (S/M − c₀)      (A1)

θ = (r, η): r = k/k₀ (k₀ = ½ ρ̂ Ĉ_D A_ref, the mean-density estimate), η = r δc (m).

Per update (period T): (A13) the gyro bias b̂ (gyro minus the star tracker's mean rate ω_a over the last
period, low-passed) is removed from the gyro, and the rate low-passed (τ_w ≪ 1/ω_cl); (A2) s = ω_e + λ q_v
with q_OB (scalar part ≥ 0) and ω_e = ω − R_BI ω_O; (A10) first-order filters (α = T/τ_f) of J ω_a,
ω × Jω − τ_c (J = J(s), the inertia at the measured travels) and of the regressor columns u and f give the
prediction error ε = [τ_aero]_f/k₀ − W θ̂; (A11) the composite update
θ̂ ← Π(θ̂ + T Γ (Yᵀ s + ϖ Wᵀ ε)) projected onto the box Θ = [r_min, r_max] × [−η_max, η_max]³ (A8), the
tracking term skipped after an allocation shortfall ⟂ F̂ and, with the instrument (A14), left out of r̂'s
update; (A3) the request

    τ_req = ω × I ω + I ω̇_t − λ I q̇_v − κ I s − k_q q_v,   ω̇_t = −ω × ω_t,   q̇_v = ½ (q₀ ω_e + q_v × ω_e)

realised as k₀ Y(S) θ̂ + τ_c (masses through ``kernels/steering.py`` with F̂ = k₀ r̂ f and the estimated
aerodynamic torque c₀ × F̂ + k₀ η̂ × f; complement τ_c by magnetorquers or the roll actuator); (A12) a
known travel dither for excitation. u is evaluated at the measured travels. (A14) the ratio's prediction term
uses the instrument z = f × (the known dither's lever) instead of u (closed-loop identification: u carries
the masses' response to unmodelled torques); (A15) with magnetorquers the residual dipole μ̂ is estimated
from the prediction error and μ̂ × B fed forward; (A16) the nominal gravity gradient and solar pressure
(kernels/disturbances.py) are removed from the measured torque and fed forward; (A17) the reaction of masses
accelerating on rails that miss the true CoM by δ, (M_h/M) δ × D with D the filtered push of the known dither,
is modelled in ε and δ̂ estimated from it (a second dither tone separates it from r).

Parameters ``p = (inertia, k_q, kappa, lam, centre, drag_scale, total_mass, influence, home_moment, s_min,
s_max, roll_limit, r_ib, r_ob, q_err, scratch, max_dipole, gamma_r, gamma_eta, r_min, r_max, eta_max,
share_floor, period, log_every, earth_rate, weight, alpha, dither, dither_rate, beta, instrument,
dipole_rate, dipole_max, mu, solar_area, steering workspace, I0, M0, m, axis, home, In, rate_alpha, dither_2,
dither_rate_2, gamma_rails, rails_max, host_fraction)``:
``drag_scale`` k₀
(kg/m), ``influence`` (3, N) = [m_n u_n] (kg), ``home_moment`` Σ m_n home_n (kg·m), ``roll_limit`` the
ideal roll actuator's limit (N·m, 0 = none), ``max_dipole`` > 0 (A·m² per rod) replaces it by
magnetorquers; r_ib, r_ob, q_err, scratch (5, max(N, 3)) are scratch; ``weight`` ϖ, ``alpha`` T/τ_f,
``dither`` (m) and ``dither_rate`` (rad/s) of (A12), ``beta`` = T/τ_b of (A13) (0: no gyro-bias estimate),
``instrument`` (1: A14, 0: the gradient of A11), ``dipole_rate`` ρ_μ (1/s, 0: no dipole estimate) and
``dipole_max`` (A·m²) of (A15), ``mu`` (m³/s², 0: no gravity-gradient feed-forward) and ``solar_area`` (m², 0:
no solar-pressure feed-forward; else nav carries p☉ and the shadow margin from :data:`SUN`) of (A16);
``I0, M0, m, axis, home, In`` the controller's nominal mass model (``MassSystem.kernel_arrays``), from which
the inertia about the system CoM at the measured travels J(s) is formed (``kernels/disturbances.py``, the
plants' copy) for the angular momentum and gyroscopic torque of (A10) and the gravity gradient of (A16);
``rate_alpha`` = T/τ_w of the gyro-rate low-pass of (A13) (0: none); (A17) ``dither_2, dither_rate_2`` the
dither's second tone (m, rad/s), ``gamma_rails`` γ_δ (0: no rail-offset estimate), ``rails_max`` the bound of
each component of δ̂ (m) and ``host_fraction`` M_h/M.
State: :data:`HEADER` entries, then the log: every ``log_every``-th update appends (r̂, η̂) after the
update while it has room. Command ``[s_ref (N), τ_act (3)]``.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.disturbances import (dipole_torque, gravity_gradient, solar_pressure_force,
                                            system_inertia_about_com)
from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import dcm_to_quat, quat_rotate_xyz
from shiftmass.kernels.steering import steer_with_complement

HEADER = 49
"""Entries of the controller state before the log: r̂, η̂ (3), update count, the last allocation's shortfall
(1 when the masses or the complement did not deliver the requested torque ⟂ F̂, else 0), then the filter
states of the prediction error (A10): I ω_a (3), ω × I ω − τ_c (3), u (3), f (3), the complement torque
τ_c held since the last update (3), the previous measured attitude q_IB (4) and the gyro-bias estimate b̂
(3, rad/s); the filtered instrument [z]_f (3, A14), the residual-dipole estimate μ̂ (3, A·m², A15) and the
filtered field [B]_f (3, T), the known disturbance torque of the last update (3, N·m, A16), the low-passed
gyro rate [ω]_w (3, rad/s, A13), the rail-offset estimate δ̂ (3, m) and the filtered dither push [P]_f (3, kg·m/s)
of (A17)."""
FILTERS = 6
"""Index of the first filter state."""
INSTRUMENT, DIPOLE, FIELD, KNOWN, RATE = FILTERS + 22, FILTERS + 25, FILTERS + 28, FILTERS + 31, FILTERS + 34
"""Indices of [z]_f (A14), μ̂ (A15), [B]_f, the known disturbance torque (A16) and [ω]_w (A13) in the state."""
RAILS, PUSH = FILTERS + 37, FILTERS + 40
"""Indices of the rail-offset estimate δ̂ (3, m) and of the filtered dither push [P]_f (3, kg·m/s) of (A17)."""
SUN = 9
"""First navigation channel of the solar pressure vector p☉ (3, N/m², ECI), then the shadow margin (m), present
when the solar pressure is fed forward (``simulation/tracks.navigation_track``)."""
SHORTFALL = 1e-3
"""Relative shortfall |P⊥(τ_delivered − τ_req)| / |P⊥ τ_req| above which the next update is skipped."""
LOG_WIDTH = 4
"""Entries per log row: r̂, η̂ (3)."""


@njit(cache=True, error_model="numpy", inline="always")
def _quarter(n, sine, cosine):
    """sin(θ + n π/2) from sin θ and cos θ (the phase of mass ``n`` in the dither, A12)."""
    k = n % 4
    if k == 0:
        return sine
    if k == 1:
        return cosine
    return -sine if k == 2 else -cosine


@njit(cache=True, error_model="numpy", inline="always")
def _tones(t, dither, dither_rate, dither_2, dither_rate_2):
    """Sines and cosines of the dither's two tones at ``t``, times their amplitudes: (a₁ sin θ₁, a₁ cos θ₁,
    a₂ sin θ₂, a₂ cos θ₂), θ_k = ω_k t (A12, A17). Mass n travels Σ_k a_k sin(θ_k + n π/2) at the speed
    Σ_k a_k ω_k cos(θ_k + n π/2)."""
    s1 = c1 = s2 = c2 = 0.0
    if dither > 0.0:
        s1, c1 = dither * math.sin(dither_rate * t), dither * math.cos(dither_rate * t)
    if dither_2 > 0.0:
        s2, c2 = dither_2 * math.sin(dither_rate_2 * t), dither_2 * math.cos(dither_rate_2 * t)
    return s1, c1, s2, c2


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """One update: errors (A2), parameter update with projection (A5)–(A6), requested torque (A3), mass
    travels (Eqs. 45–46 generalised) and the complement along the flow."""
    inertia, k_q, kappa, lam, centre, drag_scale, total_mass = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    influence, home_moment, s_min, s_max, roll_limit, r_ib, r_ob, q_err, scratch, max_dipole = (
        p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14], p[15], p[16])
    gamma_r, gamma_eta, r_min, r_max, eta_max, share_floor, period, log_every, earth_rate = (
        p[17], p[18], p[19], p[20], p[21], p[22], p[23], p[24], p[25])
    weight, alpha, dither, dither_rate, beta, instrument, dipole_rate, dipole_max, mu, solar_area = (
        p[26], p[27], p[28], p[29], p[30], p[31], p[32], p[33], p[34], p[35])
    # J(s): the inertia about the system CoM with the masses at the measured travels (nominal mass model). The
    # estimate measures torque/inertia, so with the inertia at home r̂ carries J(0)/J(s̄) ≈ 1 − m s̄²/J for masses
    # held at s̄ (~1 % at 100 mm on the 25 cm sphere); J̇ω itself is ~5e-11 N·m, negligible
    j00, j01, j02, j11, j12, j22 = system_inertia_about_com(p[37], p[38], p[39], p[40], p[41], p[42], y, 7)
    n_masses = s_min.shape[0]
    conj = (y[0], -y[1], -y[2], -y[3])
    w0, w1, w2 = y[4], y[5], y[6]
    # ω_a: the mean body rate over the last period from the star tracker's attitudes (δq = q_prevᶜ ⊗ q,
    # ω_a = 2 δq_v/T): its noise is independent of the gyro noise that drives the masses through s, so the
    # torque measured from it does not correlate with the noise-driven part of the regressor (the gyro's
    # would bias ρ̂ C_D high)
    if state[4] == 0.0:
        a0, a1, a2 = w0, w1, w2
    else:
        b0, b1, b2, b3 = state[FILTERS + 15], -state[FILTERS + 16], -state[FILTERS + 17], -state[FILTERS + 18]
        c0, c1, c2, c3 = y[0], y[1], y[2], y[3]
        d0 = b0 * c0 - b1 * c1 - b2 * c2 - b3 * c3
        sign = 2.0 / period if d0 >= 0.0 else -2.0 / period
        a0 = sign * (b0 * c1 + b1 * c0 + b2 * c3 - b3 * c2)
        a1 = sign * (b0 * c2 - b1 * c3 + b2 * c0 + b3 * c1)
        a2 = sign * (b0 * c3 + b1 * c2 - b2 * c1 + b3 * c0)
        # (A13) gyro bias b̂: the gyro minus ω_a, low-passed (β = T/τ_b); the controller uses ω − b̂
        state[FILTERS + 19] += beta * (w0 - a0 - state[FILTERS + 19])
        state[FILTERS + 20] += beta * (w1 - a1 - state[FILTERS + 20])
        state[FILTERS + 21] += beta * (w2 - a2 - state[FILTERS + 21])
    for c in range(4):
        state[FILTERS + 15 + c] = y[c]
    w0, w1, w2 = w0 - state[FILTERS + 19], w1 - state[FILTERS + 20], w2 - state[FILTERS + 21]
    # (A13) the rate the law uses is the gyro's, bias removed, low-passed (α_w = T/τ_w, τ_w ≪ 1/ω_cl): its white
    # noise would otherwise move the masses through κ I s by a travel ∝ 1/ρ every period (tens of mm at 400 km)
    rate_alpha = p[43]
    if rate_alpha > 0.0:
        if state[4] == 0.0:
            state[RATE], state[RATE + 1], state[RATE + 2] = w0, w1, w2
        state[RATE] += rate_alpha * (w0 - state[RATE])
        state[RATE + 1] += rate_alpha * (w1 - state[RATE + 1])
        state[RATE + 2] += rate_alpha * (w2 - state[RATE + 2])
        w0, w1, w2 = state[RATE], state[RATE + 1], state[RATE + 2]
    # errors: q_OB (scalar part ≥ 0) and ω_e = ω − ω_t, the composite error s (A2)
    hx, hy, hz = attitude_in_orbit_frame(y, nav, r_ib, r_ob)
    dcm_to_quat(r_ob, q_err)
    q0, q1, q2, q3 = q_err[0], q_err[1], q_err[2], q_err[3]
    tx, ty, tz = quat_rotate_xyz(conj, hx, hy, hz)  # ω_t, body
    ex, ey, ez = w0 - tx, w1 - ty, w2 - tz
    sx, sy, sz = ex + lam * q1, ey + lam * q2, ez + lam * q3
    # f = −R_BI |v_a| v_a (m²/s²): the force per unit drag scale, v_a = v − Ω × r the velocity relative to
    # the co-rotating atmosphere (Ω = 0: the inertial velocity); u = f × (S/M − c₀) at the measured travels (A1)
    wx, wy, wz = earth_rate[0], earth_rate[1], earth_rate[2]
    vx = nav[3] - (wy * nav[2] - wz * nav[1])
    vy = nav[4] - (wz * nav[0] - wx * nav[2])
    vz = nav[5] - (wx * nav[1] - wy * nav[0])
    vn = math.sqrt(vx * vx + vy * vy + vz * vz)
    fx, fy, fz = quat_rotate_xyz(conj, -vn * vx, -vn * vy, -vn * vz)
    inv_mass = 1.0 / total_mass
    lx, ly, lz = home_moment[0], home_moment[1], home_moment[2]
    for n in range(n_masses):
        lx += influence[0, n] * y[7 + n]
        ly += influence[1, n] * y[7 + n]
        lz += influence[2, n] * y[7 + n]
    lx, ly, lz = inv_mass * lx - centre[0], inv_mass * ly - centre[1], inv_mass * lz - centre[2]
    ux, uy, uz = fy * lz - fz * ly, fz * lx - fx * lz, fx * ly - fy * lx
    # (A16) known disturbance torques from the nominal models (kernels/disturbances.py, the plants' copy):
    # gravity gradient of the controller's inertia J(s) at the ephemeris position, solar pressure on the nominal
    # cross-section through the nominal CoP c₀ (the sphere centre), its torque (c₀ − S/M) × F☉ = F☉ × l
    kx = ky = kz = 0.0
    if mu > 0.0:
        rx, ry, rz = quat_rotate_xyz(conj, nav[0], nav[1], nav[2])
        kx, ky, kz = gravity_gradient(rx, ry, rz, j00, j01, j02, j11, j12, j22, mu)
    if solar_area > 0.0 and nav.shape[0] > SUN + 3:  # the Sun channels are there (navigation_track)
        qx, qy, qz = quat_rotate_xyz(conj, nav[SUN], nav[SUN + 1], nav[SUN + 2])
        qx, qy, qz = solar_pressure_force(qx, qy, qz, solar_area, nav[SUN + 3])
        kx, ky, kz = kx + (qy * lz - qz * ly), ky + (qz * lx - qx * lz), kz + (qx * ly - qy * lx)
    state[KNOWN], state[KNOWN + 1], state[KNOWN + 2] = kx, ky, kz
    bx = by = bz = 0.0
    if max_dipole > 0.0:  # magnetorquers: the magnetometer reads the field (nav[6:9] rotated to body)
        bx, by, bz = quat_rotate_xyz(conj, nav[6], nav[7], nav[8])
    # (A14) instrument of the ratio: the lever of the known dither (A12) alone, z = f × Σ m_n a_n δs_n(t)/M;
    # unlike u it does not carry the masses' response to unmodelled torques (closed-loop identification)
    jx = jy = jz = 0.0
    dither_2, dither_rate_2, gamma_rails, rails_max, host_fraction = p[44], p[45], p[46], p[47], p[48]
    s1, c1, s2, c2 = _tones(t, dither, dither_rate, dither_2, dither_rate_2)
    for n in range(n_masses):
        wobble = inv_mass * (_quarter(n, s1, c1) + _quarter(n, s2, c2))
        jx += influence[0, n] * wobble
        jy += influence[1, n] * wobble
        jz += influence[2, n] * wobble
    zx, zy, zz = fy * jz - fz * jy, fz * jx - fx * jz, fx * jy - fy * jx
    # (A10): first-order filters (time constant τ_f, α = T/τ_f) of J ω, of the known torques ω × Jω − τ_c and
    # of the regressor columns u and f; the filtered aerodynamic torque is (Jω − [Jω]_f)/τ_f + [ω × Jω − τ_c]_f
    # (J = J(s); the gyroscopic term ω × Jω of the request (A3) uses it too)
    gyro_x = j00 * w0 + j01 * w1 + j02 * w2
    gyro_y = j01 * w0 + j11 * w1 + j12 * w2
    gyro_z = j02 * w0 + j12 * w1 + j22 * w2
    f0 = FILTERS
    h0 = j00 * a0 + j01 * a1 + j02 * a2
    h1 = j01 * a0 + j11 * a1 + j12 * a2
    h2 = j02 * a0 + j12 * a1 + j22 * a2
    known_x = (w1 * gyro_z - w2 * gyro_y) - state[f0 + 12] - kx
    known_y = (w2 * gyro_x - w0 * gyro_z) - state[f0 + 13] - ky
    known_z = (w0 * gyro_y - w1 * gyro_x) - state[f0 + 14] - kz
    if state[4] == 0.0:
        state[f0], state[f0 + 1], state[f0 + 2] = h0, h1, h2
    signal = (h0, h1, h2, known_x, known_y, known_z, ux, uy, uz, fx, fy, fz)
    for c in range(12):
        state[f0 + c] += alpha * (signal[c] - state[f0 + c])
    # the same filters of the instrument z (A14) and of the measured field B (A15)
    if state[4] == 0.0:
        state[INSTRUMENT], state[INSTRUMENT + 1], state[INSTRUMENT + 2] = zx, zy, zz
        state[FIELD], state[FIELD + 1], state[FIELD + 2] = bx, by, bz
    extra = (zx, zy, zz, bx, by, bz)
    for c in range(3):
        state[INSTRUMENT + c] += alpha * (extra[c] - state[INSTRUMENT + c])
        state[FIELD + c] += alpha * (extra[3 + c] - state[FIELD + c])
    if instrument > 0.0:
        izx, izy, izz = state[INSTRUMENT], state[INSTRUMENT + 1], state[INSTRUMENT + 2]
    else:
        izx, izy, izz = state[f0 + 6], state[f0 + 7], state[f0 + 8]
    bfx, bfy, bfz = state[FIELD], state[FIELD + 1], state[FIELD + 2]
    # (A17) the dither's push P = Σ m_n a_n ḋ_n(t) (from the known dither's rate), filtered like J ω so that
    # D = (P − [P]_f)/τ_f is the filtered Ṗ = M × the acceleration of the system CoM the rails' reaction follows
    qpx = qpy = qpz = 0.0
    for n in range(n_masses):
        speed = dither_rate * _quarter(n, c1, -s1) + dither_rate_2 * _quarter(n, c2, -s2)
        qpx += influence[0, n] * speed
        qpy += influence[1, n] * speed
        qpz += influence[2, n] * speed
    if state[4] == 0.0:
        state[PUSH], state[PUSH + 1], state[PUSH + 2] = qpx, qpy, qpz
    state[PUSH] += alpha * (qpx - state[PUSH])
    state[PUSH + 1] += alpha * (qpy - state[PUSH + 1])
    state[PUSH + 2] += alpha * (qpz - state[PUSH + 2])
    dpx, dpy, dpz = dipole_torque(state[DIPOLE], state[DIPOLE + 1], state[DIPOLE + 2], bfx, bfy, bfz)
    rate = alpha / period  # 1/τ_f
    measured_x = (h0 - state[f0]) * rate + state[f0 + 3]
    measured_y = (h1 - state[f0 + 1]) * rate + state[f0 + 4]
    measured_z = (h2 - state[f0 + 2]) * rate + state[f0 + 5]
    # prediction error ε = [τ_aero]_f / k₀ − W θ̂ with W = [[u]_f, −[[f]_f]×]
    ufx, ufy, ufz, ffx, ffy, ffz = (state[f0 + 6], state[f0 + 7], state[f0 + 8], state[f0 + 9], state[f0 + 10],
                                    state[f0 + 11])
    ratio, e0, e1, e2 = state[0], state[1], state[2], state[3]
    px = (measured_x - dpx) / drag_scale - (ratio * ufx - (ffy * e2 - ffz * e1))
    py = (measured_y - dpy) / drag_scale - (ratio * ufy - (ffz * e0 - ffx * e2))
    pz = (measured_z - dpz) / drag_scale - (ratio * ufz - (ffx * e1 - ffy * e0))
    # (A17) the reaction of masses accelerating on rails that miss the true CoM by δ: the host's momentum misses
    # −(M_h/M) δ × P, so the measured torque carries (M_h/M) δ × D; the rail offset δ̂ is estimated by the
    # normalised gradient of ½|ε|² with the known D (δ along the flow looks like a ρ C_D change at one dither
    # frequency; the dither's second tone separates them: the reaction grows with ω², the lever torque does not)
    dqx, dqy, dqz = ((qpx - state[PUSH]) * rate, (qpy - state[PUSH + 1]) * rate, (qpz - state[PUSH + 2]) * rate)
    reaction = host_fraction / drag_scale
    ox, oy, oz = state[RAILS], state[RAILS + 1], state[RAILS + 2]
    px -= reaction * (oy * dqz - oz * dqy)
    py -= reaction * (oz * dqx - ox * dqz)
    pz -= reaction * (ox * dqy - oy * dqx)
    if gamma_rails > 0.0:
        g = period * gamma_rails * reaction
        grads = (dqy * pz - dqz * py, dqz * px - dqx * pz, dqx * py - dqy * px)
        for c in range(3):
            state[RAILS + c] = min(max(state[RAILS + c] + g * grads[c], -rails_max), rails_max)
    b2 = bfx * bfx + bfy * bfy + bfz * bfz
    if dipole_rate > 0.0 and b2 > 0.0:
        # (A15) residual dipole μ̂: normalised gradient of ½|ε_τ|² (ε_τ = k₀ ε, the torque error; μ̃ × [B]_f
        # its dipole part): dμ̂/dt = ρ_μ [B]_f × ε_τ / |[B]_f|², projected onto |μ̂_i| ≤ μ_max
        g = period * dipole_rate * drag_scale / b2
        grads = (bfy * pz - bfz * py, bfz * px - bfx * pz, bfx * py - bfy * px)
        for c in range(3):
            state[DIPOLE + c] = min(max(state[DIPOLE + c] + g * grads[c], -dipole_max), dipole_max)
    # (A11): composite update Γ (Yᵀ s + ϖ Wᵀ ε), projected onto the box of physical values (ρ C_D > 0); the
    # tracking term Yᵀ s is skipped after an allocation that fell short of the request ⟂ F̂ (saturated masses
    # or complement): the error it leaves in s is not a parameter error (an unmet request looks like a
    # smaller ρ C_D); the prediction term sees the torque that was applied and stays
    # With the instrument (A14) r̂ follows the prediction term alone: its tracking term u · s is biased by anything
    # that makes s correlate with u (the masses correcting an unmodelled torque, the gyro low-pass's lag of A13:
    # −2.5 % on the exact model), the instrument is not
    track = 1.0 if state[5] == 0.0 else 0.0
    grad_r = (0.0 if instrument > 0.0 else track * (ux * sx + uy * sy + uz * sz)) + weight * (
        izx * px + izy * py + izz * pz)
    grad_0 = track * (fy * sz - fz * sy) + weight * (ffy * pz - ffz * py)
    grad_1 = track * (fz * sx - fx * sz) + weight * (ffz * px - ffx * pz)
    grad_2 = track * (fx * sy - fy * sx) + weight * (ffx * py - ffy * px)
    state[0] = min(max(ratio + period * gamma_r * grad_r, r_min), r_max)
    state[1] = min(max(e0 + period * gamma_eta * grad_0, -eta_max), eta_max)
    state[2] = min(max(e1 + period * gamma_eta * grad_1, -eta_max), eta_max)
    state[3] = min(max(e2 + period * gamma_eta * grad_2, -eta_max), eta_max)
    ratio, e0, e1, e2 = state[0], state[1], state[2], state[3]
    updates = int(state[4])
    state[4] += 1.0
    if updates % log_every == 0:
        row = HEADER + LOG_WIDTH * (updates // log_every)
        if row + LOG_WIDTH <= state.shape[0]:
            for c in range(LOG_WIDTH):
                state[row + c] = state[c]
    # the estimated force F̂ = k₀ r̂ f and the estimated aerodynamic torque c₀ × F̂ + k₀ η̂ × f (A1)
    scale = drag_scale * ratio
    gx, gy, gz = scale * fx, scale * fy, scale * fz
    ax = centre[1] * gz - centre[2] * gy + drag_scale * (e1 * fz - e2 * fy)
    ay = centre[2] * gx - centre[0] * gz + drag_scale * (e2 * fx - e0 * fz)
    az = centre[0] * gy - centre[1] * gx + drag_scale * (e0 * fy - e1 * fx)
    # plus the estimated residual-dipole torque μ̂ × B (A15), fed forward with the aerodynamic one
    mx, my, mz = dipole_torque(state[DIPOLE], state[DIPOLE + 1], state[DIPOLE + 2], bx, by, bz)
    ax, ay, az = ax + mx + kx, ay + my + ky, az + mz + kz  # and the known disturbances (A16)
    # (A3): τ_req = ω × Iω + I ω̇_t − λ I q̇_v − κ I s − k_q q_v, with ω̇_t = −ω × ω_t
    dx = -(w1 * tz - w2 * ty)
    dy = -(w2 * tx - w0 * tz)
    dz = -(w0 * ty - w1 * tx)
    half = 0.5 * lam
    dx -= half * (q0 * ex + q2 * ez - q3 * ey) + kappa * sx
    dy -= half * (q0 * ey + q3 * ex - q1 * ez) + kappa * sy
    dz -= half * (q0 * ez + q1 * ey - q2 * ex) + kappa * sz
    tau, force, axis, rest, travel = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    tau[0] = inertia[0, 0] * dx + inertia[0, 1] * dy + inertia[0, 2] * dz + (w1 * gyro_z - w2 * gyro_y) - k_q * q1 - ax
    tau[1] = inertia[1, 0] * dx + inertia[1, 1] * dy + inertia[1, 2] * dz + (w2 * gyro_x - w0 * gyro_z) - k_q * q2 - ay
    tau[2] = inertia[2, 0] * dx + inertia[2, 1] * dy + inertia[2, 2] * dz + (w0 * gyro_y - w1 * gyro_x) - k_q * q3 - az
    force[0], force[1], force[2] = gx, gy, gz
    # masses for the torque ⟂ F̂ (kernels/steering.py); the complement for the rest
    steer_with_complement(tau, force, total_mass, influence, home_moment, s_min, s_max, share_floor, roll_limit,
                          max_dipole, bx, by, bz, False, axis, travel[:n_masses], rest, command, n_masses, p[36])
    # (A12) excitation: a known travel dither (mass n: phase n π/2) well above the loop bandwidth makes ρ C_D
    # observable on station, where the masses otherwise just hold the CoM on the flow line through the CoP
    # (there any ρ C_D gives zero torque); the regressor sees it through the measured travels
    for n in range(n_masses):
        command[n] = min(max(travel[n] + _quarter(n, s1, c1) + _quarter(n, s2, c2), s_min[n]), s_max[n])
    # shortfall ⟂ F̂: the request τ_req (= tau + τ̂_aero) minus the masses' torque (tau − rest) and the
    # complement's command, projected off the flow
    f2 = gx * gx + gy * gy + gz * gz
    mx, my, mz = rest[0] - command[n_masses], rest[1] - command[n_masses + 1], rest[2] - command[n_masses + 2]
    px, py, pz = tau[0] + ax, tau[1] + ay, tau[2] + az
    if f2 > 0.0:
        along = (mx * gx + my * gy + mz * gz) / f2
        mx, my, mz = mx - along * gx, my - along * gy, mz - along * gz
        along = (px * gx + py * gy + pz * gz) / f2
        px, py, pz = px - along * gx, py - along * gy, pz - along * gz
    short = mx * mx + my * my + mz * mz
    state[5] = 1.0 if short > SHORTFALL * SHORTFALL * (px * px + py * py + pz * pz) else 0.0
    for c in range(3):
        state[FILTERS + 12 + c] = command[n_masses + c]  # τ_c held until the next update
