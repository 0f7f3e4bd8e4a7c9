"""Relative flow and flow angles: co-rotation closed form of the sideslip, HWM14 ENU → ECI, angle conventions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shiftmass.models.environment.activity import solar_activity
from shiftmass.models.environment.constants import OMEGA_EARTH
from shiftmass.models.environment.flow import flow_angles, flow_direction_orbit, relative_velocity_orbit
from shiftmass.models.environment.frames import (
    earth_angular_velocity_eci,
    ecef_from_eci_matrix,
    enu_basis,
    geodetic_from_ecef,
    rotate,
    transpose,
)
from shiftmass.models.environment.hwm14 import hwm14
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.time import day_of_year, ut_seconds
from shiftmass.models.environment.track import evaluate_environment
from shiftmass.models.environment.winds import atmosphere_velocity_eci, corotation_velocity_eci

EPOCH = "2024-06-21T00:00:00"


def _closed_form_sideslip(orbit, t):
    """β(u) = atan(−ω_E r sin i cos u / (v − ω_E r cos i)) for a circular orbit."""
    r, v = orbit.state_eci(t)
    radius, speed = np.linalg.norm(r, axis=1), np.linalg.norm(v, axis=1)
    u, i = orbit.argument_of_latitude(t), orbit.inclination
    return np.arctan(-OMEGA_EARTH * radius * np.sin(i) * np.cos(u) / (speed - OMEGA_EARTH * radius * np.cos(i)))


@pytest.mark.parametrize("altitude_km", [250.0, 300.0, 450.0])
def test_corotation_sideslip_matches_closed_form(altitude_km):
    orbit = sun_synchronous_orbit(altitude_km * 1e3, 10.5, EPOCH)
    t = np.arange(0.0, 2 * orbit.period, 10.0)
    r, v = orbit.state_eci(t)
    air = corotation_velocity_eci(r, earth_angular_velocity_eci(orbit.times(t)))
    speed, theta, psi = flow_angles(relative_velocity_orbit(r, v, air))
    beta = _closed_form_sideslip(orbit, t)
    assert np.degrees(np.max(np.abs(psi - beta))) < 0.01
    assert np.degrees(np.max(np.abs(theta))) < 0.01  # co-rotation is horizontal on a circular orbit
    if altitude_km == 300.0:
        assert np.degrees(np.max(np.abs(psi))) == pytest.approx(3.6, abs=0.05)
    # at the ascending node of this retrograde orbit the air overtakes from the left: negative sideslip
    assert psi[0] < 0.0


def test_closed_form_is_exact_with_osculating_elements():
    """With j = −h/|h|, ψ_flow = atan(−ω r sin i cos u / (v − ω r cos i)) holds exactly when i and u are the
    osculating inclination and argument of latitude about the rotation axis (the mean-element version above
    differs by the node-drift velocity Ω̇ ẑ × r, ≈ 1e-4°)."""
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    t = np.linspace(0.0, orbit.period, 97)
    r, v = orbit.state_eci(t)
    omega = earth_angular_velocity_eci(orbit.times(t))
    pole = omega / np.linalg.norm(omega, axis=1, keepdims=True)
    h = np.cross(r, v)
    inclination = np.arccos(np.sum(pole * h, axis=1) / np.linalg.norm(h, axis=1))
    node = np.cross(pole, h)
    node /= np.linalg.norm(node, axis=1, keepdims=True)
    r_hat = r / np.linalg.norm(r, axis=1, keepdims=True)
    u = np.arctan2(np.sum(np.cross(node, r_hat) * h, axis=1) / np.linalg.norm(h, axis=1), np.sum(node * r_hat, axis=1))
    w_r = OMEGA_EARTH * np.linalg.norm(r, axis=1)
    beta = np.arctan(-w_r * np.sin(inclination) * np.cos(u) / (np.linalg.norm(v, axis=1) - w_r * np.cos(inclination)))
    _, _, psi = flow_angles(relative_velocity_orbit(r, v, corotation_velocity_eci(r, omega)))
    np.testing.assert_allclose(psi, beta, atol=1e-12)


def test_track_path_gives_the_same_corotation_sideslip():
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    t = np.linspace(0.0, orbit.period, 60)
    samples = evaluate_environment(orbit, t, solar_activity("moderate"), wind="corotation")
    assert np.degrees(np.max(np.abs(samples.psi_flow - _closed_form_sideslip(orbit, t)))) < 0.01
    np.testing.assert_allclose(samples.wind_eci, 0.0)
    np.testing.assert_allclose(samples.speed, np.linalg.norm(samples.v_rel_orbit, axis=1))


def test_hwm14_wind_is_rotated_from_enu_to_eci():
    """Wind in ECI, projected back on the local east/north axes, equals HWM14 (zonal, meridional); no up part."""
    orbit = sun_synchronous_orbit(400e3, 10.5, EPOCH)
    t = np.linspace(0.0, orbit.period, 7)
    times = orbit.times(t)
    r, _ = orbit.state_eci(t)
    ecef_from_eci = ecef_from_eci_matrix(times)
    lat, lon, alt = geodetic_from_ecef(rotate(ecef_from_eci, r))
    air, wind = atmosphere_velocity_eci("hwm14", times, r, earth_angular_velocity_eci(times), lat, lon, alt,
                                        ecef_from_eci, 15.0)
    enu = rotate(transpose(enu_basis(lat, lon)), rotate(ecef_from_eci, wind))
    meridional, zonal = hwm14(day_of_year(times), ut_seconds(times), alt / 1e3, np.degrees(lat), np.degrees(lon),
                              15.0)
    np.testing.assert_allclose(enu[:, 0], zonal, atol=1e-9)
    np.testing.assert_allclose(enu[:, 1], meridional, atol=1e-9)
    np.testing.assert_allclose(enu[:, 2], 0.0, atol=1e-9)
    assert np.max(np.linalg.norm(wind, axis=1)) > 10.0
    np.testing.assert_allclose(air - wind, corotation_velocity_eci(r, earth_angular_velocity_eci(times)))


def test_flow_relative_to_still_air_is_along_i():
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    r, v = orbit.state_eci([0.0, 1000.0])
    v_rel = relative_velocity_orbit(r, v, np.zeros_like(v))
    np.testing.assert_allclose(v_rel[:, 1:], 0.0, atol=1e-9)
    speed, theta, psi = flow_angles(v_rel)
    np.testing.assert_allclose([theta, psi], 0.0, atol=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1.5, 1.5), st.floats(-3.1, 3.1), st.floats(1.0, 1e4))
def test_flow_angles_round_trip(theta, psi, speed):
    direction = flow_direction_orbit(theta, psi)
    assert np.linalg.norm(direction) == pytest.approx(1.0, abs=1e-15)
    speed2, theta2, psi2 = flow_angles(speed * direction)
    assert speed2 == pytest.approx(speed, rel=1e-14)
    assert theta2 == pytest.approx(theta, abs=1e-9)
    assert psi2 == pytest.approx(psi, abs=1e-12)


def test_flow_angle_signs_follow_conventions():
    """i_F = [cos θ cos ψ, cos θ sin ψ, −sin θ]: flow towards +j gives ψ > 0, towards −k (zenith) θ > 0."""
    _, theta, psi = flow_angles(np.array([[7000.0, 100.0, -50.0]]))
    assert psi[0] > 0.0 and theta[0] > 0.0


def test_unknown_wind_model():
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    with pytest.raises(ValueError, match=r"wind = 'hwm93': unknown; choose one of \['corotation', 'hwm14'\]"):
        evaluate_environment(orbit, [0.0], solar_activity("moderate"), wind="hwm93")
