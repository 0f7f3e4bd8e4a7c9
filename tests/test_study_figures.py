"""Study figures on the engine (quick versions): files, data and the physics they must show."""

from __future__ import annotations

import numpy as np
import xarray as xr

from shiftmass.analyses.registry import run_figure


def test_fig9_cubesat_detumbles_from_the_paper_initial_rate(tmp_path):
    png, netcdf = run_figure("fig9", tmp_path, quick=True)
    assert png.stat().st_size > 10_000
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        assert data.attrs["status"] == 0
        assert data.euler.attrs["units"] == "rad" and data.travel.attrs["units"] == "m"
        # the paper's start: 0.01 rad/s about each axis relative to the orbit frame, aligned body
        np.testing.assert_allclose(data.euler.values[0], 0.0, atol=1e-6)
        orbit_rate = 2 * np.pi / 5430.0
        np.testing.assert_allclose(data.omega.values[0], [0.01, 0.01 - orbit_rate, 0.01], atol=2e-5)
        error = np.degrees(np.abs(data.euler.values)).max(axis=1)
        assert error.max() > 20.0  # it tumbles first
        assert error[data.time.values > 4000.0].max() < 2.0  # then holds the orbit frame
        assert np.abs(data.travel.values).max() <= 0.035 * 1.01  # within the 70 mm travel


def test_fig7_stabilisation_time_grows_with_altitude(tmp_path):
    """Quick Fig. 7: every 300 km run settles; the thinner air at 350 km (less aerodynamic authority for the
    masses) makes the median stabilisation slower."""
    png, netcdf = run_figure("fig7", tmp_path, quick=True)
    assert png.stat().st_size > 10_000
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        assert list(data.altitude.values) == [300.0, 350.0] and data.failed.values.sum() == 0
        assert data.settled.sel(altitude=300.0) == 4
        times = np.where(np.isfinite(data.stabilisation_time.values), data.stabilisation_time.values, np.inf)
        assert np.median(times[1]) > np.median(times[0])
        low, high = data.mean_ci.sel(altitude=300.0).values
        assert low <= data["mean"].sel(altitude=300.0) <= high
        assert data["three_sigma"].sel(altitude=300.0) > data["mean"].sel(altitude=300.0)
