"""Basis functions and time constants shared by the HWM14 quiet model, the quasi-dipole conversion and DWM07.

- Fully normalised associated Legendre functions P̄_n^m (no Condon–Shortley phase) and the vector
  spherical harmonic latitude functions V_n^m, W_n^m (MODEL.md §4), regular at the poles.
- B-splines by the Cox–de Boor recursion with half-open intervals (MODEL.md §5.4, §6.4.2).

All arrays keep the points on the last axis, so every recursion step is one vectorised operation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SECONDS_PER_DAY = 86400.0  # MODEL.md §3: the model's day is 24 h of UT
HOUR_ANGLE_RATE = 2.0 * np.pi / SECONDS_PER_DAY  # rad/s (15°/h): local-time phase, antisolar longitude, MLT


@dataclass(frozen=True)
class LatitudeFunctions:
    """P̄_n^m, V_n^m and W_n^m at colatitudes θ: arrays of shape (nmax + 1, mmax + 1, npoints).

    Entries with m > n are zero; V_0^0 = W_0^0 = 0 (never used). V is ∂/∂θ-like (positive southward).
    """

    p: np.ndarray
    v: np.ndarray
    w: np.ndarray


_LAST: list = [None]  # per process: (key, LatitudeFunctions) of the last evaluation


def latitude_functions(colatitude_rad: np.ndarray, nmax: int, mmax: int) -> LatitudeFunctions:
    """Evaluate P̄, V and W for 0 ≤ m ≤ mmax, m ≤ n ≤ nmax at 1-D colatitudes θ (rad), MODEL.md §4.2.

    Works through the auxiliary Q_n^m = P̄_n^m / (sin θ √(n(n+1))), a polynomial in (cos θ, sin θ),
    so nothing is divided by sin θ and the poles need no special case.

    The last result is kept and returned again (read-only arrays) for the same colatitudes and orders: the
    quiet wind and the quasi-dipole conversion of one HWM14 call take the same geographic colatitudes.
    """
    theta = np.asarray(colatitude_rad, dtype=np.float64)
    key = (nmax, mmax, theta.shape, theta.tobytes())
    held = _LAST[0]
    if held is not None and held[0] == key:
        return held[1]
    result = _evaluate(theta, nmax, mmax)
    for array in (result.p, result.v, result.w):
        array.flags.writeable = False
    _LAST[0] = (key, result)
    return result


def _evaluate(theta: np.ndarray, nmax: int, mmax: int) -> LatitudeFunctions:
    x, y = np.cos(theta), np.sin(theta)
    morder = max(mmax, 1)  # V_n^0 = -P̄_n^1 needs m = 1
    shape = (nmax + 1, morder + 1) + theta.shape
    p, v, w = np.zeros(shape), np.zeros(shape), np.zeros(shape)

    # MODEL.md §4.2, sectoral start and upward recursion in n for m ≥ 1 (Q_{m-1}^m = 0): the recursion fills
    # Q_n^m for n = m..N (q[n - m + 1]; q[0] = Q_{m-1}^m = 0), then P̄, W and V of every n at once
    p[0, 0] = 1.0 / np.sqrt(2.0)
    for m in range(1, min(morder, nmax) + 1):
        q = np.zeros((nmax - m + 2,) + theta.shape)
        q[1] = np.sqrt((2 * m + 1) / (2.0 * m * m * (m + 1))) * p[m - 1, m - 1]
        for n in range(m + 1, nmax + 1):
            alpha = np.sqrt((2 * n - 1) * (2 * n + 1) * (n - 1) / ((n - m) * (n + m) * (n + 1.0)))
            beta = np.sqrt(
                (2 * n + 1) * (n + m - 1) * (n - m - 1) * (n - 2) * (n - 1)
                / ((n - m) * (n + m) * (2 * n - 3) * n * (n + 1.0))
            )
            q[n - m + 1] = alpha * x * q[n - m] - beta * q[n - m - 1]
        n = np.arange(m, nmax + 1, dtype=np.float64)[:, None]
        delta = np.sqrt((n - m) * (n + m) * (2 * n + 1) * (n - 1) / ((2 * n - 1) * (n + 1.0)))
        p[m:, m] = y * np.sqrt(n * (n + 1.0)) * q[1:]
        w[m:, m] = m * q[1:]
        v[m:, m] = n * x * q[1:] - delta * q[:-1]

    # MODEL.md §4.2, zonal functions (m = 0): V_n^0 = -P̄_n^1, W_n^0 = 0
    if nmax >= 1:
        p[1, 0] = np.sqrt(3.0) * x * p[0, 0]
    for n in range(2, nmax + 1):
        p[n, 0] = (np.sqrt((2 * n - 1) * (2 * n + 1.0)) / n) * x * p[n - 1, 0] - (
            (n - 1.0) / n
        ) * np.sqrt((2 * n + 1) / (2 * n - 3.0)) * p[n - 2, 0]
    v[1:, 0] = -p[1:, 1]

    keep = slice(0, mmax + 1)
    return LatitudeFunctions(p=p[:, keep], v=v[:, keep], w=w[:, keep])


def bspline_basis(x: np.ndarray, knots: np.ndarray, degree: int) -> np.ndarray:
    """All B-splines of ``degree`` on ``knots`` at 1-D points x: shape (len(knots) - degree - 1, npoints).

    Cox–de Boor recursion, degree 0 on half-open intervals [t_i, t_{i+1}), a term with a zero
    denominator taken as 0 (MODEL.md §5.4).
    """
    t = np.asarray(knots, dtype=np.float64)[:, None]
    x = np.asarray(x, dtype=np.float64)[None, :]
    basis = ((t[:-1] <= x) & (x < t[1:])).astype(np.float64)
    for r in range(1, degree + 1):
        left_den = t[r:-1] - t[: -r - 1]
        right_den = t[r + 1 :] - t[1:-r]
        left = np.divide(1.0, left_den, out=np.zeros_like(left_den), where=left_den != 0)
        right = np.divide(1.0, right_den, out=np.zeros_like(right_den), where=right_den != 0)
        basis = (x - t[: -r - 1]) * left * basis[:-1] + (t[r + 1 :] - x) * right * basis[1:]
    return basis
