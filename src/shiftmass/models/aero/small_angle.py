"""Small-angle aerodynamic force and torque of the sphere host (paper Eqs. 33-34), for the estimator.

Near the target attitude (body roll, pitch, yaw and the flow pitch, yaw all small) the attitude of the
body relative to the flow frame F is approximated by ``phi' = -phi``, ``theta' = theta_flow - theta``,
``psi' = psi_flow - psi`` (rad). The neglected terms are second order in the angles: the absolute error
of the force over D and of the torque over D d_c both shrink as the square of the angle.
Body axes B0, SI units; ``d_c`` > 0 when the CoM leads the sphere centre (conventions: centre at
``-d_c i``), which makes the torque restoring (d_p = d_c > 0).
"""

from __future__ import annotations

import numpy as np


def relative_flow_angles(roll, pitch, yaw, flow_pitch, flow_yaw):
    """Small-angle Euler angles ``(phi', theta', psi')`` (rad) of the body relative to the flow frame."""
    return -np.asarray(roll), np.asarray(flow_pitch) - pitch, np.asarray(flow_yaw) - yaw


def force(drag, theta_rel, psi_rel) -> np.ndarray:
    """Eq. (33): ``F ~ D [-1, -psi', theta']`` (N, body axes) for drag D (N); angles in rad."""
    return drag * np.stack(np.broadcast_arrays(-1.0, -np.asarray(psi_rel, dtype=float),
                                               np.asarray(theta_rel, dtype=float)), axis=-1)


def torque(drag, com_offset, theta_rel, psi_rel) -> np.ndarray:
    """Eq. (34): ``tau ~ D [0, theta' d_c, psi' d_c]`` (N m, body axes, about the CoM); d_c in m."""
    scale = drag * com_offset
    return np.stack(np.broadcast_arrays(0.0, scale * np.asarray(theta_rel, dtype=float),
                                        scale * np.asarray(psi_rel, dtype=float)), axis=-1)
