"""Environment tracks: interpolation against direct evaluation, eclipse, xarray export, numba kernel."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from shiftmass.kernels.interpolation import cubic_evaluate, cubic_spline_coefficients
from shiftmass.models.environment.activity import solar_activity
from shiftmass.models.environment.orbit import NumericalOrbit, sun_synchronous_orbit
from shiftmass.models.environment.track import environment_track, evaluate_environment, mean_density

EPOCH = "2024-06-21T00:00:00"


@pytest.fixture(scope="module")
def orbit():
    return sun_synchronous_orbit(300e3, 10.5, EPOCH)


@pytest.fixture(scope="module")
def track(orbit):
    return environment_track(orbit, orbit.period, step_s=10.0, activity="moderate", wind="hwm14")


def test_interpolation_matches_direct_evaluation(orbit, track):
    """Off-grid times: density within 0.1 %, flow angles within 0.001° (HWM14 wind, 10 s grid)."""
    interpolant = track.interpolant()
    t = np.random.default_rng(7).uniform(0.0, orbit.period, 120)
    direct = evaluate_environment(orbit, t, solar_activity("moderate"), wind="hwm14")
    values = np.array([interpolant(ti) for ti in t])
    density = values[:, interpolant.index("density")]
    assert np.max(np.abs(density / direct.density - 1.0)) < 1e-3
    for name in ("theta_flow", "psi_flow"):
        assert np.degrees(np.max(np.abs(values[:, interpolant.index(name)] - getattr(direct, name)))) < 1e-3
    n_o = values[:, interpolant.index("n_O")]
    assert np.max(np.abs(n_o / direct.number_density[:, 2] - 1.0)) < 1e-3
    np.testing.assert_allclose(values[:, interpolant.index("temperature")], direct.temperature, rtol=1e-4)
    for axis, component in enumerate("xyz"):
        np.testing.assert_allclose(values[:, interpolant.index(f"r_eci_{component}")], direct.r_eci[:, axis],
                                   atol=0.01)
        np.testing.assert_allclose(values[:, interpolant.index(f"b_eci_{component}")], direct.b_eci[:, axis],
                                   atol=1e-9)
    eclipse = values[:, interpolant.index("shadow_margin")] < 0.0
    margin = np.abs(direct.shadow_margin) > 1e3  # away from the shadow boundary
    np.testing.assert_array_equal(eclipse[margin], direct.eclipse[margin])


def test_track_contents_are_plausible(orbit, track):
    s = track.samples
    assert s.t_s[1] - s.t_s[0] == 10.0 and s.t_s[-1] >= orbit.period
    assert np.all((s.density > 5e-12) & (s.density < 1e-10))
    assert np.all((s.altitude > 295e3) & (s.altitude < 325e3))  # oblate Earth under a circular orbit
    assert 0.2 < np.mean(s.eclipse) < 0.45
    b = np.linalg.norm(s.b_eci, axis=1)
    assert np.all((b > 15e-6) & (b < 60e-6))
    assert np.all(np.abs(np.degrees(s.psi_flow)) < 8.0)
    np.testing.assert_allclose(np.linalg.norm(s.sun_eci, axis=1), 1.016 * 1.496e11, rtol=2e-3)  # aphelion month


def test_xarray_export(tmp_path, track):
    dataset = track.to_xarray()
    assert dataset.density.attrs["units"] == "kg m-3"
    assert dataset.psi_flow.attrs["units"] == "rad"
    assert dataset.number_density.dims == ("time", "species")
    assert dataset.b_eci.dims == ("time", "xyz")
    assert dataset.attrs["wind"] == "hwm14" and dataset.attrs["f107"] == 140.0
    path = tmp_path / "track.nc"
    dataset.to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as loaded:
        np.testing.assert_allclose(loaded.density.values, track.samples.density)


def test_track_from_numerical_orbit(orbit):
    numerical = NumericalOrbit(orbit, 600.0)
    track = environment_track(numerical, 600.0, step_s=10.0, wind="corotation")
    assert track.samples.density.shape == (61,)
    assert np.all(np.isfinite(track.interpolant()(305.0)))


def test_mean_density():
    low, high = mean_density(250e3), mean_density(450e3)
    assert 1e-11 < low < 1e-10 and 5e-13 < high < 3e-12
    assert mean_density(300e3, "high") > mean_density(300e3, "low")


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"step_s": 30.0}, r"step_s = 30.0: allowed range is \[0.001, 10\] s"),
        ({"duration_s": np.nan}, r"duration_s = nan: must be finite s"),
        ({"activity": "solar-max"}, r"activity = 'solar-max': unknown"),
        ({"wind": "none"}, r"wind = 'none': unknown; choose one of \['corotation', 'hwm14'\]"),
        ({"atmosphere_model": "dtm2020"}, r"atmosphere_model = 'dtm2020': unknown"),
    ],
)
def test_bad_track_input(orbit, arguments, message):
    values = {"duration_s": 600.0} | arguments
    with pytest.raises(ValueError, match=message):
        environment_track(orbit, **values)


def test_missing_hwm14_files_stop_the_wind_track_only(orbit, tmp_path, monkeypatch):
    """An incomplete copy of the coefficient files (one file only) stops an HWM14 track with install
    instructions; co-rotation still works."""
    (tmp_path / "hwm14").mkdir()
    (tmp_path / "hwm14" / "gd2qd.dat").write_bytes(b"\0" * 16)
    monkeypatch.setenv("SHIFTMASS_DATA_DIR", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="shiftmass data install hwm14"):
        environment_track(orbit, 600.0, wind="hwm14")
    assert environment_track(orbit, 600.0, wind="corotation").samples.density.size == 61


def test_orbit_above_the_atmosphere_model_is_rejected():
    with pytest.raises(ValueError, match=r"alt_m\[0\] = 1100000\.0+\d*: allowed range is \[0, 1e\+06\] m"):
        environment_track(sun_synchronous_orbit(1100e3, 10.5, EPOCH), 600.0, wind="corotation")


def test_interpolant_rejects_times_outside_the_grid(track):
    with pytest.raises(ValueError, match="outside the interpolation grid"):
        track.interpolant()(track.samples.t_s[-1] + 5.0)
    with pytest.raises(ValueError, match="outside the interpolation grid"):
        track.interpolant()(np.nan)


def test_kernel_reproduces_cubics_and_log_channels():
    """Not-a-knot splines are exact for cubic polynomials; exp_mask channels come back exponentiated."""
    step = 10.0
    t = np.arange(12) * step
    cubic = 2.0 + 0.3 * t - 0.01 * t**2 + 1e-4 * t**3
    values = np.stack([cubic, np.log(1e-11) - t / 3e3], axis=-1)
    coefficients = cubic_spline_coefficients(values, step)
    out = np.empty(2)
    for query in (0.0, 3.3, 47.1, 110.0):
        cubic_evaluate(coefficients, 0.0, step, np.array([False, True]), query, out)
        assert out[0] == pytest.approx(2.0 + 0.3 * query - 0.01 * query**2 + 1e-4 * query**3, rel=1e-12)
        assert out[1] == pytest.approx(1e-11 * np.exp(-query / 3e3), rel=1e-12)
    with pytest.raises(ValueError, match="at least 4 samples"):
        cubic_spline_coefficients(values[:3], step)
    # many times at once (the track's spline onto its grid): the loop's evaluation, bit for bit, and the cubic
    from shiftmass.kernels.interpolation import cubic_evaluate_many

    queries = np.linspace(0.0, 110.0, 37)
    many = np.empty((queries.size, 2))
    cubic_evaluate_many(coefficients, 0.0, step, queries, many)
    for query, row in zip(queries, many):
        cubic_evaluate(coefficients, 0.0, step, np.array([False, False]), query, out)
        np.testing.assert_array_equal(row, out)
    np.testing.assert_allclose(many[:, 0], 2.0 + 0.3 * queries - 0.01 * queries**2 + 1e-4 * queries**3, rtol=1e-12)


@pytest.mark.parametrize("altitude, activity", [(250e3, "moderate"), (300e3, "high")])
def test_model_grid_track_is_within_the_documented_tolerance_on_every_channel(altitude, activity):
    """The air models on the MODEL_STEP_S grid, splined onto the 10 s track, against their direct evaluation
    at every track time (2 orbits, HWM14 with its disturbance winds): every channel within
    MODEL_GRID_TOLERANCE, the IGRF field too (1 nT; ≈ 0.16 nT measured); the channels that do not come from
    the coarse grid are the same bits."""
    from shiftmass.models.environment.track import MODEL_GRID_TOLERANCE, MODEL_STEP_S

    tolerance_of = MODEL_GRID_TOLERANCE.__getitem__
    orbit = sun_synchronous_orbit(altitude, 10.5, EPOCH)
    fast = environment_track(orbit, 2.0 * orbit.period, 10.0, activity, "hwm14").samples
    direct = environment_track(orbit, 2.0 * orbit.period, 10.0, activity, "hwm14", model_step_s=None).samples
    field_error = np.max(np.abs(fast.b_eci - direct.b_eci))
    assert field_error < tolerance_of("magnetic_field_T")
    assert 1e-12 < field_error  # really splined from the coarse grid
    assert np.min(np.linalg.norm(direct.b_eci, axis=1)) > 1.5e-5  # the field is there (≥ 15,000 nT in LEO)
    assert MODEL_STEP_S >= 30.0
    tolerance = MODEL_GRID_TOLERANCE
    assert np.max(np.abs(fast.density / direct.density - 1.0)) < tolerance["density"]
    present = np.all(direct.number_density > 0.0, axis=0)  # NO is not modelled by NRLMSISE-00 (NaN)
    assert present.sum() == 8
    np.testing.assert_array_equal(np.isnan(fast.number_density), np.isnan(direct.number_density))
    species_error = np.abs(fast.number_density[:, present] / direct.number_density[:, present] - 1.0)
    assert np.max(species_error) < tolerance["number_density"]
    assert np.max(np.abs(fast.temperature - direct.temperature)) < tolerance["temperature_K"]
    for name in ("wind_eci", "air_velocity_eci", "v_rel_orbit"):
        assert np.max(np.abs(getattr(fast, name) - getattr(direct, name))) < tolerance["wind_m_s"], name
    assert np.max(np.abs(fast.speed - direct.speed)) < tolerance["speed_m_s"]
    for name in ("theta_flow", "psi_flow"):
        assert np.max(np.abs(getattr(fast, name) - getattr(direct, name))) < tolerance["flow_angle_rad"], name
    assert np.max(np.abs(direct.wind_eci)) > 50.0  # the winds are really there
    for name in ("t_s", "r_eci", "v_eci", "latitude", "longitude", "altitude", "sun_eci", "shadow_margin"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(direct, name), err_msg=name)
