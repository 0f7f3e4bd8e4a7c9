"""CubeSat benchmarks: a 4-orbit closed-loop run of the Shift-Mass Sat (box plant with Sentman panel
aerodynamics, gravity gradient and magnetorquers; gain-scheduled magnetic LQR at 1 Hz; driver at 1 Hz;
dt = 1 s; tracks prepared) and the cost of one plant derivative."""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from shiftmass.kernels.interpolation import cubic_evaluate
from shiftmass.kernels.rotations import quat_to_dcm
from shiftmass.models.control.lqr import design_magnetic_lqr
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.track import environment_track, mean_density
from shiftmass.simulation.closed_loop import Schedule, simulate
from shiftmass.simulation.cubesat import MAX_DIPOLE, shift_mass_sat, shift_mass_sat_driver
from shiftmass.simulation.tracks import body_quaternion, navigation_track

EPOCH = np.datetime64("2024-06-21T00:00:00", "ns")
ALTITUDE = 300e3


def _prepared(orbits: float):
    orbit = sun_synchronous_orbit(ALTITUDE, 10.5, EPOCH)
    track = environment_track(orbit, orbits * orbit.period + 30.0, 10.0, "moderate", "corotation")
    plant = shift_mass_sat()
    samples = track.samples
    r0, v0 = samples.r_eci[0], samples.v_eci[0]
    controller, _ = design_magnetic_lqr(plant.system, plant.centre, plant.face_areas, mean_density(ALTITUDE), 2.2,
                                        float(np.linalg.norm(r0)), MAX_DIPOLE)
    q_ib = body_quaternion([1.0, 0.0, 0.0, 0.0], r0, v0)
    r_ib = np.zeros((3, 3))
    quat_to_dcm(q_ib, r_ib)
    y0 = plant.initial_state(q_ib, 0.01 + r_ib.T @ (np.cross(r0, v0) / float(r0 @ r0)))
    return plant, controller, plant.truth_track(samples), navigation_track(samples), y0, orbit.period


def cubesat_4orbit():
    """Best of 3 wall times (s) of the compiled 4-orbit loop, after a warm-up run."""
    plant, controller, truth, navigation, y0, period = _prepared(4.0)
    driver = shift_mass_sat_driver(plant.system)
    schedule = Schedule(1.0, 4.0 * period, 1.0, 1.0, 60.0)
    simulate(plant, controller, driver, truth, navigation, y0, schedule)
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        simulate(plant, controller, driver, truth, navigation, y0, schedule)
        best = min(best, time.perf_counter() - start)
    return best, "s"


@njit
def _repeat(derivative, count, y, u, env, p, dy):
    for k in range(count):
        y[7] = 1e-3 * (k % 7)  # keep the call from being hoisted
        derivative(0.0, y, u, env, p, dy)
    return dy[4]


def box_derivative():
    """Mean time (µs) of one box-plant derivative (8 gas species, 6 faces, 3 masses)."""
    plant, _, truth, _, y0, _ = _prepared(0.1)
    env = np.zeros(truth.coefficients.shape[1])
    cubic_evaluate(*truth.as_kernel_tuple(), 100.0, env)
    u = np.array([1e-4, -1e-4, 2e-4, 0.1, -0.05, 0.02])
    p, dy, y = plant.parameters(), np.zeros(y0.size), y0.copy()
    count = 200_000
    _repeat(plant.derivative, 10, y, u, env, p, dy)
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        _repeat(plant.derivative, count, y, u, env, p, dy)
        best = min(best, time.perf_counter() - start)
    return best / count * 1e6, "us"


BENCHMARKS = {"engine.cubesat_4orbit": cubesat_4orbit, "cubesat.box_derivative": box_derivative}
