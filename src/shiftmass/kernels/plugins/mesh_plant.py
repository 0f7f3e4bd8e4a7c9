"""Plant: mesh host (your own spacecraft) carrying N masses sliding along fixed body axes; aerodynamics from
the mesh's shadowed-Sentman database interpolated in the loop, plus the box plant's gravity gradient,
magnetorquers, residual dipole and solar pressure (``kernels/plugins/box_plant.py``, same state and input).

Truth channels ``env`` (built by ``simulation/mesh_host.py``):

=========  =====================  ====================================================================
index      channel                meaning
=========  =====================  ====================================================================
0:14       as ``box_plant``       v_rel (ECI), dynamic pressure q, r, B, solar pressure, shadow margin
=========  =====================  ====================================================================

The database term weights c_m (``MeshDatabase.term_weights`` per sample: the mixture's speed-ratio B-spline
basis times [1, (v_r/v_inf)_p]) are not loop channels: the plant reads their cubic-spline coefficients on the
same environment grid from its parameters (``simulation/mesh_host.MeshTruthTrack``), so the database
contraction is reused over a track interval (``database_loads_track``) and the loop interpolates 14 channels.

Per derivative: i_F = R_BI v_rel / |v_rel| in B0; the database gives force and torque about the mesh
origin per unit q (``kernels/mesh_database.py``, a 4 x 4 periodic bicubic stencil in the flow angles);
the torque about the host CoM (the B0 origin) is ``T_o + o x F`` with ``o`` the mesh origin in B0.

Parameters ``p``: entries 0-20 as ``box_plant`` (``normals``, ``areas``, ``centroids`` are the mesh facets in
B0, used for the lit cross-section of the solar pressure; ``centre`` the point the solar force acts at),
then ``coeffs`` (database coefficients), ``step`` (rad, a (1,) array), ``origin`` (mesh origin in B0, m), the
scratch ``work`` (5, 16, 6) and ``key`` (4,) of ``database_loads_track`` (NaN-filled at the start of a run),
the weights' spline coefficients ``weights`` (intervals, M, 4) and their grid ``[t0, step]`` (s).

``derivative`` and ``record`` are compiled without numba's reference counting (``_nrt=False``): each array
taken from the parameter tuple otherwise costs an atomic incref/decref pair (measured ≈ 180 ns of a
≈ 700 ns derivative). They never allocate, and what they call inherits the flag, so nothing on their path
may allocate (numba then refuses to compile). The closed loop itself is now compiled so as well
(``kernels/closed_loop.py``), which makes the flag matter only when they are called outside it.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.mesh_database import database_loads_track
from shiftmass.kernels.plugins import box_plant
from shiftmass.kernels.plugins.sphere_plant import record_state
from shiftmass.kernels.rotations import quat_rotate_xyz

V_REL, DYNAMIC_PRESSURE = 0, 3
"""First index of the channels this plugin reads itself (the rest as ``box_plant``)."""

post_step = box_plant.post_step
"""Renormalise q; status 2 for |ω| > omega_max or travel beyond the limits (shared parameter layout)."""


@njit(cache=True, error_model="numpy", inline="always")
def aero_load(t, y, env, p):
    """Interpolated aerodynamic force (N, into ``p[13]``) and torque about the host CoM (N·m, into ``p[12]``)
    at time ``t`` (s)."""
    tau, force, coeffs, step, origin, work, key, weights, grid = (p[12], p[13], p[21], p[22], p[23], p[24], p[25],
                                                                p[26], p[27])
    vx, vy, vz = quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), env[V_REL], env[V_REL + 1], env[V_REL + 2])
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    q = env[DYNAMIC_PRESSURE]
    fx, fy, fz, tx, ty, tz = database_loads_track(vx / speed, vy / speed, vz / speed, coeffs, step[0], weights, grid[0],
                                                  grid[1], t, work, key)
    fx, fy, fz = q * fx, q * fy, q * fz
    force[0], force[1], force[2] = fx, fy, fz
    tau[0] = q * tx + origin[1] * fz - origin[2] * fy
    tau[1] = q * ty + origin[2] * fx - origin[0] * fz
    tau[2] = q * tz + origin[0] * fy - origin[1] * fx


@njit(cache=True, error_model="numpy", _nrt=False)
def derivative(t, y, u, env, p, dy):
    """ẏ (Eq. 17) under the database aerodynamics, gravity gradient, magnetorquers and disturbances."""
    aero_load(t, y, env, p)
    box_plant.loaded_derivative(y, u, env, p, dy)


@njit(cache=True, error_model="numpy", _nrt=False)
def record(t, y, u, env, nav, p, row):
    """Output row as ``box_plant.record``: Euler 3-2-1 relative to the orbit frame, ω, s, ṡ, magnetorquer torque,
    aerodynamic torque about the host CoM."""
    n_masses = p[2].shape[0]
    tau, r_ib, r_ob = p[12], p[14], p[15]
    base = record_state(y, nav, n_masses, r_ib, r_ob, row)
    row[base], row[base + 1], row[base + 2] = box_plant.magnetic_torque(y, u, env, p)
    aero_load(t, y, env, p)
    for c in range(3):
        row[base + 3 + c] = tau[c]
