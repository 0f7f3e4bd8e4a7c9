"""The actuator-savings study (``shiftmass figure savings``): the quick run writes the netCDF data and the
annotated PNG; its pointing metric against scipy; what the masses spare on the same samples."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy.spatial.transform import Rotation

from shiftmass.analyses import savings
from shiftmass.analyses.registry import FIGURES, run_figure


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("savings")
    paths = run_figure("savings", out, quick=True)
    return paths, xr.open_dataset(out / "savings.nc", engine="h5netcdf").load()


def test_pointing_angle_matches_scipy():
    rng = np.random.default_rng(3)
    euler = rng.uniform(-1.2, 1.2, (200, 3))  # roll, pitch, yaw (3-2-1)
    reference = Rotation.from_euler("ZYX", euler[:, ::-1]).magnitude()
    assert np.allclose(savings.pointing_angle(euler), reference, atol=1e-9)


def test_quick_run_writes_the_data_and_the_plot(quick):
    paths, data = quick
    assert FIGURES["savings"] == "shiftmass.analyses.savings"
    assert sorted(p.name for p in paths) == ["savings.nc", "savings.png"]
    assert all(p.stat().st_size > 0 for p in paths)
    assert list(data.vehicle.values) == list(savings.VEHICLES)
    assert list(data.configuration.values) == list(savings.CONFIGURATIONS)
    for name in savings.METRICS:
        assert data[name].dims == ("vehicle", "altitude", "configuration", "sample")
        assert data[name].attrs["units"] == savings.METRICS[name][0]
        for statistic in ("median", "max", "mean"):
            assert f"{name}_{statistic}" in data
    for name in ("failed", "failed_sample", "wheel_capacity", "limit_bounded", "limit_bounded_fraction",
                 "limit_peak_middle", "limit_peak_last", "limit_failed"):
        assert name in data
    assert "What was run" in data.attrs["caption"]
    table = savings.table_markdown(data)
    assert table.count("| cubesat_3u | 300 |") == len(savings.CONFIGURATIONS)


def test_the_masses_spare_the_magnetorquers_on_the_same_samples(quick):
    _, data = quick
    assert int(data.failed.sum()) == 0
    for vehicle in savings.VEHICLES:
        point = data.sel(vehicle=vehicle, altitude=300.0)
        # masses + magnetorquers vs magnetorquers only, sample by sample: less dipole, less energy, better pointing
        with_masses, without = point.sel(configuration="masses_mtq"), point.sel(configuration="mtq_only")
        assert np.all(with_masses.dipole_rms.values < 0.7 * without.dipole_rms.values)
        assert np.all(with_masses.magnetorquer_energy.values < 0.5 * without.magnetorquer_energy.values)
        assert np.all(with_masses.pointing_rms.values < without.pointing_rms.values)
        # wheels: the masses' CoM bias keeps less momentum stored than waiting for the magnetorquers
        mass_unloading = point.sel(configuration="wheels_masses")
        assert np.all(mass_unloading.wheel_capacity_peak.values < point.sel(configuration="wheels_mtq")
                      .wheel_capacity_peak.values)
        assert np.all(mass_unloading.dipole_rms.values == 0.0)
        # sets without wheels store nothing in them and have no unloading events
        assert np.all(with_masses.wheel_momentum_peak.values == 0.0)
        assert np.all(np.isnan(with_masses.unloading_events.values))
        assert np.all(data.limit_bounded.sel(vehicle=vehicle, altitude=300.0).values)
