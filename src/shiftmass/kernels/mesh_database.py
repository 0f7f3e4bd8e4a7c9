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
z, torque x, y, z per unit dynamic pressure). The caller contracts m with time-dependent weights.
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


@njit(cache=True, error_model="numpy")
def database_loads(ix, iy, iz, coeffs, step, weights):
    """Force and torque per unit dynamic pressure (fx, fy, fz, tx, ty, tz) for unit upstream direction
    ``(ix, iy, iz)``: ``sum_m weights[m] * S_m(a, b)`` with S_m the periodic bicubic spline of
    ``coeffs[:, :, m, :]`` on nodes ``-pi + k * step`` (rad) in both angles (allocates its stencil buffers;
    the closed loop calls :func:`database_loads_kept`)."""
    return database_loads_kept(ix, iy, iz, coeffs, step, weights, np.empty((16, 6)),
                               np.full(2 + weights.shape[0], np.nan))


@njit(cache=True, error_model="numpy")
def database_loads_kept(ix, iy, iz, coeffs, step, weights, nodes, key):
    """:func:`database_loads` keeping the weight contraction of the 4 x 4 stencil: ``nodes`` (16, 6) holds
    ``sum_m weights[m] coeffs[node, m, :]`` of the stencil nodes for ``key`` = [first node a, first node b,
    weights...] (2 + M,; NaN-filled = empty). A call with the stencil and weights of the previous one --
    RK4's two mid stages share the time, so do the end of one step and the start of the next -- costs
    16 x 6 multiply-adds instead of 16 x M x 6. Bit-identical to the contraction done afresh."""
    a, b = flow_angles(ix, iy, iz)
    n_a = coeffs.shape[0]
    n_b = coeffs.shape[1]
    ta = (a + math.pi) / step
    tb = (b + math.pi) / step
    ia = int(math.floor(ta))
    ib = int(math.floor(tb))
    n_terms = weights.shape[0]
    same = key[0] == ia and key[1] == ib
    if same:
        for m in range(n_terms):
            if key[2 + m] != weights[m]:
                same = False
                break
    if not same:
        key[0], key[1] = ia, ib
        for m in range(n_terms):
            key[2 + m] = weights[m]
        for p in range(4):
            row = (ia - 1 + p) % n_a
            for q in range(4):
                col = (ib - 1 + q) % n_b
                out0 = out1 = out2 = out3 = out4 = out5 = 0.0
                for m in range(n_terms):
                    wm = weights[m]
                    out0 += wm * coeffs[row, col, m, 0]
                    out1 += wm * coeffs[row, col, m, 1]
                    out2 += wm * coeffs[row, col, m, 2]
                    out3 += wm * coeffs[row, col, m, 3]
                    out4 += wm * coeffs[row, col, m, 4]
                    out5 += wm * coeffs[row, col, m, 5]
                node = nodes[4 * p + q]
                node[0], node[1], node[2], node[3], node[4], node[5] = out0, out1, out2, out3, out4, out5
    wa = _cubic_weights(ta - ia)
    wb = _cubic_weights(tb - ib)
    out0 = out1 = out2 = out3 = out4 = out5 = 0.0
    for p in range(4):
        for q in range(4):
            w = wa[p] * wb[q]
            node = nodes[4 * p + q]
            out0 += w * node[0]
            out1 += w * node[1]
            out2 += w * node[2]
            out3 += w * node[3]
            out4 += w * node[4]
            out5 += w * node[5]
    return out0, out1, out2, out3, out4, out5
