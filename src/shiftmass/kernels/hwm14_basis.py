"""Compiled recursion of the HWM14 latitude functions (``models/environment/hwm14_basis.latitude_functions``).

``latitude_recursion(theta, nmax, morder, p, v, w)`` fills the fully normalised associated Legendre functions
P̄_n^m (no Condon–Shortley phase) and the vector spherical harmonic latitude functions V_n^m, W_n^m at the
colatitudes ``theta`` (rad, 1-D) into ``p``, ``v``, ``w`` (nmax + 1, morder + 1, points; zero on entry) through the
auxiliary Q_n^m = P̄_n^m / (sin θ √(n(n+1))), a polynomial in (cos θ, sin θ), so nothing is divided by sin θ
(HWM14 MODEL.md §4.2): the sectoral start and upward recursion in n for m ≥ 1, then the zonal functions with
V_n^0 = −P̄_n^1, W_n^0 = 0.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def latitude_recursion(theta, nmax, morder, p, v, w):
    """P̄, V, W for 0 ≤ m ≤ morder, m ≤ n ≤ nmax at every colatitude of ``theta``, into ``p``, ``v``, ``w``."""
    points = theta.shape[0]
    x = np.cos(theta)
    y = np.sin(theta)
    q = np.empty(points)
    q_prev = np.empty(points)
    for i in range(points):
        p[0, 0, i] = 1.0 / math.sqrt(2.0)
    for m in range(1, min(morder, nmax) + 1):
        start = math.sqrt((2 * m + 1) / (2.0 * m * m * (m + 1)))
        for i in range(points):
            q_prev[i] = 0.0
            q[i] = start * p[m - 1, m - 1, i]
        for n in range(m, nmax + 1):
            alpha = beta = 0.0
            if n > m:
                alpha = math.sqrt((2 * n - 1) * (2 * n + 1) * (n - 1) / ((n - m) * (n + m) * (n + 1.0)))
                beta = math.sqrt((2 * n + 1) * (n + m - 1) * (n - m - 1) * (n - 2) * (n - 1)
                                 / ((n - m) * (n + m) * (2 * n - 3) * n * (n + 1.0)))
            delta = math.sqrt((n - m) * (n + m) * (2 * n + 1) * (n - 1) / ((2 * n - 1) * (n + 1.0)))
            root = math.sqrt(n * (n + 1.0))
            for i in range(points):
                if n > m:
                    q_prev[i], q[i] = q[i], alpha * x[i] * q[i] - beta * q_prev[i]
                p[n, m, i] = y[i] * root * q[i]
                w[n, m, i] = m * q[i]
                v[n, m, i] = n * x[i] * q[i] - delta * q_prev[i]
    if nmax >= 1:
        for i in range(points):
            p[1, 0, i] = math.sqrt(3.0) * x[i] * p[0, 0, i]
    for n in range(2, nmax + 1):
        a = math.sqrt((2 * n - 1) * (2 * n + 1.0)) / n
        b = ((n - 1.0) / n) * math.sqrt((2 * n + 1) / (2 * n - 3.0))
        for i in range(points):
            p[n, 0, i] = a * x[i] * p[n - 1, 0, i] - b * p[n - 2, 0, i]
    for n in range(1, nmax + 1):
        for i in range(points):
            v[n, 0, i] = -p[n, 1, i]


@njit(cache=True, error_model="numpy")
def scalar_harmonics(p, v, w, cos_m, sin_m, n, m, sine, root, gradients, s, g_theta, g_phi):
    """Quasi-dipole scalar harmonics of the terms (``n``, ``m``, ``sine``) (HWM14 MODEL.md §6.2) at every point,
    into ``s`` (terms, points) and, with ``gradients``, ``g_theta``, ``g_phi``: a cosine term has S = P̄ cos mφ,
    G^θ = √(n(n+1)) V cos mφ, G^φ = −√(n(n+1)) W sin mφ; a sine term S = P̄ sin mφ, G^θ = √(n(n+1)) V sin mφ,
    G^φ = √(n(n+1)) W cos mφ (``cos_m``, ``sin_m``: (mmax + 1, points); ``root`` = √(n(n+1)))."""
    for k in range(n.shape[0]):
        nk, mk = n[k], m[k]
        for i in range(s.shape[1]):
            along = sin_m[mk, i] if sine[k] else cos_m[mk, i]
            s[k, i] = p[nk, mk, i] * along
            if gradients:
                across = cos_m[mk, i] if sine[k] else -sin_m[mk, i]
                g_theta[k, i] = (root[k] * v[nk, mk, i]) * along
                g_phi[k, i] = (root[k] * w[nk, mk, i]) * across
