"""Compiled evaluation of a mesh aerodynamic database: periodic bicubic B-splines over the flow angles.

Pure numba, SI units, no validation (the typed wrapper is ``shiftmass.models.aero.mesh_database``).

Flow angles of the unit upstream direction i_F in body axes (aircraft convention, i_F = v_rel/|v_rel|):
``i_F = (cos a cos b, sin b, sin a cos b)``, ``a = atan2(i_z, i_x)`` in [-pi, pi), ``b = asin(i_y)`` in
[-pi/2, pi/2]. The map (a, b) -> i_F covers the sphere twice on the torus [-pi, pi)^2
(``(a + pi, pi - b)`` gives the same i_F), so a function of the flow direction is a smooth doubly periodic
function of (a, b); it is stored as uniform periodic cubic B-spline coefficients on that torus (C^2, so
RK4 sees a smooth right-hand side).

Coefficient layout: ``coeffs[i, j, m, c]`` -- angle nodes i (a), j (b), basis term m (the speed-ratio
B-spline term times the incident / re-emitted part of each material, see the model), channel c (force x, y,
z, torque x, y, z per unit dynamic pressure). The caller contracts m with time-dependent weights: given as
values (:func:`database_loads`) or as the cubic-spline track the closed loop interpolates them from
(:func:`database_loads_track`, which reuses the contraction over a track interval).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def flow_angles(ix, iy, iz):
    """``(a, b)`` (rad) of the unit upstream direction (module docstring)."""
    return math.atan2(iz, ix), math.asin(max(-1.0, min(1.0, iy)))


@njit(cache=True, inline="always")
def _cubic_weights(u):
    """Uniform cubic B-spline weights of nodes i-1, i, i+1, i+2 at fraction u in [0, 1) past node i."""
    v = 1.0 - u
    u2 = u * u
    u3 = u2 * u
    return v * v * v / 6.0, (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0, (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0, u3 / 6.0


@njit(cache=True, error_model="numpy", inline="always")
def _contract(coeffs, ia, ib, weights, k, out, slot):
    """``out[slot, 4 p + q, c] = sum_m weights[m, k] coeffs[ia - 1 + p, ib - 1 + q, m, c]`` over the
    4 x 4 stencil from node (ia - 1, ib - 1) (periodic): the weight contraction of the stencil, m in order."""
    n_a = coeffs.shape[0]
    n_b = coeffs.shape[1]
    n_terms = coeffs.shape[2]
    for p in range(4):
        row = (ia - 1 + p) % n_a
        for q in range(4):
            col = (ib - 1 + q) % n_b
            out0 = out1 = out2 = out3 = out4 = out5 = 0.0
            for m in range(n_terms):
                wm = weights[m, k]
                out0 += wm * coeffs[row, col, m, 0]
                out1 += wm * coeffs[row, col, m, 1]
                out2 += wm * coeffs[row, col, m, 2]
                out3 += wm * coeffs[row, col, m, 3]
                out4 += wm * coeffs[row, col, m, 4]
                out5 += wm * coeffs[row, col, m, 5]
            node = 4 * p + q
            out[slot, node, 0] = out0
            out[slot, node, 1] = out1
            out[slot, node, 2] = out2
            out[slot, node, 3] = out3
            out[slot, node, 4] = out4
            out[slot, node, 5] = out5


@njit(cache=True, error_model="numpy", inline="always")
def _stencil_sum(ta, tb, ia, ib, nodes, slot):
    """Bicubic B-spline sum of the contracted stencil ``nodes[slot]`` (16, 6) at the node coordinates
    (ta, tb) = (a + pi, b + pi) / step, first node (ia, ib) = floor(ta, tb); the 6 channels."""
    wa = _cubic_weights(ta - ia)
    wb = _cubic_weights(tb - ib)
    out0 = out1 = out2 = out3 = out4 = out5 = 0.0
    for p in range(4):
        for q in range(4):
            w = wa[p] * wb[q]
            node = 4 * p + q
            out0 += w * nodes[slot, node, 0]
            out1 += w * nodes[slot, node, 1]
            out2 += w * nodes[slot, node, 2]
            out3 += w * nodes[slot, node, 3]
            out4 += w * nodes[slot, node, 4]
            out5 += w * nodes[slot, node, 5]
    return out0, out1, out2, out3, out4, out5


@njit(cache=True, error_model="numpy", inline="always")
def _stencil(ix, iy, iz, step):
    """(ta, tb, ia, ib): node coordinates of the flow angles of ``(ix, iy, iz)`` and the stencil's base node."""
    a, b = flow_angles(ix, iy, iz)
    ta = (a + math.pi) / step
    tb = (b + math.pi) / step
    return ta, tb, int(math.floor(ta)), int(math.floor(tb))


