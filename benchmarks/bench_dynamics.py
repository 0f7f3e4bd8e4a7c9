"""Dynamics benchmarks: RK4 throughput of the 3-mass slider plant and warm start of a fresh process."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
from numba import njit

from shiftmass.kernels.multibody import slider_rk4_step
from shiftmass.models.mass import MassSystem, ShiftingMass, SphereHost

STEPS = 2_000_000


@njit(cache=True)
def _run_steps(y, h, n_steps, acc, I0, M0, m, axis, home, In):
    k, tmp, total = np.zeros(y.shape[0]), np.zeros(y.shape[0]), np.zeros(y.shape[0])
    rva = np.zeros((3, m.shape[0], 3))
    spin = np.zeros((2, m.shape[0], 3))
    no_load = np.zeros(3)
    for _ in range(n_steps):
        slider_rk4_step(h, y, acc, acc, acc, no_load, no_load, I0, M0, m, axis, home, In, k, tmp, total, rva, spin)
    return y


def _three_mass_arrays():
    host = SphereHost(density=500.0, radius=0.1, kappa=0.1, d_mp=0.033)
    masses = [ShiftingMass(0.07, axis, s_min=-0.05, s_max=0.05, name=f"m{k}") for k, axis in enumerate(np.eye(3))]
    return MassSystem(host, masses).kernel_arrays()


def rk4_3mass():
    """RK4 steps/s, host + 3 point masses, torque-free, full coupling, one core (best of 3)."""
    arrays = _three_mass_arrays()
    y0 = np.concatenate([[1.0, 0.0, 0.0, 0.0], [0.05, -0.04, 0.03], [0.01, -0.01, 0.0], [0.0, 0.0, 0.0]])
    acc = np.array([1e-6, -2e-6, 1e-6])
    _run_steps(y0.copy(), 0.01, 10, acc, *arrays)
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        _run_steps(y0.copy(), 0.01, STEPS, acc, *arrays)
        best = min(best, time.perf_counter() - start)
    return STEPS / best, "steps/s"


_ONE_STEP = """
import numpy as np
from shiftmass.kernels.multibody import slider_rk4_step
from shiftmass.models.mass import MassSystem, ShiftingMass, SphereHost
host = SphereHost(500.0, 0.1, 0.1, 0.033)
system = MassSystem(host, [ShiftingMass(0.07, a, name=str(k)) for k, a in enumerate(np.eye(3))])
I0, M0, m, axis, home, In = system.kernel_arrays()
y = np.array([1.0, 0, 0, 0, 0.05, -0.04, 0.03, 0, 0, 0, 0, 0, 0])
z = np.zeros(3)
slider_rk4_step(0.1, y, z, z, z, z, z, I0, M0, m, axis, home, In, np.zeros(13), np.zeros(13), np.zeros(13), np.zeros((3, 3, 3)),
                np.zeros((2, 3, 3)))
"""


def warm_start():
    """Wall time (s) of a fresh interpreter that imports the package and takes one step, kernels cached."""
    subprocess.run([sys.executable, "-c", _ONE_STEP], check=True)  # populate the on-disk cache
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", _ONE_STEP], check=True)
        best = min(best, time.perf_counter() - start)
    return best, "s"


BENCHMARKS = {"dynamics.rk4_3mass": rk4_3mass, "dynamics.warm_start": warm_start}
