"""Frames: WGS-84 geodetic ↔ ECEF, ECI ↔ ECEF (pyerfa), ENU basis, orbit frame; property-based round trips."""

from __future__ import annotations

import erfa
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shiftmass.models.environment.constants import OMEGA_EARTH, R_EARTH, WGS84_FLATTENING
from shiftmass.models.environment.frames import (
    _c2i_exact,
    earth_angular_velocity_eci,
    ecef_from_eci_matrix,
    ecef_from_geodetic,
    enu_basis,
    gcrs_to_cirs,
    geodetic_from_ecef,
    orbit_frame,
    rotate,
    transpose,
)
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.time import after, julian_date

EPOCH = np.datetime64("2024-06-21T00:00:00", "ns")
latitudes = st.floats(-np.pi / 2 + 1e-6, np.pi / 2 - 1e-6)
longitudes = st.floats(-np.pi + 1e-9, np.pi)
heights = st.floats(-5e3, 2e6)
components = st.floats(-1e7, 1e7)
vectors = st.tuples(components, components, components).map(np.array).filter(lambda v: np.linalg.norm(v) > 1.0)


def test_wgs84_reference_points():
    np.testing.assert_allclose(ecef_from_geodetic(0.0, 0.0, 0.0), [R_EARTH, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(ecef_from_geodetic(np.pi / 2, 0.0, 0.0), [0.0, 0.0, R_EARTH * (1 - WGS84_FLATTENING)],
                               atol=1e-6)
    np.testing.assert_allclose(ecef_from_geodetic(0.0, np.pi / 2, 1000.0), [0.0, R_EARTH + 1000.0, 0.0], atol=1e-6)


@settings(max_examples=200, deadline=None)
@given(latitudes, longitudes, heights)
def test_geodetic_round_trip(lat, lon, height):
    lat2, lon2, height2 = geodetic_from_ecef(ecef_from_geodetic(lat, lon, height))
    assert lat2 == pytest.approx(lat, abs=1e-11)  # 0.06 mm
    assert np.cos(lon2 - lon) == pytest.approx(1.0, abs=1e-20)
    assert height2 == pytest.approx(height, abs=1e-6)


@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 30 * 86400.0), vectors)
def test_eci_ecef_round_trip_and_orthonormality(offset_s, r):
    matrix = ecef_from_eci_matrix(after(EPOCH, [offset_s]))
    np.testing.assert_allclose(matrix @ transpose(matrix), np.eye(3)[None], atol=1e-14)
    assert np.linalg.det(matrix[0]) == pytest.approx(1.0, abs=1e-14)
    back = rotate(transpose(matrix), rotate(matrix, r[None]))
    np.testing.assert_allclose(back[0], r, rtol=0, atol=1e-12 * np.linalg.norm(r))


def test_eci_to_ecef_matches_erfa_c2t06a():
    """R3(ERA)·C2I (C2I interpolated on hourly nodes) equals erfa's full matrix with zero polar motion."""
    times = EPOCH + np.arange(0, 7 * 3600, 97) * np.timedelta64(1, "s")
    tt, ut = julian_date(times, "TT"), julian_date(times, "UTC")
    expected = erfa.c2t06a(tt[0], tt[1], ut[0], ut[1], 0.0, 0.0)
    assert np.max(np.abs(ecef_from_eci_matrix(times) - expected)) < 1e-9
    assert np.max(np.abs(gcrs_to_cirs(times) - _c2i_exact(times))) < 1e-10


def test_earth_rotation():
    """The ECEF frame turns at ω_E about the pole; ω_E in ECI is ω_E times the CIP (≈ z, 0.1° in 2024)."""
    matrix = ecef_from_eci_matrix(after(EPOCH, [0.0, 1.0]))
    relative = matrix[1] @ matrix[0].T  # frame rotation over one second
    assert np.arctan2(relative[0, 1], relative[0, 0]) == pytest.approx(OMEGA_EARTH, rel=1e-6)
    omega = earth_angular_velocity_eci(after(EPOCH, [0.0]))[0]
    assert np.linalg.norm(omega) == pytest.approx(OMEGA_EARTH, rel=1e-12)
    assert 0.05 < np.degrees(np.arccos(omega[2] / OMEGA_EARTH)) < 0.2


@settings(max_examples=100, deadline=None)
@given(latitudes, longitudes)
def test_enu_basis_is_orthonormal_and_up_is_the_ellipsoid_normal(lat, lon):
    basis = enu_basis(lat, lon)
    np.testing.assert_allclose(basis.T @ basis, np.eye(3), atol=1e-14)
    east, north, up = basis.T
    np.testing.assert_allclose(np.cross(east, north), up, atol=1e-14)
    step = 10.0
    normal = (ecef_from_geodetic(lat, lon, step) - ecef_from_geodetic(lat, lon, 0.0)) / step
    np.testing.assert_allclose(normal, up, atol=1e-9)
    north_step = ecef_from_geodetic(lat + 1e-7, lon, 0.0) - ecef_from_geodetic(lat, lon, 0.0)
    assert north_step @ north > 0.99 * np.linalg.norm(north_step)


@settings(max_examples=100, deadline=None)
@given(vectors, vectors)
def test_orbit_frame_is_orthonormal_and_right_handed(r, v):
    if np.linalg.norm(np.cross(r, v)) < 1e-3 * np.linalg.norm(r) * np.linalg.norm(v):
        return  # (anti)parallel r and v define no orbit plane
    frame = orbit_frame(r, v)
    np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
    assert np.linalg.det(frame) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(frame[:, 0], v / np.linalg.norm(v), atol=1e-15)
    h = np.cross(r, v)
    np.testing.assert_allclose(frame[:, 1], -h / np.linalg.norm(h), atol=1e-15)


def test_orbit_frame_k_is_nadir_on_a_circular_orbit():
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    r, v = orbit.state_eci(np.linspace(0.0, orbit.period, 50))
    frame = orbit_frame(r, v)
    np.testing.assert_allclose(frame[:, :, 2], -r / np.linalg.norm(r, axis=1, keepdims=True), atol=1e-12)
