"""Fig. 4 analysis (quick grid): files written, netCDF holds the plotted data with units, values physical."""

from __future__ import annotations

import numpy as np
import xarray as xr

from shiftmass.analyses.registry import FIGURES, run_figure


def test_fig4_quick(tmp_path):
    assert FIGURES["fig4"] == "shiftmass.analyses.fig4_sphere_cd"
    paths = run_figure("fig4", tmp_path, quick=True)
    png, netcdf = paths
    assert png.suffix == ".png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert netcdf.suffix == ".nc" and netcdf.parent == png.parent
    with xr.open_dataset(netcdf) as data:
        for name in ("cd_vs_altitude", "cd_vs_altitude_min", "cd_vs_altitude_max", "cd_vs_accommodation"):
            assert data[name].attrs["units"] == "1"
        assert data.altitude.attrs["units"] == "km" and data.altitude_b.attrs["units"] == "km"
        assert list(data.activity.values) == ["low", "moderate", "high"]
        assert data.altitude.min() == 200.0 and data.altitude.max() == 500.0
        assert data.accommodation.min() == 0.8 and data.accommodation.max() == 1.0
        cd_a, cd_b = data.cd_vs_altitude.values, data.cd_vs_accommodation.values
        assert np.all((cd_a > 2.0) & (cd_a < 2.7)) and np.all((cd_b > 2.0) & (cd_b < 2.7))
        assert np.all(data.cd_vs_altitude_min <= data.cd_vs_altitude) and np.all(
            data.cd_vs_altitude <= data.cd_vs_altitude_max)
        # better accommodation -> slower re-emission -> lower drag, at every altitude
        assert np.all(np.diff(cd_b, axis=1) < 0.0)
        # a hotter (high-activity) thermosphere lowers the speed ratio and raises C_D at 200 km
        assert data.cd_vs_altitude.sel(activity="high")[0] > data.cd_vs_altitude.sel(activity="low")[0]
