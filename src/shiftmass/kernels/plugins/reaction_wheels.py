"""Plant: a sphere or box host with shifting masses (``sphere_plant`` / ``box_plant``) carrying three reaction
wheels along the body axes i, j, k.

State ``y = [q_IB (4), ω (3), s (N), ṡ (N), h_w (3)]``: the base plant's state followed by the wheels' spin
angular momentum relative to the body, h_w = J_w Ω (N·m·s, B0 components; wheel n spins about body axis n).
Input ``u = [s̈ (N), actuator (3), τ_w (3)]``: the base plant's input (ideal torque for the sphere, magnetorquer
dipole for the box) followed by the commanded wheel-motor torques (N·m), held over the step (zero-order hold).

Dynamics. The wheels' mass and their inertia at rest belong to the host (its mass and inertia); what they
add is their spin momentum h_w, a free vector. The total angular momentum about the system CoM is
H = H_sys + h_w, so its inertial derivative gives (Euler, body components)

    Ḣ_sys|_B + ω × H_sys = τ_ext − ḣ_w|_B − ω × h_w,      ḣ_w|_B = τ_w,

i.e. the base plant's equation (Eq. 17, with the moving masses) with the internal torque −τ_w − ω × h_w added
to its external torque, and ḣ_w = τ_w integrated as a state by the same RK4 step (exact under the held torque:
ḣ_w is constant over the step unless a limit engages). With no external torque H (inertial components) is
conserved whatever the wheels do; tests/test_wheels.py checks that to integration precision.

Limits (per wheel): the applied torque is the command clipped to ±``tau_max``; at the speed limit, |h_w| ≥
``h_max`` = J_w Ω_max, the motor torque that would spin the wheel faster is cut (the wheel can still be
slowed), so |h_w| exceeds h_max by at most one step's τ_max dt.

Parameters ``p = (base, (tau_max (3,), h_max (3,)), held)`` with ``base`` the parameter tuple of the base plant
and ``held`` a scratch array of length N + 3.

Output row: the base plant's row, then h_w (3, N·m·s), the applied wheel torque τ_w (3, N·m) and the
magnetorquer dipole (3, A·m²): for the box the held dipole input; for the sphere (ideal torque input) the
minimum-norm dipole B_B × τ_act / |B_B|² whose torque m × B_B is the actuator torque when that torque is ⟂ B
(as the magnetorquer mode of the controllers commands it), with the truth field of the disturbance channels
(NaN when the truth channels carry no field).
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.plugins import box_plant, sphere_plant
from shiftmass.kernels.rotations import quat_rotate_xyz

INLINE_IN_LOOP = ("sphere_derivative",)
"""Kernels the closed loop compiles into itself instead of calling them (``kernels/closed_loop.py``): the sphere's,
whose call handed the nested parameter tuple (the sphere plant's and the limits) over at every stage; inlined, the
savings study's 4-orbit sphere runs take 18–19 ms instead of 24–27 ms (same machine, interleaved, the same bits).
The box's stays a call: its Sentman sum dominates and inlining it doubled the first compilation for no
measurable gain."""

WHEELS = 3
"""Wheel states appended to the base plant state (and wheel torques appended to its input)."""


@njit(cache=True, error_model="numpy", inline="always")
def applied_torque(y, u, limits, first_h, first_u, k):
    """Motor torque of wheel k (N·m): the command u[first_u + k] clipped to ±tau_max, and cut when it would
    drive |h_w| beyond h_max."""
    tau_max, h_max = limits[0], limits[1]
    torque = min(max(u[first_u + k], -tau_max[k]), tau_max[k])
    h = y[first_h + k]
    if (h >= h_max[k] and torque > 0.0) or (h <= -h_max[k] and torque < 0.0):
        torque = 0.0
    return torque


@njit(cache=True, error_model="numpy", inline="always")
def wheel_reaction(y, u, limits, first_h, first_u):
    """(τ_w (3-tuple), body reaction −τ_w − ω × h_w (3-tuple)), N·m, B0."""
    t0 = applied_torque(y, u, limits, first_h, first_u, 0)
    t1 = applied_torque(y, u, limits, first_h, first_u, 1)
    t2 = applied_torque(y, u, limits, first_h, first_u, 2)
    w0, w1, w2 = y[4], y[5], y[6]
    h0, h1, h2 = y[first_h], y[first_h + 1], y[first_h + 2]
    return (t0, t1, t2), (-t0 - (w1 * h2 - w2 * h1), -t1 - (w2 * h0 - w0 * h2), -t2 - (w0 * h1 - w1 * h0))


@njit(cache=True, error_model="numpy", _nrt=False)
def sphere_derivative(t, y, u, env, p, dy):
    """ẏ of the sphere plant (``sphere_plant.derivative_disturbed``: the disturbances when their channels are
    present) with the wheels' reaction added to the actuator torque, and ḣ_w = τ_w."""
    base, limits, held = p[0], p[1], p[2]
    n_masses = base[2].shape[0]
    first_h = 7 + 2 * n_masses
    first_u = n_masses + 3
    torque, reaction = wheel_reaction(y, u, limits, first_h, first_u)
    for i in range(n_masses + 3):
        held[i] = u[i]
    for c in range(3):
        held[n_masses + c] += reaction[c]
    sphere_plant.derivative_disturbed(t, y, held, env, base, dy)
    for c in range(3):
        dy[first_h + c] = torque[c]


@njit(cache=True, error_model="numpy", _nrt=False)
def box_derivative(t, y, u, env, p, dy):
    """ẏ of the box plant (Sentman panels, gravity gradient, magnetorquers, disturbances) with the wheels'
    reaction added to the aerodynamic torque before the rest of the load, and ḣ_w = τ_w."""
    base, limits = p[0], p[1]
    n_masses = base[2].shape[0]
    first_h = 7 + 2 * n_masses
    torque, reaction = wheel_reaction(y, u, limits, first_h, n_masses + 3)
    box_plant.aero_load(y, env, base)
    tau = base[12]
    for c in range(3):
        tau[c] += reaction[c]
    box_plant.loaded_derivative(y, u, env, base, dy)
    for c in range(3):
        dy[first_h + c] = torque[c]


@njit(cache=True, error_model="numpy")
def post_step(y, p):
    """The base plant's check (renormalised q; rate and travel envelope), shared by both hosts."""
    return sphere_plant.post_step(y, p[0])


@njit(cache=True, error_model="numpy", inline="always")
def _wheel_columns(y, u, p, row):
    """h_w and the applied τ_w after the base plant's columns; returns (N, index of the dipole columns)."""
    limits = p[1]
    n_masses = p[0][2].shape[0]
    first_h = 7 + 2 * n_masses
    width = 12 + 2 * n_masses
    for c in range(3):
        row[width + c] = y[first_h + c]
        row[width + 3 + c] = applied_torque(y, u, limits, first_h, n_masses + 3, c)
    return n_masses, width + 6


@njit(cache=True, error_model="numpy")
def sphere_record(t, y, u, env, nav, p, row):
    """The sphere plant's row, then h_w, τ_w and the magnetorquer dipole of the actuator torque."""
    sphere_plant.record(t, y, u, env, nav, p[0], row)
    n_masses, column = _wheel_columns(y, u, p, row)
    if env.shape[0] > sphere_plant.FIELD + 2:
        f = sphere_plant.FIELD
        bx, by, bz = quat_rotate_xyz((y[0], -y[1], -y[2], -y[3]), env[f], env[f + 1], env[f + 2])
        b2 = bx * bx + by * by + bz * bz
        tx, ty, tz = u[n_masses], u[n_masses + 1], u[n_masses + 2]
        row[column] = (by * tz - bz * ty) / b2
        row[column + 1] = (bz * tx - bx * tz) / b2
        row[column + 2] = (bx * ty - by * tx) / b2
    else:
        for c in range(3):
            row[column + c] = math.nan


@njit(cache=True, error_model="numpy")
def box_record(t, y, u, env, nav, p, row):
    """The box plant's row, then h_w, τ_w and the held magnetorquer dipole."""
    box_plant.record(t, y, u, env, nav, p[0], row)
    n_masses, column = _wheel_columns(y, u, p, row)
    for c in range(3):
        row[column + c] = u[n_masses + c]
