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
    ``coeffs[:, :, m, :]`` on nodes ``-pi + k * step`` (rad) in both angles."""
    a, b = flow_angles(ix, iy, iz)
    n_a = coeffs.shape[0]
    n_b = coeffs.shape[1]
    ta = (a + math.pi) / step
    tb = (b + math.pi) / step
    ia = int(math.floor(ta))
    ib = int(math.floor(tb))
    wa = _cubic_weights(ta - ia)
    wb = _cubic_weights(tb - ib)
    out0 = out1 = out2 = out3 = out4 = out5 = 0.0
    n_terms = weights.shape[0]
    for p in range(4):
        row = (ia - 1 + p) % n_a
        for q in range(4):
            col = (ib - 1 + q) % n_b
            w = wa[p] * wb[q]
            for m in range(n_terms):
                wm = w * weights[m]
                out0 += wm * coeffs[row, col, m, 0]
                out1 += wm * coeffs[row, col, m, 1]
                out2 += wm * coeffs[row, col, m, 2]
                out3 += wm * coeffs[row, col, m, 3]
                out4 += wm * coeffs[row, col, m, 4]
                out5 += wm * coeffs[row, col, m, 5]
    return out0, out1, out2, out3, out4, out5
