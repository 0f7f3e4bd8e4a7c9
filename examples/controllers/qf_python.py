"""Worked example of a controller written in Python: the paper's quaternion feedback (Eq. 43) with the
torque-optimal steering of the masses (Eqs. 45–46 generalised), in numpy.

Run it with ``shiftmass.simulation.python_controller.simulate_python`` (see docs/engine.md, "Python
controllers"): ``PythonController(step, parameters)`` with ``parameters`` the tuple of the compiled
controller (``QuaternionFeedback.parameters()``), so both fly the same design. The signature is the one of
a compiled kernel, ``step(t, y, nav, p, state, command)``: ``y`` the plant state [q_IB (4), ω (3, rad/s,
body), travels, speeds], ``nav`` = [r (3, m), v (3, m/s), B (3, T)] in ECI, ``command`` written in place:
[s_ref (N, m), τ_act (3, N·m)]. To port it to a compiled plugin, replace the numpy calls by scalar loops
(as in ``kernels/plugins/quaternion_feedback.py``), move every scratch array (here r_ib, r_ob, q_ob, travel, rest
and the steering's ``workspace(n)``) into the parameters (the compiled loop runs without reference counting, so a
compiled plugin must not allocate) and decorate ``step`` with ``numba.njit``.
"""

from __future__ import annotations

import math

import numpy as np

from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import dcm_to_quat, quat_rotate_xyz
from shiftmass.kernels.steering import COMPLEMENT_AXIS, COMPLEMENT_NONE, SHARE_FLOOR, steer, workspace


def step(t, y, nav, p, state, command):
    """One update of the quaternion feedback at the controller rate."""
    inertia, kp, kd, centre, drag_scale, total_mass, influence, home_moment, s_min, s_max, roll_limit = p[:11]
    n = s_min.shape[0]
    conj = (y[0], -y[1], -y[2], -y[3])  # q_BI: rotates ECI vectors into the body
    r_ib, r_ob, q_ob = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(4)
    orbit_rate = attitude_in_orbit_frame(y[0:4], nav, r_ib, r_ob)  # fills R_OB; returns h/|r|² (ECI)
    dcm_to_quat(r_ob, q_ob)  # q_OB, scalar part ≥ 0: the shortest rotation to the orbit frame
    w0, w1, w2 = float(y[4]), float(y[5]), float(y[6])
    ox, oy, oz = quat_rotate_xyz(conj, *orbit_rate)  # ω_target: the orbit-frame rate (body)
    ex, ey, ez = w0 - ox, w1 - oy, w2 - oz  # rate error
    v = nav[3:6]
    speed = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    scale = -drag_scale * speed
    fx, fy, fz = quat_rotate_xyz(conj, scale * v[0], scale * v[1], scale * v[2])  # estimated force (body)
    cx, cy, cz = centre
    ax, ay, az = cy * fz - cz * fy, cz * fx - cx * fz, cx * fy - cy * fx  # estimated aero torque about the CoM
    # Eq. (43): T = −kp I q_e − kd I ω_e + ω × I ω − τ̂_aero, sums written out in the kernel's order so that
    # both round alike (a detumbling loop amplifies a 1-ulp difference of the command to ~5e-9 in 4 orbits)
    i = inertia.tolist()
    px, py, pz = kp * q_ob[1] + kd * ex, kp * q_ob[2] + kd * ey, kp * q_ob[3] + kd * ez
    gx = i[0][0] * w0 + i[0][1] * w1 + i[0][2] * w2
    gy = i[1][0] * w0 + i[1][1] * w1 + i[1][2] * w2
    gz = i[2][0] * w0 + i[2][1] * w1 + i[2][2] * w2
    torque = np.array([-(i[0][0] * px + i[0][1] * py + i[0][2] * pz) + (w1 * gz - w2 * gy) - ax,
                       -(i[1][0] * px + i[1][1] * py + i[1][2] * pz) + (w2 * gx - w0 * gz) - ay,
                       -(i[2][0] * px + i[2][1] * py + i[2][2] * pz) + (w0 * gy - w1 * gx) - az])
    force = np.array([fx, fy, fz])
    travel, rest = np.zeros(n), np.zeros(3)
    complement = COMPLEMENT_AXIS if roll_limit > 0.0 else COMPLEMENT_NONE
    steer(torque, force, total_mass, influence, home_moment, s_min, s_max, complement, np.array([1.0, 0.0, 0.0]),
          SHARE_FLOOR, travel, rest, workspace(n))
    command[:n] = travel
    command[n] = min(max(rest[0], -roll_limit), roll_limit)
    command[n + 1:n + 3] = 0.0
