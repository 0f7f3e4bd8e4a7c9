"""Study figures on the engine (quick versions): files, data and the physics they must show."""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy import stats

from shiftmass.analyses.pid_study import RADIUS, scenario_document
from shiftmass.analyses.registry import run_figure
from shiftmass.simulation.engine import prepare
from shiftmass.simulation.scenario import parse_scenario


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


def test_fig7_censors_the_runs_that_do_not_settle(tmp_path):
    """Quick Fig. 7 (300 and 450 km, 4 samples, 10 orbits): every 300 km run settles; in the thin air of
    450 km most do not, and they are counted as censored at the run length — never dropped. The Kaplan–Meier
    statistics equal scipy.stats.ecdf on the same censored data; no settled-only mean is stored."""
    png, netcdf = run_figure("fig7", tmp_path, quick=True)
    assert png.stat().st_size > 10_000
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        assert list(data.altitude.values) == [300.0, 450.0] and data.n_failed.values.sum() == 0
        assert data.n_total.values.tolist() == [4, 4]
        low, high = data.sel(altitude=300.0), data.sel(altitude=450.0)
        assert int(low.n_censored) == 0 and float(low.fraction_settled) == 1.0
        assert int(high.n_censored) > 0 and float(high.fraction_settled) < 1.0
        for altitude in data.altitude.values:
            point = data.sel(altitude=altitude)
            times = point.stabilisation_time.values
            settled = np.isfinite(times)
            assert int(point.n_censored) == int((~settled).sum())
            assert float(point.fraction_settled) == settled.mean()
            assert np.all(times[settled] <= float(point.run_length))
            # run length = the last output of a run of orbits_per_run nodal periods (60 s outputs)
            period = float(point.run_length) / float(point.orbits_per_run)
            assert 5300.0 < period < 5700.0
            reference = stats.ecdf(stats.CensoredData(uncensored=times[settled],
                                                      right=np.full((~settled).sum(), float(point.run_length)))).cdf
            grid = np.sort(np.append(times[settled], float(point.run_length)))
            for name, p in (("km_median", 0.5), ("km_q90", 0.9)):
                reached = reference.evaluate(grid) >= p - 1e-12
                assert float(point[name]) == (grid[np.argmax(reached)] if reached.any() else np.inf), name
        assert np.isinf(float(high.km_median))  # at most 1 of 4 settled: the median is "> T"
        assert not any(name in data for name in ("mean", "three_sigma", "mean_ci", "three_sigma_ci"))
        settled_300 = low.stabilisation_time.values
        stored = np.concatenate([np.ravel(data[name].values).astype(float) for name in data.data_vars])
        assert not np.any(np.isclose(stored, settled_300.mean(), rtol=1e-9))


def test_fig5_more_mass_needs_less_travel(tmp_path):
    """Quick Fig. 5: the required range scales like M/m (Eq. 37: the mass's torque authority is D μ/M · y),
    and the PID keeps the yaw error below a degree."""
    png, netcdf = run_figure("fig5", tmp_path, quick=True, profile="paper")
    assert png.stat().st_size > 10_000
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        assert list(data.mass_fraction.values) == [0.02, 0.05] and data.failed.values.sum() == 0
        # the CoM moves by (m/M)/(1 + m/M) of the travel (Eq. 37: travel ≈ d_p ψ_flow (M + m)/m), and the
        # controller commands the CoM shift, so the travel scales with the inverse reduced mass fraction
        def reduced(fraction):
            return fraction / (1.0 + fraction)

        expected = reduced(0.05) / reduced(0.02)
        light, heavy = data.shifting_range.sel(mass_fraction=0.02), data.shifting_range.sel(mass_fraction=0.05)
        np.testing.assert_allclose((light / heavy).values, expected, rtol=1e-3)  # every sample (same C_D draw)
        three_sigma = data.shifting_range_3sigma
        np.testing.assert_allclose((three_sigma.sel(mass_fraction=0.02) / three_sigma.sel(mass_fraction=0.05)).values,
                                   expected, rtol=1e-3)
        assert float(data.attitude_error_3sigma.max()) < 1.0
        assert not data.shifting_range_3sigma_exceeds_bound.values.any() and data.failed_sample.values.sum() == 0


