"""Cubic-spline interpolation of many channels sampled on one uniform time grid.

Build once (outside the integrator): ``cubic_spline_coefficients(values, step)`` solves the not-a-knot
cubic spline of every channel (columns of ``values``) and returns per-interval polynomial coefficients
``coefficients[i, c, :] = (y_i, b, c, d)`` of ``y(t) = y_i + b τ + c τ² + d τ³``, τ = t − t_i.
Evaluate in the hot loop: ``cubic_evaluate(coefficients, t0, step, exp_mask, t, out)`` writes every
channel at time ``t`` into the preallocated ``out`` (no allocation); channels flagged in ``exp_mask`` were
sampled as logarithms and are returned exponentiated. The interpolation error is (h⁴/384)·max|y⁗| per
channel inside the grid; the not-a-knot end conditions keep that order up to the ends.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

GRID_TOLERANCE = 1e-9
"""Fraction of a step by which ``t`` may lie outside the grid (rounding of the caller's time)."""


@njit(cache=True, error_model="numpy")
def cubic_spline_coefficients(values, step):
    """Not-a-knot cubic-spline coefficients (n − 1, channels, 4) of ``values`` (n ≥ 4, channels), spacing ``step``."""
    n, channels = values.shape
    if n < 4:
        raise ValueError("cubic_spline_coefficients needs at least 4 samples")
    if not step > 0.0:
        raise ValueError("cubic_spline_coefficients needs step > 0")
    h = step
    second = np.zeros((n, channels))  # second derivatives M_i
    rhs = np.empty(n)
    diag = np.empty(n)
    upper = np.empty(n)
    for c in range(channels):
        for i in range(1, n - 1):
            rhs[i] = 6.0 * (values[i + 1, c] - 2.0 * values[i, c] + values[i - 1, c]) / (h * h)
        # Not-a-knot on a uniform grid: M0 = 2 M1 − M2 turns row 1 into 6 M1 = rhs1 (same at the far end).
        first, last = rhs[1] / 6.0, rhs[n - 2] / 6.0
        second[1, c], second[n - 2, c] = first, last
        if n > 4:
            # Tridiagonal rows i = 2 .. n−3: M_{i−1} + 4 M_i + M_{i+1} = rhs_i, with M_1, M_{n−2} known.
            rhs[2] -= first
            rhs[n - 3] -= last
            diag[2] = 4.0
            upper[2] = 1.0 / diag[2]
            rhs[2] /= diag[2]
            for i in range(3, n - 2):
                diag[i] = 4.0 - upper[i - 1]
                upper[i] = 1.0 / diag[i]
                rhs[i] = (rhs[i] - rhs[i - 1]) / diag[i]
            second[n - 3, c] = rhs[n - 3]
            for i in range(n - 4, 1, -1):
                second[i, c] = rhs[i] - upper[i] * second[i + 1, c]
        second[0, c] = 2.0 * second[1, c] - second[2, c]
        second[n - 1, c] = 2.0 * second[n - 2, c] - second[n - 3, c]
    coefficients = np.empty((n - 1, channels, 4))
    for i in range(n - 1):
        for c in range(channels):
            m0, m1 = second[i, c], second[i + 1, c]
            coefficients[i, c, 0] = values[i, c]
            coefficients[i, c, 1] = (values[i + 1, c] - values[i, c]) / h - h * (2.0 * m0 + m1) / 6.0
            coefficients[i, c, 2] = 0.5 * m0
            coefficients[i, c, 3] = (m1 - m0) / (6.0 * h)
    return coefficients


@njit(cache=True, error_model="numpy")
def cubic_evaluate(coefficients, t0, step, exp_mask, t, out):
    """Write every channel at time ``t`` (s) into ``out``; grid t0, t0 + step, …; raises outside the grid."""
    intervals = coefficients.shape[0]
    x = (t - t0) / step
    if not (x >= -GRID_TOLERANCE and x <= intervals + GRID_TOLERANCE):
        raise ValueError("cubic_evaluate: time outside the interpolation grid")
    i = min(max(int(math.floor(x)), 0), intervals - 1)
    tau = t - (t0 + i * step)
    for c in range(coefficients.shape[1]):
        value = coefficients[i, c, 0] + tau * (coefficients[i, c, 1] + tau * (coefficients[i, c, 2]
                                                                            + tau * coefficients[i, c, 3]))
        out[c] = math.exp(value) if exp_mask[c] else value


@njit(cache=True, error_model="numpy")
def cubic_evaluate_many(coefficients, t0, step, t, out):
    """Every channel at each time of ``t`` (s) into ``out`` (len(t), channels), no exponentiation; a time outside
    the grid takes the polynomial of the nearest interval (extrapolation, for callers that check their span)."""
    intervals = coefficients.shape[0]
    for k in range(t.shape[0]):
        i = min(max(int(math.floor((t[k] - t0) / step)), 0), intervals - 1)
        tau = t[k] - (t0 + i * step)
        for c in range(coefficients.shape[1]):
            out[k, c] = coefficients[i, c, 0] + tau * (coefficients[i, c, 1] + tau * (coefficients[i, c, 2]
                                                                                   + tau * coefficients[i, c, 3]))
