"""Mesh aerodynamics benchmarks: shadowed panel sum (direct), database build, closed loop of a mesh host.

Meshes are the 6U bus with two swept panels of ``models/aero/mesh_examples.py`` at ~5,000+ facets
(cells_per_metre = 75: 6,080 facets) and the default shadow resolution.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from numba import njit

from shiftmass.kernels import mesh_shadow
from shiftmass.models.aero.mesh_examples import six_u_with_panels

CELLS_PER_METRE = 75.0
"""6,080 facets."""


@njit(cache=True)
def _direct_sweep(flows, geometry, s, vr, w, scratch):
    force = np.empty(3)
    torque = np.empty(3)
    total = 0.0
    about = np.zeros(3)
    for d in range(flows.shape[0]):
        mesh_shadow.shadowed_force_torque_scratch(flows[d], geometry, True, about, 1.0, s, vr, w, force, torque,
                                                  scratch)
        total += force[0] + torque[2]
    return total


def mesh_direct():
    """Shadowed Sentman force + torque (occlusion test on every call, atomic oxygen), one core, for 400
    random flow directions (scratch buffers reused across calls): facets x directions per second (best of 3;
    the CPU time per call is printed to stderr as a check on a loaded machine)."""
    mesh = six_u_with_panels(cells_per_metre=CELLS_PER_METRE)
    rng = np.random.default_rng(5)
    flows = rng.normal(size=(400, 3))
    flows /= np.linalg.norm(flows, axis=1)[:, None]
    s = np.array([7.9])
    vr = np.full((len(mesh.materials), 1), 0.234)
    geometry = mesh.kernel_geometry
    args = (flows, geometry, s, vr, np.ones(1), mesh_shadow.evaluation_scratch(geometry))
    _direct_sweep(*args)
    best, cpu = min(_timed_cpu(lambda: _direct_sweep(*args)) for _ in range(3))
    print(f"aero.mesh_direct: {1e3 * cpu / flows.shape[0]:.3g} ms CPU per direction ({mesh.faces.shape[0]} facets)",
          file=sys.stderr)
    return mesh.faces.shape[0] * flows.shape[0] / best, "facets*directions/s"


def _timed_cpu(function) -> tuple[float, float]:
    """(wall, CPU) seconds of one call."""
    start, cpu = time.perf_counter(), time.process_time()
    function()
    return time.perf_counter() - start, time.process_time() - cpu


def _timed(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


BENCHMARKS = {"aero.mesh_direct": mesh_direct}


def db_build():
    """``mesh_database.build`` of the 6,080-facet mesh on a 5 deg grid (72 x 37 directions, 10 speed
    ratios, shadowing on), numba threads = all cores: wall-clock seconds (compilation excluded)."""
    from shiftmass.models.aero import mesh_database

    mesh = six_u_with_panels(cells_per_metre=CELLS_PER_METRE)
    mesh_database.build(six_u_with_panels(cells_per_metre=5.0), step_deg=30.0)  # compile / load the cache
    return _timed(lambda: mesh_database.build(mesh, step_deg=5.0)), "s"


BENCHMARKS["aero.db_build"] = db_build


def mesh_4orbit():
    """4-orbit closed loop of examples/mesh_6u.toml (sample 0: LQR, magnetorquers, database in the loop),
    best of 3 after a warm-up run: seconds of ``run.simulate`` (run set-up, compiled loop, result; the CPU
    time is printed to stderr as a check on a loaded machine)."""
    from pathlib import Path

    from shiftmass.simulation import engine
    from shiftmass.simulation.scenario import load_scenario

    scenario = load_scenario(Path(__file__).resolve().parents[1] / "examples" / "mesh_6u.toml")
    run = engine.build_sample(scenario, 0)
    run.simulate()
    best, cpu = min(_timed_cpu(run.simulate) for _ in range(3))
    print(f"engine.mesh_4orbit: {cpu:.3g} s CPU", file=sys.stderr)
    return best, "s"


BENCHMARKS["engine.mesh_4orbit"] = mesh_4orbit
