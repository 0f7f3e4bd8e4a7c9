"""Aerodynamics benchmarks: sphere closed form (vectorised) and box panel force + torque (numba loop)."""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from shiftmass import aero
from shiftmass.environment import atmosphere
from shiftmass.kernels import sentman
from shiftmass.models.aero.gas import SurfaceInteraction, flow_terms
from shiftmass.models.aero.panels import cubesat_3u


def _best_rate(function, count: int, repeats: int = 5) -> float:
    function()  # warm-up (numba compilation / cache load)
    best = min(_timed(function) for _ in range(repeats))
    return count / best


def _timed(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def sphere_cd_rate():
    """Public closed form ``shiftmass.aero.sentman_sphere_cd`` on 1e6 (s, v_r/v_inf) pairs, evals/s."""
    rng = np.random.default_rng(1)
    s = rng.uniform(0.5, 20.0, 1_000_000)
    vr = rng.uniform(0.0, 1.0, 1_000_000)
    return _best_rate(lambda: aero.sentman_sphere_cd(s, vr), s.size), "evals/s"


@njit(cache=True)
def _sweep(directions, normals, areas, centroids, about, q, speed_ratios, vr_ratios, weights):
    force = np.empty(3)
    torque = np.empty(3)
    total = 0.0
    for i in range(directions.shape[0]):
        sentman.panel_force_torque(directions[i], normals, areas, centroids, about, q, speed_ratios,
                                   vr_ratios, weights, force, torque)
        total += force[0] + torque[2]
    return total


def box_panels_rate():
    """3U box force + torque for 200,000 flow directions inside a numba loop, full NRLMSISE-00 mixture
    (9 species at 350 km, moderate activity), evals/s."""
    state = atmosphere("2010-06-21T10:30", 350.0, 30.0, 10.0, 140.0, 140.0, 15.0)
    terms = flow_terms(7650.0, state.temperature, state.number_density, SurfaceInteraction(0.9))
    body = cubesat_3u()
    rng = np.random.default_rng(2)
    directions = rng.normal(size=(200_000, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    arguments = (directions, body.normals, body.areas, body.centroids, np.zeros(3), 1e-4,
                 terms.speed_ratios, terms.vr_ratios, terms.weights)
    return _best_rate(lambda: _sweep(*arguments), directions.shape[0]), "evals/s"


BENCHMARKS = {"aero.sphere_cd": sphere_cd_rate, "aero.box_panels": box_panels_rate}
