"""Second formulation of the mesh plant's in-loop aerodynamics for tests: the database term weights evaluated
from their spline at every derivative (``kernels/interpolation.cubic_evaluate``, the values the loop used to
interpolate as truth channels) and contracted afresh by the stateless ``database_loads`` -- the per-time
contraction the plant did before it reused the contraction over a track interval. Same parameters and
channels as ``kernels/plugins/mesh_plant.py`` (its ``record`` is the plant's), plus its own scratch after them
(``reference_scratch``: the closed loop runs without reference counting, so a plant must not allocate)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shiftmass.kernels.interpolation import cubic_evaluate
from shiftmass.kernels.mesh_database import database_loads_into
from shiftmass.kernels.plugins import box_plant
from shiftmass.kernels.rotations import quat_rotate_xyz


@njit(cache=True, error_model="numpy")
def aero_load(t, y, env, p):
    tau, force, coeffs, step, origin, weights, grid = p[12], p[13], p[21], p[22], p[23], p[26], p[27]
    values, linear, column, nodes = p[28], p[29], p[30], p[31]
    cubic_evaluate(weights, grid[0], grid[1], linear, t, values)
    vx, vy, vz = quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), env[0], env[1], env[2])
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    q = env[3]
    fx, fy, fz, tx, ty, tz = database_loads_into(vx / speed, vy / speed, vz / speed, coeffs, step[0], values,
                                                 column, nodes)
    fx, fy, fz = q * fx, q * fy, q * fz
    force[0], force[1], force[2] = fx, fy, fz
    tau[0] = q * tx + origin[1] * fz - origin[2] * fy
    tau[1] = q * ty + origin[2] * fx - origin[0] * fz
    tau[2] = q * tz + origin[0] * fy - origin[1] * fx


@njit(cache=True, error_model="numpy")
def derivative(t, y, u, env, p, dy):
    aero_load(t, y, env, p)
    box_plant.loaded_derivative(y, u, env, p, dy)


def reference_scratch(weights):
    """The scratch entries the reference plant reads after the mesh plant's parameters, for the term weights'
    spline coefficients ``weights`` (intervals, M, 4): values (M,), the linear mask (M,), column (M, 1), nodes."""
    m = weights.shape[1]
    return (np.empty(m), np.zeros(m, dtype=np.bool_), np.empty((m, 1)), np.empty((1, 16, 6)))
