"""Disturbance torques other than aerodynamics (paper, Introduction: gravity gradient, residual magnetic
dipole, solar radiation pressure), as functions of given vectors. SI, body (B0) components unless stated.
"""

from __future__ import annotations

import numpy as np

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
    i_r = np.einsum("...ij,...j->...i", inertia, r)
    return 3.0 * mu / np.linalg.norm(r, axis=-1, keepdims=True) ** 5 * np.cross(r, i_r)


def magnetic_dipole_torque(dipole_body: np.ndarray, b_body: np.ndarray) -> np.ndarray:
    """Torque (N·m) m × B of a residual magnetic dipole m (A·m²) in the field B (T)."""
    return np.cross(dipole_body, b_body)


def solar_radiation_force(sun_position_body: np.ndarray, area: float, reflectivity: float,
                          illuminated) -> np.ndarray:
    """Cannon-ball solar radiation pressure force (N) on a sphere-like body.

    F = −P☉ (1 AU / d)² C_R A ŝ where ŝ and d are the direction and distance from the spacecraft to the Sun
    (``sun_position_body``, m), ``area`` the cross-section (m²), ``reflectivity`` C_R in [1, 2] (1 absorbing,
    2 specular mirror) and ``illuminated`` False (or 0) inside the Earth's shadow.
    """
    s = np.asarray(sun_position_body, dtype=np.float64)
    distance = np.linalg.norm(s, axis=-1, keepdims=True)
    pressure = SOLAR_PRESSURE_1AU * (ASTRONOMICAL_UNIT / distance) ** 2
    light = np.asarray(illuminated, dtype=np.float64)[..., None]
    return -pressure * reflectivity * area * light * s / distance


def solar_radiation_torque(force_body: np.ndarray, centre_of_pressure_body: np.ndarray) -> np.ndarray:
    """Torque (N·m) r_cp × F about the CoM of a force F (N) acting at r_cp (m from the CoM)."""
    return np.cross(centre_of_pressure_body, force_body)
