"""The orbit frame O of docs/conventions.md from the navigation state, shared by the box-plant recorder and
the magnetic LQR: **i** = v/|v|, **j** = −h/|h| (h = r × v), **k** = i × j; its inertial angular velocity is
ω_O = h/|r|² (ECI), i.e. −n **j** with n the orbital rate."""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.rotations import quat_to_dcm


@njit(cache=True, error_model="numpy", inline="always")
def body_to_orbit(y, nav, r_ib, r_ob):
    """Fill ``r_ib`` = R_IB (from q_IB = y[0:4]) and ``r_ob`` = R_OB = R_IOᵀ R_IB (3×3 each) for the
    navigation state ``nav = [r (3, m), v (3, m/s), …]`` (ECI)."""
    rx, ry, rz, vx, vy, vz = nav[0], nav[1], nav[2], nav[3], nav[4], nav[5]
    hx, hy, hz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    vn = math.sqrt(vx * vx + vy * vy + vz * vz)
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    ix, iy, iz = vx / vn, vy / vn, vz / vn
    jx, jy, jz = -hx / hn, -hy / hn, -hz / hn
    kx, ky, kz = iy * jz - iz * jy, iz * jx - ix * jz, ix * jy - iy * jx
    quat_to_dcm(y, r_ib)
    for c in range(3):
        r_ob[0, c] = ix * r_ib[0, c] + iy * r_ib[1, c] + iz * r_ib[2, c]
        r_ob[1, c] = jx * r_ib[0, c] + jy * r_ib[1, c] + jz * r_ib[2, c]
        r_ob[2, c] = kx * r_ib[0, c] + ky * r_ib[1, c] + kz * r_ib[2, c]


@njit(cache=True, error_model="numpy", inline="always")
def orbit_rate_eci(nav):
    """ω_O = h/|r|² (rad/s, ECI) of the orbit frame, from ``nav = [r, v, …]``; returns a 3-tuple."""
    rx, ry, rz, vx, vy, vz = nav[0], nav[1], nav[2], nav[3], nav[4], nav[5]
    r2 = rx * rx + ry * ry + rz * rz
    return (ry * vz - rz * vy) / r2, (rz * vx - rx * vz) / r2, (rx * vy - ry * vx) / r2
