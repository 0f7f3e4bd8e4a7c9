"""Fig. 2 and Fig. 3 analyses in quick mode: files, plotted variables with units, plausible values."""

from __future__ import annotations

import numpy as np
import xarray as xr

from shiftmass.analyses import fig2_density, fig3_winds
from shiftmass.analyses.registry import FIGURES
from shiftmass.cli.main import main


def _open(path):
    return xr.open_dataset(path, engine="h5netcdf")


def test_fig2_density(tmp_path):
    written = fig2_density.run(tmp_path, quick=True)
    assert [p.name for p in written] == ["fig2_density.png", "fig2_density.nc"]
    assert all(p.stat().st_size > 1000 for p in written)
    with _open(written[1]) as data:
        assert data.density.attrs["units"] == "kg m-3"
        assert data.density_variation.attrs["units"] == "percent"
        assert data.altitude.attrs["units"] == "km"
        np.testing.assert_array_equal(data.altitude, [250.0, 300.0, 350.0, 400.0, 450.0])
        mean = data.mean_density.values
        assert np.all(np.diff(mean) < 0.0) and 1e-11 < mean[0] < 1e-10 and 5e-13 < mean[-1] < 3e-12
        variation = data.density_variation.values
        assert np.all(np.abs(variation.mean(axis=1)) < 1e-9)
        assert np.all((variation.max(axis=1) > 20.0) & (variation.max(axis=1) < 100.0))
        assert np.all(variation.min(axis=1) > -70.0)


def test_fig3_winds_and_sideslip(tmp_path):
    written = fig3_winds.run(tmp_path, quick=True)
    assert [p.name for p in written] == ["fig3a_winds.png", "fig3a_winds.nc", "fig3b_sideslip.png",
                                         "fig3b_sideslip.nc"]
    with _open(written[1]) as wind:
        assert wind.zonal_wind.attrs["units"] == "m s-1" and wind.meridional_wind.attrs["units"] == "m s-1"
        assert wind.latitude.attrs["units"] == "degrees_north"
        assert 20.0 < float(wind.wind_speed.max()) < 500.0
    with _open(written[3]) as sideslip:
        assert sideslip.sideslip_hwm14.attrs["units"] == "degree"
        corotation = np.abs(sideslip.sideslip_corotation).max(axis=1).values
        np.testing.assert_allclose(corotation, [3.52, 3.56, 3.60, 3.64, 3.67], atol=0.03)
        windy = np.abs(sideslip.sideslip_hwm14).max(axis=1).values
        assert np.all((windy > 2.5) & (windy < 8.0))
        assert float(np.abs(sideslip.sideslip_hwm14 - sideslip.sideslip_corotation).max()) > 0.2


def test_figures_are_registered_and_run_from_the_cli(tmp_path, capsys):
    assert FIGURES["fig2"] == "shiftmass.analyses.fig2_density"
    assert FIGURES["fig3"] == "shiftmass.analyses.fig3_winds"
    assert main(["figure", "fig2", "--out", str(tmp_path), "--quick"]) == 0
    assert "fig2_density.png" in capsys.readouterr().out


def test_fig2_states_the_ellipsoid_part_of_the_variation(tmp_path):
    """The circular orbit's geodetic height varies by ≈ a f sin²(φ_max) (WGS-84 flattening, closed form to
    first order in f); at a constant geodetic height the along-orbit variation is smaller, and the caption
    says so with the data's numbers."""
    written = fig2_density.run(tmp_path, quick=True)
    with _open(written[1]) as data:
        flattening, equatorial_km = 1.0 / 298.257223563, 6378.137
        for altitude in data.altitude.values:
            row = data.sel(altitude=altitude)
            phi_max = np.radians(float(np.abs(row.geodetic_latitude).max()))
            expected = equatorial_km * flattening * np.sin(phi_max) ** 2
            assert abs(float(np.ptp(row.geodetic_height.values)) - expected) < 0.3
            assert np.ptp(row.density_variation_constant_height.values) < np.ptp(row.density_variation.values)
        caption = data.attrs["caption"]
        assert "constant geodetic height" in caption and "epoch" in caption
        assert f"{np.ptp(data.density_variation_constant_height.values[0]):.0f} %" in caption
