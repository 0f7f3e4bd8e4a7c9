"""Controller: PID on the yaw angle commanding the travel of one shifting mass (paper Eqs. 38–42), with
back-calculation anti-windup.

``v = −(k_p ψ + k_i ∫ψ dt + k_d ψ̇)``, ``s_ref = clip(v, s_min, s_max)``; ``state = [∫ψ dt]``. While the
command is clipped the integral is driven back by ``(v − s_ref) / (k_i T_t)`` (back-calculation, Åström &
Hägglund): in discrete form it loses ``tracking (v − s_ref) / k_i`` per update, ``tracking = period/T_t``
(≤ 1; 0 disables the anti-windup), so the unclipped command follows the limit instead of running away and
the loop leaves saturation without an integrator overshoot. The controller sees ψ and ψ̇ (perfect
attitude determination) and nothing of the truth environment. Parameters ``p = (k_p, k_i, k_d, period,
s_min, s_max, tracking)`` (m/rad, m/(rad s), m s/rad, s, m, m, –). Command ``[s_ref, 0, 0, 0]``.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """One PID update at the controller rate (the integral advances by the current error × period, then
    back-calculation removes what the travel limit did not let through)."""
    kp, ki, kd, period, s_min, s_max, tracking = p
    state[0] += y[0] * period
    wanted = -(kp * y[0] + ki * state[0] + kd * y[1])
    travel = min(max(wanted, s_min[0]), s_max[0])
    if ki != 0.0:
        state[0] += tracking * (wanted - travel) / ki
    command[0] = travel
    command[1] = 0.0
    command[2] = 0.0
    command[3] = 0.0
