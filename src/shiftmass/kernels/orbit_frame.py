"""The orbit frame from a navigation state, inside compiled loops (docs/conventions.md):
i = v/|v|, j = −h/|h| (h = r × v), k = i × j."""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.rotations import quat_to_dcm


@njit(cache=True, error_model="numpy", inline="always")
def attitude_in_orbit_frame(q_ib, nav, r_ib, r_ob):
    """Fill ``r_ob`` with R_OB = R_IOᵀ R_IB (3×3) for the attitude ``q_ib`` and ``nav = [r (3), v (3), …]``
    (ECI); ``r_ib`` is scratch. Returns the orbit-frame angular velocity h/|r|² (ECI, rad/s) as a tuple."""
    rx, ry, rz, vx, vy, vz = nav[0], nav[1], nav[2], nav[3], nav[4], nav[5]
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    vn = math.sqrt(vx * vx + vy * vy + vz * vz)
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    ix, iy, iz = vx / vn, vy / vn, vz / vn
    jx, jy, jz = -hx / hn, -hy / hn, -hz / hn
    kx, ky, kz = iy * jz - iz * jy, iz * jx - ix * jz, ix * jy - iy * jx
    quat_to_dcm(q_ib, r_ib)
    for c in range(3):
        r_ob[0, c] = ix * r_ib[0, c] + iy * r_ib[1, c] + iz * r_ib[2, c]
        r_ob[1, c] = jx * r_ib[0, c] + jy * r_ib[1, c] + jz * r_ib[2, c]
        r_ob[2, c] = kx * r_ib[0, c] + ky * r_ib[1, c] + kz * r_ib[2, c]
    r2 = rx * rx + ry * ry + rz * rz
    return hx / r2, hy / r2, hz / r2
