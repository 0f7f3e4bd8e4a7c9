"""Geodetic → quasi-dipole (QD) coordinates, QD base vectors and magnetic local time (MODEL.md §6.2–6.3).

Uses the fixed epoch-1994 expansion of ``gd2qd.dat``; geodetic latitude is used as spherical latitude.
Internal SI interface: angles in rad, time in s; 1-D arrays of points.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from shiftmass.models.environment.hwm14_basis import HOUR_ANGLE_RATE, SECONDS_PER_DAY, latitude_functions
from shiftmass.models.environment.hwm14_files import QuasiDipoleCoefficients
from shiftmass.models.environment.time import spline_onto

SIN_OBLIQUITY = 0.39781868  # MODEL.md §3: sin ε of the low-precision solar declination
EQUINOX_DAY = 80.0  # MODEL.md §3: equinox offset (days)


@dataclass(frozen=True)
class QuasiDipole:
    """QD latitude and longitude (rad) and the geographic east/north components of the QD base
    vectors f1 (eastward) and f2 (northward), dimensionless."""

    mlat: np.ndarray
    qlon: np.ndarray
    f1e: np.ndarray
    f1n: np.ndarray
    f2e: np.ndarray
    f2n: np.ndarray


def _term_table(nmax: int, mmax: int) -> list[tuple[int, int, str]]:
    """(n, m, kind) in file order: (n, 0, "c") for n = 0..N, then for m ≥ 1, n = m..N: "c", "s" (§2.3)."""
    terms = [(n, 0, "c") for n in range(nmax + 1)]
    for m in range(1, mmax + 1):
        for n in range(m, nmax + 1):
            terms += [(n, m, "c"), (n, m, "s")]
    return terms


@lru_cache(maxsize=8)
def _term_indices(nmax: int, mmax: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(n, m, sine term?, √(n(n+1))) of every term of :func:`_term_table`, as arrays."""
    terms = _term_table(nmax, mmax)
    n = np.array([t[0] for t in terms])
    return n, np.array([t[1] for t in terms]), np.array([t[2] == "s" for t in terms]), np.sqrt(n * (n + 1.0))


def _harmonics(colat_rad, lon_rad, coeffs: QuasiDipoleCoefficients, gradients: bool):
    """Scalar harmonics S_k and, if asked, G^θ_k = ∂S/∂θ and G^φ_k = (1/sin θ) ∂S/∂φ (MODEL.md §6.2).

    Returns (S, G^θ, G^φ), each (nterm, npoints) in the term order of the file; the gradients are
    None unless ``gradients``. A cosine term k = (n, m, c) has S = P̄ cos mφ, G^φ = −W sin mφ; a sine term
    S = P̄ sin mφ, G^φ = W cos mφ; both G^θ = √(n(n+1)) V × (the factor of S).
    """
    lat = latitude_functions(colat_rad, coeffs.nmax, coeffs.mmax)
    n, m, sine, root = _term_indices(coeffs.nmax, coeffs.mmax)
    angle = np.arange(coeffs.mmax + 1)[:, None] * np.asarray(lon_rad)[None, :]
    cos_m, sin_m = np.cos(angle), np.sin(angle)
    orders = coeffs.mmax + 1
    trig = np.concatenate([cos_m, sin_m, -sin_m])  # rows: cos mφ, sin mφ, −sin mφ
    along = trig[m + orders * sine]  # cosine term: cos mφ; sine term: sin mφ
    s = lat.p[n, m] * along
    if not gradients:
        return s, None, None
    across = trig[m + orders * np.where(sine, 0, 2)]  # cosine term: −sin mφ; sine term: cos mφ
    return s, (root[:, None] * lat.v[n, m]) * along, (root[:, None] * lat.w[n, m]) * across


