"""Disturbance torques (gravity gradient, magnetic dipole, solar radiation pressure), Sun and eclipse."""

from __future__ import annotations

import numpy as np
import pytest

from shiftmass.models.environment.constants import ASTRONOMICAL_UNIT, MU_EARTH, R_EARTH
from shiftmass.models.environment.disturbances import (
    SOLAR_PRESSURE_1AU,
    gravity_gradient_torque,
    magnetic_dipole_torque,
    solar_radiation_force,
    solar_radiation_torque,
)
from shiftmass.models.environment.frames import gcrs_to_cirs, rotate
from shiftmass.models.environment.sun import in_cylindrical_shadow, shadow_margin, sun_position_eci

INERTIA = np.diag([0.02, 0.05, 0.07])
RADIUS = R_EARTH + 300e3


def _pitch(angle: float) -> np.ndarray:
    """R_OB for a pitch rotation (about j) of the body relative to the orbit frame."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def test_gravity_gradient_closed_forms():
    theta = np.radians(10.0)
    r_body = _pitch(theta).T @ np.array([0.0, 0.0, -RADIUS])  # geocentric position: −k in the orbit frame
    torque = gravity_gradient_torque(r_body, INERTIA)
    nadir = _pitch(theta).T @ np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(torque, 3 * MU_EARTH / RADIUS**3 * np.cross(nadir, INERTIA @ nadir), rtol=1e-12)
    expected_pitch = 1.5 * MU_EARTH / RADIUS**3 * (INERTIA[2, 2] - INERTIA[0, 0]) * np.sin(2 * theta)
    np.testing.assert_allclose(torque, [0.0, expected_pitch, 0.0], atol=1e-20)
    assert np.all(gravity_gradient_torque(np.array([0.0, 0.0, RADIUS]), INERTIA) == 0.0)  # principal axis


def test_magnetic_dipole_torque():
    np.testing.assert_allclose(magnetic_dipole_torque(np.array([0.0, 0.0, 0.1]), np.array([30e-6, 0.0, 0.0])),
                               [0.0, 3e-6, 0.0])


def test_solar_radiation_pressure_direction_magnitude_and_shadow():
    sun = np.array([ASTRONOMICAL_UNIT, 0.0, 0.0])
    force = solar_radiation_force(sun, area=0.01, reflectivity=1.3, illuminated=True)
    np.testing.assert_allclose(force, [-SOLAR_PRESSURE_1AU * 1.3 * 0.01, 0.0, 0.0])
    assert SOLAR_PRESSURE_1AU == pytest.approx(4.54e-6, rel=1e-3)
    np.testing.assert_allclose(solar_radiation_force(sun * 2, 0.01, 1.3, True), force / 4)
    assert np.all(solar_radiation_force(sun, 0.01, 1.3, False) == 0.0)
    torque = solar_radiation_torque(force, np.array([-0.01, 0.0, 0.0]))
    np.testing.assert_allclose(torque, 0.0)  # CoP on the Sun line: no torque
    torque = solar_radiation_torque(force, np.array([0.0, 0.02, 0.0]))
    np.testing.assert_allclose(torque, [0.0, 0.0, 0.02 * SOLAR_PRESSURE_1AU * 1.3 * 0.01])


def test_eclipse_anti_sun_and_sub_solar_points():
    sun = sun_position_eci(np.datetime64("2024-06-21T00:00"))[0]
    s_hat = sun / np.linalg.norm(sun)
    side = np.cross(s_hat, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    anti_sun, sub_solar, terminator = -RADIUS * s_hat, RADIUS * s_hat, RADIUS * side
    shadow = in_cylindrical_shadow(np.array([anti_sun, sub_solar, terminator]), sun[None])
    np.testing.assert_array_equal(shadow, [True, False, False])
    margin = shadow_margin(np.array([anti_sun, -0.5 * R_EARTH * side - 2 * RADIUS * s_hat]), sun[None])
    np.testing.assert_allclose(margin, [-R_EARTH, -0.5 * R_EARTH], rtol=1e-9)


def test_sun_position():
    """≈ 1 AU away; declination (equator of date) +23.44° at the June solstice, ≈ 0 at the March equinox."""
    for date, declination in (("2024-06-20T20:51", 23.44), ("2024-03-20T03:06", 0.0)):
        sun = sun_position_eci(np.datetime64(date))
        assert np.linalg.norm(sun) / ASTRONOMICAL_UNIT == pytest.approx(1.0, abs=0.017)
        of_date = rotate(gcrs_to_cirs(np.datetime64(date)), sun)[0]
        assert np.degrees(np.arcsin(of_date[2] / np.linalg.norm(of_date))) == pytest.approx(declination, abs=0.01)
