"""Controller: PID on the yaw angle commanding the travel of one shifting mass (paper Eqs. 38–42).

``s_ref = −(k_p ψ + k_i ∫ψ dt + k_d ψ̇)``, clipped to the travel limits; ``state = [∫ψ dt]``. The
controller sees ψ and ψ̇ (perfect attitude determination) and nothing of the truth environment.
Parameters ``p = (k_p, k_i, k_d, period, s_min, s_max)`` (m/rad, m/(rad s), m s/rad, s). Command
``[s_ref, 0, 0, 0]``.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """One PID update at the controller rate (the integral advances by the current error × period)."""
    kp, ki, kd, period, s_min, s_max = p
    state[0] += y[0] * period
    command[0] = min(max(-(kp * y[0] + ki * state[0] + kd * y[1]), s_min[0]), s_max[0])
    command[1] = 0.0
    command[2] = 0.0
    command[3] = 0.0
