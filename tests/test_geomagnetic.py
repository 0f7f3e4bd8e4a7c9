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


@pytest.mark.parametrize("when", ["2024-06-21T00:00:00", "2021-03-28T12:00:00", "1903-07-01T00:00:00",
                                  "2029-12-31T00:00:00"])
def test_held_coefficient_synthesis_matches_ppigrf(when):
    """Our synthesis from the coefficients read once against ppigrf's own evaluation (which re-reads the file
    each call): random points from the ground to 1000 km, dates across the model span, to 1e-6 nT."""
    from shiftmass.models.environment.geomagnetic import gauss_coefficients, igrf_spherical

    rng = np.random.default_rng(5)
    radius = 6371.2e3 + rng.uniform(0.0, 1000e3, 400)
    colatitude = np.arccos(rng.uniform(-1.0, 1.0, 400))
    longitude = rng.uniform(-np.pi, np.pi, 400)
    ours = igrf_spherical(radius, colatitude, longitude, np.datetime64(when, "ns"))
    theirs = ppigrf.igrf_gc(radius / 1e3, np.degrees(colatitude), np.degrees(longitude),
                            datetime.datetime.fromisoformat(when))
    for mine, reference in zip(ours, theirs):
        np.testing.assert_allclose(mine, reference[0], rtol=0.0, atol=1e-6)
    assert gauss_coefficients() is gauss_coefficients()  # read once per process
