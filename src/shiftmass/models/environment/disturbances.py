"""Disturbance torques other than aerodynamics (paper, Introduction: gravity gradient, residual magnetic
dipole, solar radiation pressure), as functions of given vectors. SI, body (B0) components unless stated.

The physics is written once, in the compiled kernels of ``shiftmass.kernels.disturbances`` that the plants
call inside the loop; these functions apply them to arrays (leading dimensions broadcast).
"""

from __future__ import annotations

import numpy as np

from shiftmass.kernels import disturbances as kernel
from shiftmass.models.environment.constants import ASTRONOMICAL_UNIT, MU_EARTH, SOLAR_IRRADIANCE_1AU, SPEED_OF_LIGHT

SOLAR_PRESSURE_1AU = SOLAR_IRRADIANCE_1AU / SPEED_OF_LIGHT
"""Solar radiation pressure on an absorbing surface at 1 AU (N/m²), ≈ 4.54e-6."""


def gravity_gradient_torque(r_body: np.ndarray, inertia: np.ndarray, mu: float = MU_EARTH) -> np.ndarray:
    """Gravity-gradient torque (N·m) 3μ/|r|⁵ r × (I r) about the CoM.

    ``r_body``: geocentric position of the spacecraft (m) in body components (..., 3); ``inertia``: inertia
    tensor about the CoM (kg·m², body components, (3, 3) or (..., 3, 3)). Equivalently 3μ/r³ ô × (I ô) with
    ô the unit nadir (or zenith) vector.
    """
    r = np.asarray(r_body, dtype=np.float64)
    inertia = np.asarray(inertia, dtype=np.float64)
    shape = np.broadcast_shapes(r.shape[:-1], inertia.shape[:-2])
    r = np.broadcast_to(r, (*shape, 3))
    inertia = np.broadcast_to(inertia, (*shape, 3, 3))
    out = np.empty((*shape, 3))
    for index in np.ndindex(*shape):
        i = inertia[index]
        out[index] = kernel.gravity_gradient(*r[index], i[0, 0], i[0, 1], i[0, 2], i[1, 1], i[1, 2], i[2, 2],
                                             float(mu))
    return out


def magnetic_dipole_torque(dipole_body: np.ndarray, b_body: np.ndarray) -> np.ndarray:
    """Torque (N·m) m × B of a residual magnetic dipole m (A·m²) in the field B (T)."""
    m, b = np.broadcast_arrays(np.asarray(dipole_body, dtype=np.float64), np.asarray(b_body, dtype=np.float64))
    out = np.empty(m.shape)
    for index in np.ndindex(*m.shape[:-1]):
        out[index] = kernel.dipole_torque(*m[index], *b[index])
    return out


def solar_pressure_vector(sun_position: np.ndarray, reflectivity: float) -> np.ndarray:
    """p = P☉ (1 AU / d)² C_R ŝ (N/m²) for the position of the Sun relative to the spacecraft
    ``sun_position`` (m, (..., 3)), ŝ and d its direction and distance, C_R = ``reflectivity`` in [1, 2]."""
    s = np.asarray(sun_position, dtype=np.float64)
    distance = np.linalg.norm(s, axis=-1, keepdims=True)
    return SOLAR_PRESSURE_1AU * (ASTRONOMICAL_UNIT / distance) ** 2 * reflectivity * s / distance


def solar_radiation_force(sun_position_body: np.ndarray, area: float, reflectivity: float,
                          illuminated) -> np.ndarray:
    """Cannon-ball solar radiation pressure force (N) on a sphere-like body.

    F = −P☉ (1 AU / d)² C_R A ŝ where ŝ and d are the direction and distance from the spacecraft to the Sun
    (``sun_position_body``, m), ``area`` the cross-section (m²), ``reflectivity`` C_R in [1, 2] (1 absorbing,
    2 specular mirror) and ``illuminated`` False (or 0) inside the Earth's shadow.
    """
    p = solar_pressure_vector(sun_position_body, reflectivity)
    light = np.broadcast_to(np.asarray(illuminated, dtype=bool), p.shape[:-1])
    out = np.empty(p.shape)
    for index in np.ndindex(*p.shape[:-1]):
        out[index] = kernel.solar_pressure_force(*p[index], float(area), 0.0 if light[index] else -1.0)
    return out


def solar_radiation_torque(force_body: np.ndarray, centre_of_pressure_body: np.ndarray) -> np.ndarray:
    """Torque (N·m) r_cp × F about the CoM of a force F (N) acting at r_cp (m from the CoM)."""
    return np.cross(centre_of_pressure_body, force_body)