@njit(cache=True, error_model="numpy")
def database_loads(ix, iy, iz, coeffs, step, weights):
    """Force and torque per unit dynamic pressure (fx, fy, fz, tx, ty, tz) for unit upstream direction
    ``(ix, iy, iz)``: ``sum_m weights[m] * S_m(a, b)`` with S_m the periodic bicubic spline of
    ``coeffs[:, :, m, :]`` on nodes ``-pi + k * step`` (rad) in both angles (allocates its stencil buffer;
    the closed loop calls :func:`database_loads_track`)."""
    return database_loads_into(ix, iy, iz, coeffs, step, weights, np.empty((weights.shape[0], 1)),
                               np.empty((1, 16, 6)))


@njit(cache=True, error_model="numpy")
def database_loads_into(ix, iy, iz, coeffs, step, weights, column, nodes):
    """:func:`database_loads` with its buffers given: ``column`` (M, 1) and ``nodes`` (1, 16, 6) (no allocation,
    so a plant of the closed loop can call it)."""
    ta, tb, ia, ib = _stencil(ix, iy, iz, step)
    for m in range(weights.shape[0]):
        column[m, 0] = weights[m]
    _contract(coeffs, ia, ib, column, 0, nodes, 0)
    return _stencil_sum(ta, tb, ia, ib, nodes, 0)


@njit(cache=True, error_model="numpy", _nrt=False)
def database_loads_track(ix, iy, iz, coeffs, step, track, t0, track_step, t, work, key):
    """:func:`database_loads` with the weights of a cubic-spline track in time: ``weights[m]`` at time ``t``
    (s) is channel m of the spline coefficients ``track`` (intervals, M, 4; the layout of
    ``kernels/interpolation.py``, grid ``t0 + i track_step``), ``c0 + tau (c1 + tau (c2 + tau c3))`` on
    interval i.

    The loads are linear in the weights, so on one interval and one stencil they are a cubic in tau whose
    coefficients are the stencil contracted with each of the four coefficient vectors: ``work[k]`` (k = 0..3,
    (16, 6) each) for ``key`` = [interval, first node a, first node b, tau] (4,; NaN-filled = empty), and
    ``work[4]`` the stencil at ``tau = key[3]``. So the 16 x M x 6 weight contraction is done four times per
    (interval, stencil) instead of once per distinct time (the closed loop's RK4 asks for two times per step;
    a track interval spans several steps), and a new time costs one cubic per stencil value. The same
    loads as :func:`database_loads` with the spline's weights up to rounding (the sums are reordered).
    Allocation-free (compiled with ``_nrt=False`` for the mesh plant's derivative, which calls it)."""
    ta, tb, ia, ib = _stencil(ix, iy, iz, step)
    intervals = track.shape[0]
    x = (t - t0) / track_step  # the interval and offset of kernels/interpolation.cubic_evaluate
    i = min(max(int(math.floor(x)), 0), intervals - 1)
    tau = t - (t0 + i * track_step)
    if not (key[0] == i and key[1] == ia and key[2] == ib):
        key[0], key[1], key[2], key[3] = i, ia, ib, math.nan
        weights = track[i]
        for k in range(4):
            _contract(coeffs, ia, ib, weights, k, work, k)
    if not key[3] == tau:
        key[3] = tau
        for node in range(16):
            for c in range(6):
                work[4, node, c] = work[0, node, c] + tau * (work[1, node, c] + tau * (work[2, node, c]
                                                                                      + tau * work[3, node, c]))
    return _stencil_sum(ta, tb, ia, ib, work, 4)
