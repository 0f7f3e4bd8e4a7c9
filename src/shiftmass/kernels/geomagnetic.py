"""Spherical-harmonic synthesis of the geomagnetic main field (IGRF) at many points, compiled.

``main_field(g, h, radius, colatitude, longitude, out)``: the Gauss coefficients ``g``, ``h`` (nT, (N + 1, N + 1)
indexed [n, m]) at geocentric radius (m), colatitude θ and east longitude φ (rad), 1-D arrays; writes
(B_r, B_θ, B_φ) (nT; θ southward, φ eastward) into ``out`` (points, 3). Per point, the Schmidt semi-normalised
associated Legendre functions P_n^m(cos θ) and dP_n^m/dθ come from the Gauss-normalised recursion
(Wertz, Spacecraft Attitude Determination and Control, App. H) times the Schmidt factors, then
B_r = Σ (n+1)(a/r)^{n+2} Σ_m (g cos mφ + h sin mφ) P_n^m, B_θ = −Σ (a/r)^{n+2} Σ_m (g cos mφ + h sin mφ) dP_n^m/dθ,
B_φ = (1/sin θ) Σ (a/r)^{n+2} Σ_m m (g sin mφ − h cos mφ) P_n^m, with a = 6371.2 km.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

REFERENCE_RADIUS_M = 6371.2e3
"""Geomagnetic reference radius a (m)."""


@njit(cache=True, error_model="numpy")
def main_field(g, h, radius, colatitude, longitude, out):
    """(B_r, B_θ, B_φ) (nT) of the field of coefficients ``g``, ``h`` at every point, into ``out`` (points, 3)."""
    degree = g.shape[0] - 1
    schmidt = np.zeros((degree + 1, degree + 1))  # Gauss → Schmidt semi-normalisation factors
    schmidt[0, 0] = 1.0
    recursion = np.zeros((degree + 1, degree + 1))  # K_n^m = ((n − 1)² − m²) / ((2n − 1)(2n − 3))
    for n in range(1, degree + 1):
        schmidt[n, 0] = schmidt[n - 1, 0] * (2 * n - 1) / n
        for m in range(1, n + 1):
            schmidt[n, m] = schmidt[n, m - 1] * math.sqrt((n - m + 1) * (2.0 if m == 1 else 1.0) / (n + m))
        if n > 1:
            for m in range(n + 1):
                recursion[n, m] = ((n - 1) ** 2 - m * m) / ((2 * n - 1) * (2 * n - 3))
    p = np.zeros((degree + 1, degree + 1))
    dp = np.zeros((degree + 1, degree + 1))
    cos_m = np.zeros(degree + 1)
    sin_m = np.zeros(degree + 1)
    for i in range(radius.shape[0]):
        theta = colatitude[i]
        st, ct = math.sin(theta), math.cos(theta)
        p[0, 0] = 1.0
        dp[0, 0] = 0.0
        for n in range(1, degree + 1):
            for m in range(n + 1):
                if m == n:
                    p[n, n] = st * p[n - 1, n - 1]
                    dp[n, n] = st * dp[n - 1, n - 1] + ct * p[n - 1, n - 1]
                elif n == 1:
                    p[n, m] = ct * p[n - 1, m]
                    dp[n, m] = ct * dp[n - 1, m] - st * p[n - 1, m]
                else:
                    k = recursion[n, m]
                    p[n, m] = ct * p[n - 1, m] - k * p[n - 2, m]
                    dp[n, m] = ct * dp[n - 1, m] - st * p[n - 1, m] - k * dp[n - 2, m]
        for m in range(degree + 1):
            cos_m[m] = math.cos(m * longitude[i])
            sin_m[m] = math.sin(m * longitude[i])
        ratio = REFERENCE_RADIUS_M / radius[i]
        power = ratio * ratio
        b_r = 0.0
        b_theta = 0.0
        b_phi = 0.0
        for n in range(1, degree + 1):
            power *= ratio  # (a/r)^{n+2}
            radial = 0.0
            south = 0.0
            east = 0.0
            for m in range(n + 1):
                scale = schmidt[n, m]
                cosine = g[n, m] * cos_m[m] + h[n, m] * sin_m[m]
                radial += cosine * scale * p[n, m]
                south += cosine * scale * dp[n, m]
                east += m * (g[n, m] * sin_m[m] - h[n, m] * cos_m[m]) * scale * p[n, m]
            b_r += (n + 1) * power * radial
            b_theta -= power * south
            b_phi += power * east
        out[i, 0] = b_r
        out[i, 1] = b_theta
        out[i, 2] = b_phi / st
