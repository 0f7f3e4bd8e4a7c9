"""Vehicle-size study: the 1-DOF range follows the static balance of Eq. (37), y = d_p ψ_flow (M + m)/m, which
does not depend on R when d_p scales with R."""

from __future__ import annotations

import numpy as np
import xarray as xr

from shiftmass.analyses import size_study
from shiftmass.analyses.common import EPOCH, LTAN_H
from shiftmass.models.environment.activity import solar_activity
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.track import evaluate_environment


def test_size_study_follows_the_static_balance(tmp_path):
    png, netcdf = size_study.run(tmp_path, quick=True)
    assert png.stat().st_size > 20_000
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        orbit = sun_synchronous_orbit(300e3, LTAN_H, EPOCH)
        t = np.linspace(0.0, orbit.period, 361)
        psi = np.abs(evaluate_environment(orbit, t, solar_activity("moderate"), wind="hwm14").psi_flow).max()
        mu = size_study.MASS_FRACTION
        static = 100.0 * size_study.D_P_OVER_RADIUS * np.tan(psi) * (1.0 + mu) / mu  # % of R, Eq. (37)
        # the mean over samples of max |travel| (C_D dispersion scales drag and authority alike, so it cancels)
        mean_range = data.shifting_range.mean("sample").sel(altitude=300.0).values
        # the smallest sphere has the highest ω_n ∝ 1/R, hence the most quasi-static response
        assert abs(mean_range[0] / static - 1.0) < 0.03, (mean_range, static)
        assert np.all(np.abs(mean_range / static - 1.0) < 0.15)
        assert "caption" in data.attrs and "Eq. 37" in data.attrs["caption"]
