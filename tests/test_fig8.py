"""Fig. 8 as modelled: the drawing's geometry is the scenario's, checked against closed forms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from shiftmass.analyses import fig8_cubesat_model
from shiftmass.simulation.scenario import build_mass_system, load_scenario

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "lqr_cubesat.toml"


def test_fig8_geometry_matches_closed_forms(tmp_path):
    png, netcdf = fig8_cubesat_model.run(tmp_path)
    assert png.stat().st_size > 20_000
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        # a box is symmetric about its centre along the flow: the CoP lies on the roll axis through the centre
        np.testing.assert_allclose(data.centre_of_pressure.values, data.box_centre.values, atol=1e-12)
        np.testing.assert_allclose(data.box_centre.values, [-0.005, -0.0005, 0.0003], atol=1e-15)
        travel = data.rail_end.values - data.rail_start.values
        np.testing.assert_allclose(travel, 0.070 * np.eye(3), atol=1e-15)  # 70 mm along each rail's own axis
        # authority m (travel / 2) / M_tot = 0.15 · 0.035 / 2.885 kg (the paper's 1.82 mm)
        np.testing.assert_allclose(data.control_authority.values, 0.15 * 0.035 / 2.885, rtol=1e-12)
        assert abs(float(data.control_authority[0]) - 1.82e-3) < 5e-6
        np.testing.assert_allclose(data.system_com_home.values, 0.0, atol=1e-15)  # Σ m_n home_n = 0
        assert "caption" in data.attrs and "1.82 mm" in data.attrs["caption"]


def test_the_example_scenario_flies_the_drawn_vehicle():
    drawn = fig8_cubesat_model.compute()
    system = build_mass_system(load_scenario(EXAMPLE))
    np.testing.assert_allclose(system.host.reference_point, drawn.box_centre.values, atol=1e-15)
    np.testing.assert_allclose([m.home for m in system.masses], drawn.home.values, atol=1e-15)
    np.testing.assert_allclose([m.mass for m in system.masses], drawn.mass_kg.values, rtol=1e-15)
