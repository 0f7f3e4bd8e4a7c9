"""Mass driver: a discrete PID position servo per shifting mass with speed and acceleration limits and
braking before the travel ends (paper, "Shifting mass driver": limits R/10 m/s² and R m/s for the sphere).

Each update sets the acceleration held until the next one:
``a = ω² (s_ref − s) + k_i ∫(s_ref − s) dt − 2 ζ ω ṡ``, clipped to ±a_max, reduced so that |ṡ| stays
≤ v_max over the update interval, and replaced by full braking when, after holding it for the update
interval h, the stopping distance ṡ²/(2 a_max) would exceed the remaining travel. The driver period must
stay well below the travel time √(range / a_max), or the mass can still overrun its stops between updates
(the plant then flags the sample). Parameters ``p = (omega, damping, integral_gain, a_max, v_max, s_min,
s_max, first, lag)`` with ``first`` the index of s_1 in the plant state (travels then rates follow) and
``lag`` the time constant (s, 0 = none) of a first-order lag between the commanded and the followed
reference, s_f ← s_f + (1 − e^(−h/lag)) (s_ref − s_f); ``state`` (2N + 2,) holds the error integrals, the
lagged references, and the h of the last update with its 1 − e^(−h/lag) (the exponential is taken again only
when h changes: it was half the update's cost, and the update runs at every step of a 1 Hz loop). The other
actuator commands are passed through.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy")
def step(h, y, command, p, state, u):
    """Update the held input ``u = [s̈ (N), τ_act (3), …]`` from the command ``[s_ref (N), τ_act (3), …]``."""
    omega, damping, integral_gain, a_max, v_max, s_min, s_max, first, lag = p
    n_masses = s_min.shape[0]
    cache = 2 * n_masses  # state[cache]: the h of the last update, state[cache + 1]: its 1 - e^(-h/lag)
    if lag == 0.0:
        follow = 1.0
    elif h == state[cache]:
        follow = state[cache + 1]
    else:
        follow = 1.0 - math.exp(-h / lag)
        state[cache], state[cache + 1] = h, follow
    for n in range(n_masses):
        s = y[first + n]
        v = y[first + n_masses + n]
        reference = command[n]
        if lag > 0.0:  # first-order lag of the reference: the driver electronics' response
            state[n_masses + n] += follow * (command[n] - state[n_masses + n])
            reference = state[n_masses + n]
        error = reference - s
        state[n] += error * h
        a = omega * omega * error + integral_gain * state[n] - 2.0 * damping * omega * v
        a = min(max(a, -a_max), a_max)
        v_next = v + a * h
        if v_next > v_max:
            a = (v_max - v) / h
        elif v_next < -v_max:
            a = (-v_max - v) / h
        a = min(max(a, -a_max), a_max)
        v_end = v + a * h
        s_end = s + (v + 0.5 * a * h) * h
        stopping = v_end * v_end / (2.0 * a_max)
        if v_end > 0.0 and s_end + stopping >= s_max[n]:
            a = -a_max
        elif v_end < 0.0 and s_end - stopping <= s_min[n]:
            a = a_max
        u[n] = a
    for c in range(n_masses, u.shape[0]):  # the other actuator commands (3, or 6 with reaction wheels)
        u[c] = command[c]
