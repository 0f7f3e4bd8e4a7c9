"""Open-loop propagation with prescribed sinusoidal mass travels (demonstrations, verification).

Travel of mass n: ``s_n(t) = A_n sin(Ω_n t + φ_n)``; its acceleration is sampled exactly at the RK4 stage
times, so the integration error is the integrator's alone (4th order).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from shiftmass.kernels.multibody import slider_angular_momentum, slider_rk4_step


@njit(cache=True)
def sinusoidal_acceleration(t, amplitude, frequency, phase, out):
    """s̈_n(t) = −A_n Ω_n² sin(Ω_n t + φ_n) into ``out`` (m/s²)."""
    for n in range(amplitude.shape[0]):
        out[n] = -amplitude[n] * frequency[n] ** 2 * np.sin(frequency[n] * t + phase[n])


@njit(cache=True)
def propagate_sinusoidal(y0, h, n_steps, amplitude, frequency, phase, I0, M0, m, axis, home, In, sample_every):
    """Torque-free RK4 propagation of the slider plant with prescribed sinusoidal travels.

    Returns the final state and the total angular momentum about the system CoM in inertial axes
    (kg·m²/s), sampled at t = 0 and every ``sample_every`` steps (rows).
    """
    n_masses = m.shape[0]
    y = y0.copy()
    k, tmp, total = np.zeros(y0.shape[0]), np.zeros(y0.shape[0]), np.zeros(y0.shape[0])
    rva = np.zeros((3, n_masses, 3))
    spin = np.zeros((2, n_masses, 3))
    acc0 = np.zeros(n_masses)
    acc_mid = np.zeros(n_masses)
    acc1 = np.zeros(n_masses)
    no_load = np.zeros(3)
    momentum = np.zeros((n_steps // sample_every + 1, 3))
    slider_angular_momentum(y, I0, M0, m, axis, home, In, rva, momentum[0])
    for step in range(n_steps):
        t = step * h
        sinusoidal_acceleration(t, amplitude, frequency, phase, acc0)
        sinusoidal_acceleration(t + 0.5 * h, amplitude, frequency, phase, acc_mid)
        sinusoidal_acceleration(t + h, amplitude, frequency, phase, acc1)
        slider_rk4_step(h, y, acc0, acc_mid, acc1, no_load, no_load, I0, M0, m, axis, home, In, k, tmp, total, rva, spin)
        if (step + 1) % sample_every == 0:
            slider_angular_momentum(y, I0, M0, m, axis, home, In, rva, momentum[(step + 1) // sample_every])
    return y, momentum


def sinusoidal_initial_state(q, omega, amplitude, frequency, phase):
    """Slider-plant state at t = 0 consistent with s_n(t) = A_n sin(Ω_n t + φ_n)."""
    return np.concatenate([q, omega, amplitude * np.sin(phase), amplitude * frequency * np.cos(phase)])
