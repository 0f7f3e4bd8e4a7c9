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
