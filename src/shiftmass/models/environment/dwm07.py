"""DWM07 disturbance winds (Emmert et al. 2008), MODEL.md §6, vectorised over points.

Internal SI interface: angles in rad (magnetic local time as the angle ϕ = 15°·MLT), altitude in m,
time in s; winds in m/s. Kp and ap are the dimensionless geomagnetic indices.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from shiftmass.models.environment.hwm14_basis import bspline_basis, latitude_functions
from shiftmass.models.environment.hwm14_files import DisturbanceCoefficients, QuasiDipoleCoefficients
from shiftmass.models.environment.quasi_dipole import geodetic_to_qd, magnetic_local_time_angle

# MODEL.md §6.1: ap → Kp table (Kp_j = j/3)
AP_NODES = np.array(
    [0, 2, 3, 4, 5, 6, 7, 9, 12, 15, 18, 22, 27, 32, 39, 48, 56, 67, 80, 94, 111, 132, 154, 179, 207, 236, 300, 400],
    dtype=np.float64,
)
KP_NODES = np.arange(AP_NODES.size) / 3.0
AP_MAX = 400.0
KP_MAX = 8.0  # MODEL.md §6.4.2: Kp clamp of the DWM07b stage

KP_KNOTS = np.array([-10.0, -8.0, 0.0, 2.0, 5.0, 8.0, 18.0, 20.0])  # MODEL.md §6.4.2
KP_SPLINE_DEGREE = 2

# MODEL.md §6.4.3: mask latitude t_lat = a0 + a1 cos ϕ + a2 sin ϕ + κ (b0 + b1 cos ϕ + b2 sin ϕ), in rad
MASK_LATITUDE = np.deg2rad([65.7633, -4.60256, -3.53915])
MASK_LATITUDE_PER_KP = np.deg2rad([-1.99971, -0.752193, 0.972388])

TAPER_ALTITUDE_M = 125.0e3  # MODEL.md §3: talt


def kp_from_ap(ap: np.ndarray) -> np.ndarray:
    """Kp by piecewise-linear interpolation of the 28-node table, ap clamped to [0, 400] (MODEL.md §6.1)."""
    return np.interp(np.clip(ap, 0.0, AP_MAX), AP_NODES, KP_NODES)


def kp_basis(kp: np.ndarray) -> np.ndarray:
    """(K_0, K_1, K_2) of Kp clamped to [0, 8], shape (npoints, 3) (MODEL.md §6.4.2)."""
    n = bspline_basis(np.clip(kp, 0.0, KP_MAX), KP_KNOTS, KP_SPLINE_DEGREE)
    return np.stack([n[0] + n[1], n[2], n[3] + n[4]], axis=1)


def mask_latitude(mlt_angle_rad: np.ndarray, kp: np.ndarray) -> np.ndarray:
    """Transition latitude t_lat (rad) of the high-latitude mask (MODEL.md §6.4.3)."""
    kappa = np.clip(kp, 0.0, KP_MAX)
    harmonics = np.stack([np.ones_like(mlt_angle_rad), np.cos(mlt_angle_rad), np.sin(mlt_angle_rad)])
    return MASK_LATITUDE @ harmonics + kappa * (MASK_LATITUDE_PER_KP @ harmonics)


def high_latitude_mask(mlt_angle_rad, mlat_rad, kp, coeffs: DisturbanceCoefficients) -> np.ndarray:
    """L = 1 / (1 + exp(−(|mlat| − t_lat) / twidth)) (MODEL.md §6.4.3)."""
    return 1.0 / (1.0 + np.exp(-(np.abs(mlat_rad) - mask_latitude(mlt_angle_rad, kp)) / coeffs.mask_width_rad))


def vsh_term_count(nmax: int, mmax: int) -> int:
    """Number of VSH terms: 2 for m = 0 plus 4 per order 1..min(n, mmax), summed over n (MODEL.md §6.4.1)."""
    return sum(2 + 4 * min(n, mmax) for n in range(1, nmax + 1))


def vsh_terms(mlt_angle_rad, mlat_rad, nmax: int, mmax: int) -> tuple[np.ndarray, np.ndarray]:
    """The VSH terms (T^mer, T^zon) in the order of MODEL.md §6.4.1, each (nterms + 1, npoints).

    The extra last row is 1: it stands for the "no VSH term" (999) entries of the coupling table.
    Per degree n the terms are m = 0: (−V, 0), (0, −V); then for each order m = 1..min(n, mmax) the 4-group
    mer = (−V cos, V sin, W sin, W cos), zon = (−W sin, −W cos, −V cos, V sin) of mφ; each order's products
    are formed for all its degrees at once (:func:`_vsh_rows`).
    """
    lat = latitude_functions(0.5 * np.pi - mlat_rad, nmax, mmax)
    mer = np.zeros((vsh_term_count(nmax, mmax) + 1, mlat_rad.size))
    zon = np.zeros_like(mer)
    mer[-1] = zon[-1] = 1.0
    zonal_rows, order_rows = _vsh_rows(nmax, mmax)
    mer[zonal_rows] = -lat.v[1:, 0]  # m = 0: (-V, 0), (0, -V)
    zon[zonal_rows + 1] = mer[zonal_rows]
    for m in range(1, mmax + 1):
        rows = order_rows[m]
        v, w = lat.v[m:, m], lat.w[m:, m]
        c, s = np.cos(m * mlt_angle_rad), np.sin(m * mlt_angle_rad)
        vc, vs, wc, ws = v * c, v * s, w * c, w * s
        mer[rows] = -vc
        mer[rows + 1], mer[rows + 2], mer[rows + 3] = vs, ws, wc
        zon[rows] = -ws
        zon[rows + 1] = -wc
        zon[rows + 2] = -vc
        zon[rows + 3] = vs
    return mer, zon


@lru_cache(maxsize=8)
def _vsh_rows(nmax: int, mmax: int) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """First rows of the m = 0 pair of every degree n = 1..nmax, and per order m the first rows of its 4-groups
    for n = m..nmax, in the order of :func:`vsh_terms`."""
    zonal, orders, j = [], {m: [] for m in range(1, mmax + 1)}, 0
    for n in range(1, nmax + 1):
        zonal.append(j)
        j += 2
        for m in range(1, min(n, mmax) + 1):
            orders[m].append(j)
            j += 4
    return np.array(zonal), {m: np.array(rows, dtype=np.int64) for m, rows in orders.items()}


_COUPLINGS: dict[int, tuple] = {}  # per process: id(coeffs) → (coeffs, factors, matrix)


def coupling_matrix(coeffs: DisturbanceCoefficients) -> tuple[list[tuple[int, bool]], np.ndarray]:
    """The 300 coupled terms regrouped by their (Kp basis index, mask) factor (MODEL.md §6.4.4).

    Returns the distinct factors and a matrix A (factors, nterms + 1) such that
    Σ_i C_i T_{a_i} K_{k_i} L^{f_i} = Σ_g K_g L^{f_g} (A_g · T); column -1 collects a_i = none.
    Built once per coefficient set and process (the same objects again: read them, do not modify them).
    """
    held = _COUPLINGS.get(id(coeffs))
    if held is not None and held[0] is coeffs:
        return held[1], held[2]
    factors, matrix = _coupling_matrix(coeffs)
    _COUPLINGS[id(coeffs)] = (coeffs, factors, matrix)
    return factors, matrix


def _coupling_matrix(coeffs: DisturbanceCoefficients) -> tuple[list[tuple[int, bool]], np.ndarray]:
    keys = list(zip(coeffs.kp_index.tolist(), coeffs.masked.tolist()))
    factors = sorted(set(keys))
    rows = [factors.index(key) for key in keys]
    matrix = np.zeros((len(factors), vsh_term_count(coeffs.nmax, coeffs.mmax) + 1))
    np.add.at(matrix, (rows, coeffs.term_index), coeffs.coefficients)
    return factors, matrix


def magnetic_wind(mlt_angle_rad, mlat_rad, kp, coeffs: DisturbanceCoefficients):
    """DWM07b (mmpwind, mzpwind): QD meridional (+north) and zonal (+east) wind in m/s (MODEL.md §6.4.4).

    Each of the 300 coupled terms is C_i · T_a · K_k · L^f (factors absent where the file says "none").
    """
    t_mer, t_zon = vsh_terms(mlt_angle_rad, mlat_rad, coeffs.nmax, coeffs.mmax)
    kp_weights = kp_basis(kp)
    mask = high_latitude_mask(mlt_angle_rad, mlat_rad, kp, coeffs)
    factors, matrix = coupling_matrix(coeffs)
    scale = np.ones((len(factors), mlat_rad.size))
    for g, (kp_index, masked) in enumerate(factors):
        if kp_index >= 0:
            scale[g] *= kp_weights[:, kp_index]
        if masked:
            scale[g] *= mask
    mer = np.einsum("gp,gp->p", scale, matrix @ t_mer)
    zon = np.einsum("gp,gp->p", scale, matrix @ t_zon)
    return mer, zon


def disturbance_wind(
    day, ut_s, alt_m, glat_rad, glon_rad, ap, coeffs: DisturbanceCoefficients, qd_coeffs: QuasiDipoleCoefficients,
    mlt_node_step_s: float | None = None,
):
    """DWM07 (meridional, zonal) disturbance wind in m/s, geographic north/east (MODEL.md §6, §7 step 3).

    ``day`` is the integer day number, ``ap`` the 3-hour index (clamped to [0, 400]); ``mlt_node_step_s`` as
    in ``quasi_dipole.magnetic_local_time_angle``.
    """
    qd = geodetic_to_qd(glat_rad, glon_rad, qd_coeffs)
    mlt_angle = magnetic_local_time_angle(day, ut_s, qd.qlon, qd_coeffs, mlt_node_step_s)
    mer, zon = magnetic_wind(mlt_angle, qd.mlat, kp_from_ap(ap), coeffs)
    taper = 1.0 / (1.0 + np.exp(-(alt_m - TAPER_ALTITUDE_M) / coeffs.taper_width_m))  # MODEL.md §6.5
    meridional = (qd.f2n * mer + qd.f1n * zon) * taper
    zonal = (qd.f2e * mer + qd.f1e * zon) * taper
    return meridional, zonal
