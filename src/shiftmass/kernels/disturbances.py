"""Disturbance torques other than aerodynamics (paper, Introduction: gravity gradient, residual magnetic
dipole, solar radiation pressure) for compiled loops: the one copy of this physics. The sphere, yaw and box
plants call these; ``models/environment/disturbances.py`` wraps them for arrays. SI, body (B0) components.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy", inline="always")
def system_inertia_about_com(I0, M0, m, axis, home, In, y, first):
    """Inertia of host + masses about the system CoM (kg·m², B0) with the travels ``y[first + n]``: the
    host's I0 about its CoM (the B0 origin) plus each mass's own and m_n [r_n×]ᵀ[r_n×], transferred to the
    system CoM c = S/M_tot (S = Σ m_n r_n): I_c = I_O − [S×]ᵀ[S×]/M_tot. Returns (I00, I01, I02, I11, I12, I22)."""
    a00, a01, a02 = I0[0, 0], I0[0, 1], I0[0, 2]
    a11, a12, a22 = I0[1, 1], I0[1, 2], I0[2, 2]
    total = M0
    s0 = s1 = s2 = 0.0
    for n in range(m.shape[0]):
        mn = m[n]
        s = y[first + n]
        x = home[n, 0] + s * axis[n, 0]
        yy = home[n, 1] + s * axis[n, 1]
        z = home[n, 2] + s * axis[n, 2]
        a00 += mn * (yy * yy + z * z) + In[n, 0, 0]
        a11 += mn * (x * x + z * z) + In[n, 1, 1]
        a22 += mn * (x * x + yy * yy) + In[n, 2, 2]
        a01 += In[n, 0, 1] - mn * x * yy
        a02 += In[n, 0, 2] - mn * x * z
        a12 += In[n, 1, 2] - mn * yy * z
        total += mn
        s0 += mn * x
        s1 += mn * yy
        s2 += mn * z
    inv = 1.0 / total
    a00 -= inv * (s1 * s1 + s2 * s2)
    a11 -= inv * (s0 * s0 + s2 * s2)
    a22 -= inv * (s0 * s0 + s1 * s1)
    a01 += inv * s0 * s1
    a02 += inv * s0 * s2
    a12 += inv * s1 * s2
    return a00, a01, a02, a11, a12, a22


@njit(cache=True, error_model="numpy", inline="always")
def gravity_gradient(rx, ry, rz, a00, a01, a02, a11, a12, a22, mu):
    """Gravity-gradient torque 3μ/|r|⁵ r × (I r) (N·m) for the geocentric position r (m, body components)
    and the symmetric inertia I about the CoM (kg·m², its six components); 3-tuple. μ = 0 turns it off."""
    jx = a00 * rx + a01 * ry + a02 * rz
    jy = a01 * rx + a11 * ry + a12 * rz
    jz = a02 * rx + a12 * ry + a22 * rz
    r2 = rx * rx + ry * ry + rz * rz
    scale = 3.0 * mu / (r2 * r2 * math.sqrt(r2))
    return scale * (ry * jz - rz * jy), scale * (rz * jx - rx * jz), scale * (rx * jy - ry * jx)


@njit(cache=True, error_model="numpy", inline="always")
def dipole_torque(mx, my, mz, bx, by, bz):
    """Torque m × B (N·m) of a magnetic dipole m (A·m²) in the field B (T); 3-tuple. Exactly zero for m = 0
    whatever B holds: a track evaluates the IGRF field only when something needs it (else its channel is NaN),
    so a plant with gravity gradient or solar pressure but no residual dipole must not read it."""
    if mx == 0.0 and my == 0.0 and mz == 0.0:
        return 0.0, 0.0, 0.0
    return my * bz - mz * by, mz * bx - mx * bz, mx * by - my * bx


@njit(cache=True, error_model="numpy", inline="always")
def solar_pressure_force(px, py, pz, area, shadow_margin):
    """Cannon-ball solar radiation force F = −p A (N) for the pressure vector p = P☉ (1 AU/d)² C_R ŝ (N/m²,
    ŝ towards the Sun) on the cross-section ``area`` (m²); zero inside the shadow (``shadow_margin`` < 0)."""
    if shadow_margin < 0.0:
        return 0.0, 0.0, 0.0
    return -area * px, -area * py, -area * pz
