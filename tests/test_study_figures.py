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


def test_fig5_more_mass_needs_less_travel(tmp_path):
    """Quick Fig. 5: the required range scales like M/m (Eq. 37: the mass's torque authority is D μ/M · y),
    and the PID keeps the yaw error below a degree."""
    png, netcdf = run_figure("fig5", tmp_path, quick=True)
    assert png.stat().st_size > 10_000
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        assert list(data.mass_fraction.values) == [0.02, 0.05] and data.failed.values.sum() == 0
        light, heavy = data.shifting_range_3sigma.sel(mass_fraction=0.02), data.shifting_range_3sigma.sel(mass_fraction=0.05)
        ratio = (light / heavy).values
        assert np.all((ratio > 1.8) & (ratio < 3.2)), ratio  # ≈ 0.05/0.02 = 2.5 through the reduced mass
        assert float(data.attitude_error_3sigma.max()) < 1.0


def test_fig6_unstable_configuration_needs_more_travel(tmp_path):
    """Quick Fig. 6 (d_p = −3 % and +3 % of R): the CoM trailing the CoP needs more shifting range than
    leading it, and the relative range grows with altitude (paper's findings)."""
    _, netcdf = run_figure("fig6", tmp_path, quick=True)
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        travel = data.shifting_range_3sigma
        assert np.all(travel.sel(d_p_over_radius=-0.03).values > travel.sel(d_p_over_radius=0.03).values)
        assert np.all(travel.sel(altitude=400.0).values > travel.sel(altitude=300.0).values)
        assert data.failed.values.sum() == 0
        low, high = data.shifting_range_3sigma_ci.sel(d_p_over_radius=0.03, altitude=300.0).values
        assert low <= travel.sel(d_p_over_radius=0.03, altitude=300.0) <= high
