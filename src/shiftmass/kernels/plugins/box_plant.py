"""Plant: rigid flat-faced (box) host carrying N masses sliding along fixed body axes, with in-loop Sentman
panel aerodynamics (Eqs. 21–27 per face), gravity-gradient torque and magnetorquers.

State ``y = [q_IB (4), ω (3), s (N), ṡ (N)]`` (the slider state of ``kernels/multibody.py``, Eq. 17);
input ``u = [s̈ (N), m (3)]`` with m the magnetorquer dipole (A·m², B0).

Truth channels ``env`` (built by ``simulation/cubesat.py``; everything attitude-independent is precomputed
on the environment grid):

=========  =====================  ====================================================================
index      channel                meaning
=========  =====================  ====================================================================
0:3        v_rel                  spacecraft velocity relative to the air, ECI (m/s)
3          q                      dynamic pressure ½ ρ |v_rel|² (Pa)
4:7        r                      geocentric position, ECI (m)
7:10       B                      geomagnetic field, ECI (T)
10:13      p☉                     solar pressure vector P☉ (1 AU/d)² C_R ŝ, ECI (N/m²; 0 when off)
13         shadow margin          signed distance from the shadow cylinder (m, < 0 in eclipse)
14 + k     s_k                    Sentman speed ratio of mixture term k (K terms)
14 + K + k (v_r/v_∞)_k            re-emission speed ratio of term k (Eq. 28)
14 + 2K +k w_k                    mass fraction of term k (Σ w_k = 1)
=========  =====================  ====================================================================

K = (len(env) − 14)/3: the species present in the atmosphere (mass-weighted mixture) or one term (mean
molar mass). Per derivative the flow direction i_F = R_BI v_rel/|v_rel| is formed in body axes and every
face gets the Sentman load of its incidence γ = i_F·n at its centroid (the load of
``kernels.sentman.panel_loads``, reading the mixture terms straight from the channels),
so force and torque about the host CoM follow the attitude. Gravity gradient: 3μ/|r|⁵ r_B × (I_c r_B) with
I_c the inertia of the whole system about the system CoM at the current travels; to first order in
size/|r| the net tidal force vanishes, so this torque holds about the host CoM too and no force is added.
Magnetorquers: τ = m × B_B (a couple); a residual dipole adds m_res × B_B. Solar radiation: cannon-ball
force −p☉ A_p with the lit projected area A_p, acting at the box centre (for an absorbing box, C_R = 1, the
torque of the per-face loads about the centre vanishes exactly, since every face has A_f L_f = volume).
The disturbance physics is ``kernels/disturbances.py``.

Parameters ``p = (I0, M0, m, axis, home, In, mu, s_min, s_max, omega_max, rva, spin, tau, force, r_ib,
r_ob, normals, areas, centroids, dipole, centre)``: entries 0–5 and 7–15 have the layout of ``sphere_plant`` (so its
``post_step`` is reused); ``mu`` the gravitational parameter (m³/s², 0 disables the gravity gradient);
``normals`` (F, 3), ``areas`` (F,), ``centroids`` (F, 3, m from the host CoM) the faces in B0; ``dipole``
the residual dipole (A·m², B0); ``centre`` the box centre (m, B0); rva … r_ob are scratch.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels import disturbances
from shiftmass.kernels.disturbances import system_inertia_about_com
from shiftmass.kernels.multibody import slider_derivative
from shiftmass.kernels.plugins import sphere_plant
from shiftmass.kernels.plugins.sphere_plant import record_state
from shiftmass.kernels.rotations import quat_rotate_xyz
from shiftmass.kernels.sentman import panel_loads

V_REL, DYNAMIC_PRESSURE, POSITION, FIELD, SOLAR, SHADOW, TERMS = 0, 3, 4, 7, 10, 13, 14
"""First index of each truth channel (see the table above)."""

post_step = sphere_plant.post_step
"""Renormalise q; status 2 for |ω| > omega_max or travel beyond the limits (shared parameter layout)."""


@njit(cache=True, error_model="numpy", inline="always")
def aero_load(y, env, p):
    """Sentman panel force (N, into ``p[13]``) and torque about the host CoM (N·m, into ``p[12]``), B0."""
    tau, force, normals, areas, centroids = p[12], p[13], p[16], p[17], p[18]
    n_terms = (env.shape[0] - TERMS) // 3
    vx, vy, vz = quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), env[V_REL], env[V_REL + 1], env[V_REL + 2])
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    ix, iy, iz = vx / speed, vy / speed, vz / speed  # i_F in B0
    fx, fy, fz, tx, ty, tz = panel_loads(  # Eqs. (21)-(27), centroids relative to the host CoM
        ix, iy, iz, normals, areas, centroids, 0.0, 0.0, 0.0, env[DYNAMIC_PRESSURE],
        env, TERMS, env, TERMS + n_terms, env, TERMS + 2 * n_terms, n_terms)
    force[0], force[1], force[2] = fx, fy, fz
    tau[0], tau[1], tau[2] = tx, ty, tz


@njit(cache=True, error_model="numpy", inline="always")
def gravity_gradient(y, env, p):
    """Gravity-gradient torque 3μ/|r|⁵ r_B × (I_c r_B) (N·m, B0) with I_c about the system CoM; 3-tuple
    (``kernels/disturbances.py``)."""
    rx, ry, rz = quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), env[POSITION], env[POSITION + 1], env[POSITION + 2])
    a00, a01, a02, a11, a12, a22 = system_inertia_about_com(p[0], p[1], p[2], p[3], p[4], p[5], y, 7)
    return disturbances.gravity_gradient(rx, ry, rz, a00, a01, a02, a11, a12, a22, p[6])


@njit(cache=True, error_model="numpy", inline="always")
def environment_torque(y, env, p):
    """Residual dipole m_res × B_B and the torque of the cannon-ball solar force −p☉ A_p through the box
    centre (A_p the lit projected area Σ A_f max(0, n_f·ŝ)); (torque 3-tuple, force 3-tuple), B0."""
    normals, areas, dipole, centre = p[16], p[17], p[19], p[20]
    conj = (y[0], -y[1], -y[2], -y[3])
    bx, by, bz = quat_rotate_xyz(conj, env[FIELD], env[FIELD + 1], env[FIELD + 2])
    tx, ty, tz = disturbances.dipole_torque(dipole[0], dipole[1], dipole[2], bx, by, bz)
    px, py, pz = quat_rotate_xyz(conj, env[SOLAR], env[SOLAR + 1], env[SOLAR + 2])
    norm = math.sqrt(px * px + py * py + pz * pz)
    area = 0.0
    if norm > 0.0:
        for f in range(areas.shape[0]):
            cos = (normals[f, 0] * px + normals[f, 1] * py + normals[f, 2] * pz) / norm
            if cos > 0.0:
                area += areas[f] * cos
    sx, sy, sz = disturbances.solar_pressure_force(px, py, pz, area, env[SHADOW])
    tx += centre[1] * sz - centre[2] * sy
    ty += centre[2] * sx - centre[0] * sz
    tz += centre[0] * sy - centre[1] * sx
    return tx, ty, tz, sx, sy, sz


@njit(cache=True, error_model="numpy", inline="always")
def magnetic_torque(y, u, env, p):
    """Magnetorquer torque m × B_B (N·m, B0) of the held dipole m = u[N:N+3] (A·m²); 3-tuple."""
    n_masses = p[2].shape[0]
    bx, by, bz = quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), env[FIELD], env[FIELD + 1], env[FIELD + 2])
    mx, my, mz = u[n_masses], u[n_masses + 1], u[n_masses + 2]
    return my * bz - mz * by, mz * bx - mx * bz, mx * by - my * bx


@njit(cache=True, error_model="numpy")
def derivative(t, y, u, env, p, dy):
    """ẏ (Eq. 17) under the panel aerodynamic force and torque, gravity gradient and magnetorquers."""
    aero_load(y, env, p)
    loaded_derivative(y, u, env, p, dy)


@njit(cache=True, error_model="numpy", inline="always")
def loaded_derivative(y, u, env, p, dy):
    """ẏ (Eq. 17) once the aerodynamic torque and force are in ``p[12]``/``p[13]``: adds gravity gradient,
    magnetorquers and the environment disturbances (shared by the box and mesh plants). Inlined into the plants'
    derivatives: called as a compiled function it cost ≈ 490 ns per call in handing over the parameter tuple
    (≈ 28 arrays) against ≈ 80 ns of work; it never allocates (the closed loop and the mesh plant are compiled with
    ``_nrt=False``)."""
    I0, M0, m, axis, home, In = p[0], p[1], p[2], p[3], p[4], p[5]
    rva, spin, tau, force = p[10], p[11], p[12], p[13]
    gx, gy, gz = gravity_gradient(y, env, p)
    mx, my, mz = magnetic_torque(y, u, env, p)
    ex, ey, ez, sx, sy, sz = environment_torque(y, env, p)
    tau[0] += gx + mx + ex
    tau[1] += gy + my + ey
    tau[2] += gz + mz + ez
    force[0] += sx
    force[1] += sy
    force[2] += sz
    slider_derivative(y, u, tau, force, I0, M0, m, axis, home, In, rva, spin, dy)


@njit(cache=True, error_model="numpy")
def record(t, y, u, env, nav, p, row):
    """Output row: Euler 3-2-1 of B0 relative to the orbit frame (3, rad), ω (3, rad/s), s (N, m), ṡ (N, m/s),
    magnetorquer torque (3, N·m), aerodynamic torque about the host CoM (3, N·m)."""
    n_masses = p[2].shape[0]
    tau, r_ib, r_ob = p[12], p[14], p[15]
    base = record_state(y, nav, n_masses, r_ib, r_ob, row)
    row[base], row[base + 1], row[base + 2] = magnetic_torque(y, u, env, p)
    aero_load(y, env, p)
    for c in range(3):
        row[base + 3 + c] = tau[c]
