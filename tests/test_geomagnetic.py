"""IGRF-14 through ppigrf: frame handling against ppigrf's own geodetic output, magnitudes, bad dates."""

from __future__ import annotations

import datetime

import numpy as np
import ppigrf
import pytest

from shiftmass.models.environment.frames import ecef_from_eci_matrix, ecef_from_geodetic, enu_basis, rotate
from shiftmass.models.environment.geomagnetic import igrf_ecef, igrf_eci

LAT = np.radians([60.0, -30.0, 0.0, 85.0, -75.0])
LON = np.radians([5.0, 120.0, -70.0, 10.0, 140.0])
HEIGHT = np.array([0.0, 300e3, 450e3, 250e3, 400e3])


def test_igrf_matches_ppigrf_geodetic_components():
    b = igrf_ecef(ecef_from_geodetic(LAT, LON, HEIGHT), "2021-03-28")
    east, north, up = np.einsum("nji,nj->in", enu_basis(LAT, LON), b) / 1e-9
    be, bn, bu = ppigrf.igrf(np.degrees(LON), np.degrees(LAT), HEIGHT / 1e3, datetime.datetime(2021, 3, 28))
    np.testing.assert_allclose(east, be[0], atol=0.01)
    np.testing.assert_allclose(north, bn[0], atol=0.01)
    np.testing.assert_allclose(up, bu[0], atol=0.01)


def test_field_magnitude_and_direction():
    b = igrf_ecef(ecef_from_geodetic(LAT, LON, HEIGHT), "2024-06-21")
    magnitude = np.linalg.norm(b, axis=1)
    assert np.all((magnitude > 15e-6) & (magnitude < 65e-6))
    up = np.einsum("nj,nj->n", enu_basis(LAT, LON)[:, :, 2], b)
    assert up[3] < 0.0 and up[4] > 0.0  # points down in the north, up in the south


def test_eci_field_is_the_rotated_ecef_field():
    times = np.datetime64("2024-06-21T00:00") + np.arange(5) * np.timedelta64(600, "s")
    matrix = ecef_from_eci_matrix(times)
    r_ecef = ecef_from_geodetic(LAT, LON, HEIGHT)
    r_eci = rotate(np.swapaxes(matrix, -1, -2), r_ecef)
    b_eci = igrf_eci(r_eci, matrix, "2024-06-21")
    np.testing.assert_allclose(rotate(matrix, b_eci), igrf_ecef(r_ecef, "2024-06-21"), atol=1e-15)


@pytest.mark.parametrize("date", ["1899-12-31", "2031-01-01"])
def test_dates_outside_igrf(date):
    with pytest.raises(ValueError, match=r"date = .*: expected one UTC date in \[1900-01-01, 2030-01-01\]"):
        igrf_ecef(np.array([[7e6, 0.0, 0.0]]), date)