def test_fig6_unstable_configuration_needs_more_travel(tmp_path):
    """Quick Fig. 6 (d_p = −3 % and +3 % of R): the CoM trailing the CoP needs more shifting range than
    leading it, and the relative range grows with altitude (paper's findings)."""
    _, netcdf = run_figure("fig6", tmp_path, quick=True, profile="paper")
    with xr.open_dataset(netcdf, engine="h5netcdf") as data:
        travel = data.shifting_range_3sigma
        assert np.all(travel.sel(d_p_over_radius=-0.03).values > travel.sel(d_p_over_radius=0.03).values)
        assert np.all(travel.sel(altitude=400.0).values > travel.sel(altitude=300.0).values)
        assert data.failed.values.sum() == 0
        # independent: the quasi-static torque balance about yaw with ψ held at 0, F(y_c cos ψ_f − d_p sin ψ_f)
        # = 0, needs the CoM shift y_c = d_p tan ψ_f, i.e. travel = d_p tan ψ_f (M + m)/m (Eq. 37), over the
        # flow angle ψ_f of the same track (C_D and density cancel). The stable PID (d_p > 0, 300 km) tracks it
        # within 2 % (the residual is its tracking lag); the unstable one overshoots at the start.
        scenario = parse_scenario(scenario_document(300.0, 0.03, 0.03, 1, float(data.attrs["orbits_per_run"])))
        psi_flow = prepare(scenario).nominal_track.samples.psi_flow
        static = 100.0 * scenario.host.d_p * np.abs(np.tan(psi_flow)).max() * (1.0 + 0.03) / 0.03 / RADIUS
        measured = data.shifting_range.sel(d_p_over_radius=0.03, altitude=300.0).values
        np.testing.assert_allclose(measured, static, rtol=0.03)


def test_fig7_lengthens_only_the_unsettled_runs_and_censors_each_at_its_own_end(monkeypatch):
    """With known settling times (orbit period 1 s, runs of n orbits), one doubling 30 → 60: the samples that
    settled in 30 keep their time, the others are run again for 60, and the result equals a 60-orbit run of
    every sample; the Kaplan–Meier quantiles are those of scipy on the per-sample censoring."""
    from shiftmass.analyses import fig7_stabilisation as fig7

    settle = np.array([5.0, 12.0, 29.0, 31.0, 45.0, 59.0, 75.0, 200.0, 20.0, 50.0])
    calls = []

    def fake_run(altitude, samples, orbits, indices=None, profile="paper", earlier=None):
        indices = np.arange(samples) if indices is None else np.asarray(indices)
        calls.append((orbits, indices.tolist(), earlier))
        times = np.where(settle[indices] <= orbits, settle[indices], np.nan)
        return times, np.zeros(indices.size, bool), float(orbits), {int(i): f"run {i} of {orbits:g}" for i in indices}

    monkeypatch.setattr(fig7, "run_altitude", fake_run)
    times, failed, censoring, length, summary = fig7.settle_altitude(450.0, 10, 30.0, 60.0)
    pending = [3, 4, 5, 6, 7, 9]  # the longer runs go on from the shorter runs of the same samples
    assert calls == [(30.0, list(range(10)), None), (60.0, pending, {i: f"run {i} of 30" for i in pending})]
    assert length == 60.0
    np.testing.assert_array_equal(times, np.where(settle <= 60.0, settle, np.nan))
    assert censoring.tolist() == [30.0, 30.0, 30.0, 60.0, 60.0, 60.0, 60.0, 60.0, 30.0, 60.0]
    assert (summary.n_total, summary.n_censored, summary.fraction_settled) == (10, 2, 0.8)
    observed = np.isfinite(times)
    reference = stats.ecdf(stats.CensoredData(uncensored=times[observed], right=censoring[~observed])).cdf
    grid = np.sort(np.concatenate([times[observed], censoring[~observed]]))
    assert summary.quantiles["km_median"][0] == grid[np.argmax(reference.evaluate(grid) >= 0.5)] == 31.0
    assert summary.quantiles["km_q90"][0] == np.inf  # 8/10 settle by 60: "> T"