def geodetic_to_qd(glat_rad: np.ndarray, glon_rad: np.ndarray, coeffs: QuasiDipoleCoefficients) -> QuasiDipole:
    """QD coordinates and base-vector components at geodetic (latitude, longitude) in rad (MODEL.md §6.2)."""
    s, g_theta, g_phi = _harmonics(0.5 * np.pi - glat_rad, glon_rad, coeffs, gradients=True)
    xyz = np.stack([coeffs.x, coeffs.y, coeffs.z])
    x, y, z = xyz @ s
    x_t, y_t, z_t = xyz @ g_theta
    x_p, y_p, z_p = xyz @ g_phi
    qlon = np.arctan2(y, x)
    cos_l, sin_l = np.cos(qlon), np.sin(qlon)
    rho = x * cos_l + y * sin_l
    return QuasiDipole(
        mlat=np.arctan2(z, rho),
        qlon=qlon,
        f1e=z * (x_t * cos_l + y_t * sin_l) - rho * z_t,  # "e" components from θ-derivatives
        f1n=z * (x_p * cos_l + y_p * sin_l) - rho * z_p,  # "n" components from φ-derivatives
        f2e=y_t * cos_l - x_t * sin_l,
        f2n=y_p * cos_l - x_p * sin_l,
    )


def antisolar_point(day: np.ndarray, ut_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Low-precision antisolar latitude δ_a and longitude λ_a in rad (MODEL.md §6.3 step 1).

    The day count D + UT/1 d − 80 is deliberately used as an angle in degrees; UT is not wrapped.
    """
    day_angle = np.deg2rad(np.asarray(day, dtype=np.float64) + ut_s / SECONDS_PER_DAY - EQUINOX_DAY)
    declination = -np.arcsin(np.sin(day_angle) * SIN_OBLIQUITY)
    return declination, -HOUR_ANGLE_RATE * ut_s


def qd_longitude(glat_rad: np.ndarray, glon_rad: np.ndarray, coeffs: QuasiDipoleCoefficients) -> np.ndarray:
    """QD longitude (rad) from the x and y sums only (MODEL.md §6.3 step 2)."""
    s, _, _ = _harmonics(0.5 * np.pi - glat_rad, glon_rad, coeffs, gradients=False)
    return np.arctan2(coeffs.y @ s, coeffs.x @ s)


def antisolar_offset(day, ut_s, coeffs: QuasiDipoleCoefficients) -> np.ndarray:
    """λ_qa − λ_a wrapped to (−π, π]: QD minus geographic longitude of the antisolar point (rad). A smooth
    function of time (the antisolar point stays within ±23.5° latitude, far from the QD poles, and the
    expansion has longitude orders ≤ 4: rates ≤ 4 × 15°/h)."""
    lat_a, lon_a = antisolar_point(day, ut_s)
    return np.angle(np.exp(1j * (qd_longitude(lat_a, lon_a, coeffs) - lon_a)))


def magnetic_local_time_angle(day, ut_s, qlon_rad, coeffs: QuasiDipoleCoefficients,
                              node_step_s: float | None = None) -> np.ndarray:
    """Magnetic local time as the angle ϕ = λ_q − λ_qa (rad, not wrapped; MLT in hours = ϕ/15°), §6.3.

    ``node_step_s``: for many points in time order (a track), evaluate :func:`antisolar_offset` on uniform
    nodes at most ``node_step_s`` apart over the span of continuous time D·86400 s + UT and spline it (not-a-knot
    cubic) onto the points; ϕ is then the same angle modulo 2π. The spline's error, (5/384) h⁴ max|f⁗| with
    f⁗ ≤ (4 × 15°/h)⁴ × the offset's amplitude, is < 1e-6 rad (< 0.01 s of MLT) at 600 s nodes
    (tests/test_hwm14.py). ``None`` (default), or points out of time order, evaluate it at every point."""
    lat_a, lon_a = antisolar_point(day, ut_s)
    if node_step_s is not None:
        tau = np.asarray(day, dtype=np.float64) * SECONDS_PER_DAY + ut_s
        span = float(tau[-1] - tau[0]) if tau.size else 0.0
        count = max(4, int(np.ceil(span / node_step_s)) + 1)
        if tau.size > count and np.all(np.diff(tau) > 0.0):
            nodes = np.linspace(tau[0], tau[-1], count)
            node_day = np.floor(nodes / SECONDS_PER_DAY)
            offset = antisolar_offset(node_day, nodes - node_day * SECONDS_PER_DAY, coeffs)
            return qlon_rad - lon_a - spline_onto(nodes, np.unwrap(offset), tau)
    return qlon_rad - qd_longitude(lat_a, lon_a, coeffs)
