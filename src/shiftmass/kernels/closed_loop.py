"""The closed-loop engine core: fixed-step RK4 plant, discrete controller and mass driver with zero-order
hold, interpolated environment, decimated outputs, divergence detection.

Plugins are numba kernels passed as arguments (one compiled specialisation per combination); their
parameters are opaque tuples the engine never looks into:

``plant_derivative(t, y, u, env, p, dy)``
    ẏ of the plant state ``y`` for the held actuator input ``u`` and the *truth* environment channels
    ``env`` at time t (s).
``plant_post_step(y, p) -> int``
    called after every step: renormalise what needs it (quaternions) and return 0, or 2 when the state
    has left the plant's valid envelope.
``plant_record(t, y, u, env, nav, p, row)``
    write one output row.
``controller_step(t, y, nav, p, state, command)``
    the flight-software controller: sees the plant state (attitude determination is taken as perfect) and
    the *navigation* channels ``nav`` (on-board orbit knowledge), never the truth environment; writes
    ``command`` (mass position references and other actuator commands).
``driver_step(h, y, command, p, state, u)``
    the mass driver, run every ``h`` seconds: turns the command into the held plant input ``u``.

Tracks are ``(coefficients, t0, step, exp_mask)`` for ``cubic_evaluate``; times are seconds after the
track epoch, the run starting at ``t_start``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from shiftmass.kernels.interpolation import cubic_evaluate

STATUS_OK = 0
STATUS_NON_FINITE = 1
STATUS_ENVELOPE = 2


@njit(error_model="numpy")
def run_closed_loop(plant_derivative, plant_post_step, plant_record, controller_step, driver_step,
                    y, t_start, dt, n_steps, control_every, drive_every, output_every,
                    truth, nav_track, plant_p, control_p, control_state, drive_p, drive_state,
                    command, u, out):
    """Integrate ``n_steps`` RK4 steps of ``dt`` seconds from ``y`` (advanced in place).

    The controller runs every ``control_every`` steps, the driver every ``drive_every`` steps, and an
    output row is written every ``output_every`` steps (rows 0 … n_steps // output_every of ``out``).
    Returns ``(status, step)``: status 0 when the run completed, 1 when the state became non-finite,
    2 when it left the envelope, with the step at which that happened (rows after it are left NaN).
    """
    size = y.shape[0]
    k = np.zeros(size)
    tmp = np.zeros(size)
    total = np.zeros(size)
    n_env = truth[0].shape[1]
    env0 = np.zeros(n_env)
    env_mid = np.zeros(n_env)
    env1 = np.zeros(n_env)
    nav = np.zeros(nav_track[0].shape[1])
    t = t_start
    cubic_evaluate(truth[0], truth[1], truth[2], truth[3], t, env0)
    for step in range(n_steps):
        t = t_start + step * dt
        record = step % output_every == 0
        control = step % control_every == 0
        if record or control:
            cubic_evaluate(nav_track[0], nav_track[1], nav_track[2], nav_track[3], t, nav)
        if record:
            plant_record(t, y, u, env0, nav, plant_p, out[step // output_every])
        if control:
            controller_step(t, y, nav, control_p, control_state, command)
        if step % drive_every == 0:
            driver_step(drive_every * dt, y, command, drive_p, drive_state, u)
        cubic_evaluate(truth[0], truth[1], truth[2], truth[3], t + 0.5 * dt, env_mid)
        cubic_evaluate(truth[0], truth[1], truth[2], truth[3], t + dt, env1)
        plant_derivative(t, y, u, env0, plant_p, k)
        for i in range(size):
            total[i] = k[i]
            tmp[i] = y[i] + 0.5 * dt * k[i]
        plant_derivative(t + 0.5 * dt, tmp, u, env_mid, plant_p, k)
        for i in range(size):
            total[i] += 2.0 * k[i]
            tmp[i] = y[i] + 0.5 * dt * k[i]
        plant_derivative(t + 0.5 * dt, tmp, u, env_mid, plant_p, k)
        for i in range(size):
            total[i] += 2.0 * k[i]
            tmp[i] = y[i] + dt * k[i]
        plant_derivative(t + dt, tmp, u, env1, plant_p, k)
        finite = True
        for i in range(size):
            y[i] += (dt / 6.0) * (total[i] + k[i])
            if not math.isfinite(y[i]):
                finite = False
        if not finite:
            return STATUS_NON_FINITE, step + 1
        status = plant_post_step(y, plant_p)
        if status != STATUS_OK:
            return status, step + 1
        for i in range(n_env):
            env0[i] = env1[i]
    t = t_start + n_steps * dt
    if n_steps % output_every == 0:
        cubic_evaluate(nav_track[0], nav_track[1], nav_track[2], nav_track[3], t, nav)
        plant_record(t, y, u, env0, nav, plant_p, out[n_steps // output_every])
    return STATUS_OK, n_steps
