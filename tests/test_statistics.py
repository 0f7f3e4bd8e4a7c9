"""Per-sample metrics and campaign summaries against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from shiftmass.simulation import statistics
from shiftmass.simulation.statistics import sample_metrics, summarize_metrics

AXES = ["roll", "pitch", "yaw"]


def trajectories(time, euler, travel=None, torque=None, status=None, reason=None) -> xr.Dataset:
    """Synthetic batch dataset: ``euler`` (sample, time, axis), ``travel`` (sample, time, mass), ..."""
    euler = np.asarray(euler, dtype=float)
    samples = euler.shape[0]
    travel = np.zeros((samples, time.size, 2)) if travel is None else np.asarray(travel, dtype=float)
    torque = np.zeros_like(euler) if torque is None else np.asarray(torque, dtype=float)
    status = np.zeros(samples, dtype=np.int64) if status is None else np.asarray(status)
    reason = np.array([""] * samples, dtype=object) if reason is None else np.asarray(reason, dtype=object)
    return xr.Dataset(
        {
            "euler": (("sample", "time", "axis"), euler),
            "travel": (("sample", "time", "mass"), travel),
            "actuator_torque": (("sample", "time", "axis"), torque),
            "status": ("sample", status),
            "reason": ("sample", reason),
        },
        coords={"sample": np.arange(samples), "time": time, "axis": AXES, "mass": ["m1", "m2"]},
    )


def test_sinusoid_rms_max_and_effort_closed_forms():
    amplitude, period = 0.3, 100.0
    time = np.linspace(0.0, 3 * period, 3 * 400 + 1)  # whole periods, peaks on the grid
    wave = amplitude * np.sin(2 * np.pi * time / period)
    euler = np.stack([wave, 2 * wave, 0.5 * wave], axis=-1)[None]
    travel = np.stack([0.01 * np.cos(2 * np.pi * time / period), np.full_like(time, -0.02)], axis=-1)[None]
    torque = np.stack([wave, np.full_like(time, 1e-6), np.zeros_like(time)], axis=-1)[None]
    metrics = sample_metrics(trajectories(time, euler, travel, torque)).isel(sample=0)
    np.testing.assert_allclose(metrics["rms_euler"], amplitude / np.sqrt(2) * np.array([1, 2, 0.5]), rtol=1e-12)
    np.testing.assert_allclose(metrics["max_abs_euler"], amplitude * np.array([1, 2, 0.5]), rtol=1e-12)
    np.testing.assert_allclose(metrics["rms_travel"], [0.01 / np.sqrt(2), 0.02], rtol=1e-12)
    np.testing.assert_allclose(metrics["max_abs_travel"], [0.01, 0.02], rtol=1e-12)
    # ∫|A sin| over 3 periods = 3 · 2AP/π (trapezoid error O(dt²)); a constant integrates exactly
    np.testing.assert_allclose(metrics["actuator_effort"][0], 3 * 2 * amplitude * period / np.pi, rtol=1e-4)
    np.testing.assert_allclose(metrics["actuator_effort"][1:], [1e-6 * 3 * period, 0.0], rtol=1e-12)
    assert not bool(metrics["failed"])


@pytest.mark.parametrize("tau, amplitude", [(50.0, 0.5), (200.0, 1.2)])
def test_stabilisation_time_of_exponential_decay(tau, amplitude):
    threshold = np.deg2rad(5.0)
    time = np.arange(0.0, 2000.0 + 1.0, 1.0)
    decay = amplitude * np.exp(-time / tau)
    euler = np.stack([0.2 * decay, decay, -0.5 * decay], axis=-1)[None]  # pitch dominates
    settled = float(sample_metrics(trajectories(time, euler), threshold)["stabilisation_time"][0])
    assert settled == pytest.approx(tau * np.log(amplitude / threshold), abs=1e-3 * tau)


def test_stabilisation_threshold_is_a_parameter():
    time = np.arange(0.0, 1001.0)
    euler = np.repeat((np.exp(-time / 100.0))[None, :, None], 3, axis=2)
    for threshold in (0.1, 0.01):
        settled = float(sample_metrics(trajectories(time, euler), threshold)["stabilisation_time"][0])
        assert settled == pytest.approx(100.0 * np.log(1 / threshold), abs=0.05)
    with pytest.raises(ValueError, match="stabilisation_threshold"):
        sample_metrics(trajectories(time, euler), -1.0)


def test_stabilisation_never_or_from_the_start():
    time = np.arange(0.0, 101.0)
    growing = np.repeat((0.01 * np.exp(time / 20.0))[None, :, None], 3, axis=2)
    small = np.full((1, time.size, 3), 0.01)
    settled = sample_metrics(trajectories(time, np.concatenate([growing, small])), 0.05)["stabilisation_time"]
    assert np.isnan(settled[0]) and settled[1] == 0.0


def test_failed_sample_has_no_finite_prefix_metrics_and_is_flagged():
    """A sample that failed at t = 100 s (rows NaN after it) has no whole-run maximum, RMS or effort: its
    metrics are NaN, not those of the first 100 s (where its maximum was small)."""
    time = np.arange(0.0, 201.0)
    euler = np.full((2, time.size, 3), 0.01)
    euler[1, 101:] = np.nan
    torque = np.ones_like(euler)
    torque[1, 101:] = np.nan
    data = trajectories(time, euler, torque=torque, status=[0, 2], reason=["", "left the valid envelope"])
    metrics = sample_metrics(data, 0.05)
    np.testing.assert_allclose(metrics["rms_euler"].sel(sample=0), 0.01, rtol=1e-12)
    np.testing.assert_allclose(metrics["actuator_effort"].sel(sample=0), 200.0)
    for name in ("max_abs_euler", "rms_euler", "max_abs_travel", "rms_travel", "actuator_effort",
                 "stabilisation_time"):
        assert np.isnan(metrics[name].sel(sample=1)).all(), name
    assert metrics["stabilisation_time"][0] == 0.0
    assert metrics["stabilisation_time"].attrs["run_length_s"] == 200.0
    assert metrics["failed"].values.tolist() == [False, True]


def synthetic_metrics(values: np.ndarray, failed=None, reasons=None, run_length: float = 1e6) -> xr.Dataset:
    """Per-sample metrics with every metric (and component) equal to ``values``."""
    n = values.size
    failed = np.zeros(n, bool) if failed is None else np.asarray(failed)
    reasons = np.where(failed, "non-finite state", "") if reasons is None else np.asarray(reasons)
    axis3 = np.repeat(values[:, None], 3, axis=1)
    mass2 = np.repeat(values[:, None], 2, axis=1)
    data = xr.Dataset(
        {
            "max_abs_euler": (("sample", "axis"), axis3), "rms_euler": (("sample", "axis"), axis3),
            "actuator_effort": (("sample", "axis"), axis3),
            "max_abs_travel": (("sample", "mass"), mass2), "rms_travel": (("sample", "mass"), mass2),
            "stabilisation_time": ("sample", values),
            "failed": ("sample", failed), "reason": ("sample", reasons.astype(object)),
        },
        coords={"sample": np.arange(n), "axis": AXES, "mass": ["m1", "m2"]},
    )
    data["stabilisation_time"].attrs["run_length_s"] = run_length
    return data


def row_of(summary: xr.Dataset, name: str, **component) -> dict:
    variable = summary[name].sel(component) if component else summary[name]
    return dict(zip(summary["statistic"].values, variable.values.astype(float)))


def test_bounded_summary_of_a_normal_sample_against_independent_calculations():
    n, mean, sigma = 4000, 1.5, 2.0
    values = np.random.default_rng(7).normal(mean, sigma, n)
    row = row_of(summarize_metrics(synthetic_metrics(values)), "rms_travel", mass="m1")
    assert (row["n_total"], row["n_failed"], row["n_censored"]) == (n, 0, 0)
    assert row["mean"] == pytest.approx(values.mean(), rel=1e-12)
    assert row["std"] == pytest.approx(values.std(ddof=1), rel=1e-12)
    assert row["three_sigma"] == pytest.approx(values.mean() + 3 * values.std(ddof=1), rel=1e-12)
    # var(mean + 3 s) ≈ σ²/n + 9 σ²/(2n) for a normal population
    half_width_3s = 1.96 * sigma * np.sqrt(5.5 / n)
    assert row["three_sigma_ci_low"] == pytest.approx(row["three_sigma"] - half_width_3s, abs=0.1 * half_width_3s)
    assert row["three_sigma_ci_high"] == pytest.approx(row["three_sigma"] + half_width_3s, abs=0.1 * half_width_3s)
    ordered = np.sort(values)
    assert row["median"] == np.quantile(values, 0.5, method="inverted_cdf")
    assert row["quantile_99"] == np.quantile(values, 0.99, method="inverted_cdf")
    # Wilks: the smallest order k with P(Binomial(n, 0.99) ≤ k − 1) ≥ 0.95, by scipy's binomial directly
    k = next(k for k in range(1, n + 1) if stats.binom.cdf(k - 1, n, 0.99) >= 0.95)
    assert row["tolerance_99_95"] == ordered[k - 1]
    # normal-theory check of the same bound: within its sampling spread of μ + z₀.₉₉ σ (n = 4000)
    assert row["tolerance_99_95"] == pytest.approx(mean + stats.norm.ppf(0.99) * sigma, abs=0.25 * sigma)
    low, high = row["quantile_99_ci_low"], row["quantile_99_ci_high"]
    lo_k = np.searchsorted(ordered, low) + 1
    hi_k = np.searchsorted(ordered, high) + 1
    assert stats.binom.cdf(hi_k - 1, n, 0.99) - stats.binom.cdf(lo_k - 1, n, 0.99) >= 0.95
    assert row["tolerance_99_95_n_needed"] == 299


def test_wilks_sample_count_and_order_match_the_binomial():
    # all n values below X₍ₙ₎: P(X₍ₙ₎ ≥ q₀.₉₉) = 1 − 0.99ⁿ ≥ 0.95 ⟺ n ≥ ln 0.05 / ln 0.99 = 298.07
    assert statistics.samples_needed(0.99, 0.95) == 299 == int(np.ceil(np.log(0.05) / np.log(0.99)))
    assert statistics.samples_needed(0.95, 0.95) == int(np.ceil(np.log(0.05) / np.log(0.95)))  # 59
    assert statistics.tolerance_order(298) == 0 and statistics.tolerance_order(299) == 299
    for exceedances in (1, 2, 5):
        n = statistics.samples_needed(0.99, 0.95, exceedances)
        assert stats.binom.cdf(n - exceedances - 1, n, 0.99) >= 0.95 > stats.binom.cdf(n - exceedances - 2, n - 1, 0.99)
        assert statistics.tolerance_order(n) == n - exceedances
    assert statistics.samples_needed(0.99, 0.95, 1) == 473  # the classic second-order Wilks count
    with pytest.raises(ValueError, match="coverage"):
        statistics.tolerance_bound([1.0, 2.0], coverage=1.0)


@pytest.mark.parametrize("n", [299, 700])
def test_wilks_bound_covers_the_true_quantile_at_its_confidence(n):
    """Monte Carlo (fixed seed): over 4000 data sets of n standard exponentials, the bound lies above the
    true 99 % quantile ln 100 in the fraction P(Binomial(n, 0.99) ≤ k − 1) of them."""
    trials = 4000
    rng = np.random.default_rng(11)
    data = rng.exponential(size=(trials, n))
    bounds = np.array([statistics.tolerance_bound(row).value for row in data])
    k = statistics.tolerance_order(n)
    expected = stats.binom.cdf(k - 1, n, 0.99)
    covered = np.mean(bounds >= np.log(100.0))
    assert expected >= 0.95
    assert covered == pytest.approx(expected, abs=4 * np.sqrt(expected * (1 - expected) / trials))
    low_high = np.array([statistics.quantile_interval(row, 0.5) for row in data[:1000]])
    inside = np.mean((low_high[:, 0] <= np.log(2.0)) & (np.log(2.0) <= low_high[:, 1]))
    assert inside >= 0.95 - 4 * np.sqrt(0.95 * 0.05 / 1000)


def test_failed_samples_count_as_exceeding_every_requirement():
    values = np.linspace(0.0, 1.0, 300)
    failed = np.zeros(300, bool)
    assert statistics.requirement_met(values, 1.0, failed=failed).met
    failed[17] = True  # a single diverged sample, whatever its (finite-prefix) value
    check = statistics.requirement_met(values, 1e300, failed=failed)
    assert not check.met and check.bound == np.inf and check.n_exceeding == 1 and check.n == 300
    assert check.confidence_achieved == pytest.approx(stats.binom.cdf(298, 300, 0.99), rel=1e-12)
    summary = summarize_metrics(synthetic_metrics(values, failed), resamples=50)
    row = row_of(summary, "max_abs_euler", axis="yaw")
    assert (row["n_total"], row["n_failed"]) == (300, 1)
    assert row["tolerance_99_95"] == np.inf and row["three_sigma"] == np.inf and row["mean"] == np.inf
    assert row["median"] == np.sort(np.where(failed, np.inf, values))[149]
    assert summary.attrs["failed"] == 1 and "exceeding every requirement" in summary.attrs["notes"]
    settling = row_of(summary, "stabilisation_time")
    assert (settling["n_failed"], settling["n_censored"]) == (1, 0)
    assert settling["fraction_settled"] == pytest.approx(299 / 300)


def test_three_sigma_beyond_the_physical_bound_is_flagged():
    values = np.where(np.arange(40) % 2 == 0, 0.05, 3.1)  # |angles| of a bimodal campaign, rad
    summary = summarize_metrics(synthetic_metrics(values), resamples=50, travel_limits={"m1": 3.2, "m2": 100.0})
    yaw = row_of(summary, "max_abs_euler", axis="yaw")
    assert yaw["three_sigma"] > np.pi and yaw["physical_bound"] == np.pi and yaw["three_sigma_exceeds_bound"] == 1
    pitch = row_of(summary, "max_abs_euler", axis="pitch")
    assert pitch["physical_bound"] == np.pi / 2 and pitch["three_sigma_exceeds_bound"] == 1
    travel = summary["max_abs_travel"].sel(statistic="three_sigma_exceeds_bound").values.tolist()
    assert travel == [1.0, 0.0]
    assert np.isnan(row_of(summary, "actuator_effort", axis="roll")["three_sigma_exceeds_bound"])  # no bound


def kaplan_meier_by_hand(times, observed):
    """Product-limit estimate F(t) = 1 − Π (1 − d/r) at the distinct event times (ties: events first)."""
    order = np.lexsort((~observed, times))
    times, observed = times[order], observed[order]
    at_risk, survival, curve = times.size, 1.0, {}
    for t in np.unique(times):
        here = times == t
        deaths = int(observed[here].sum())
        if deaths:
            survival *= 1.0 - deaths / at_risk
            curve[float(t)] = 1.0 - survival
        at_risk -= int(here.sum())
    return curve


def test_kaplan_meier_of_a_known_censoring_pattern():
    """10 samples: settling at 10, 20, 30, 40, 60 s; observation ended (censored) at 25, 35, 50, 100, 100 s."""
    events = np.array([10.0, 20.0, 30.0, 40.0, 60.0])
    censored = np.array([25.0, 35.0, 50.0, 100.0, 100.0])
    times = np.concatenate([events, np.full(5, np.nan)])
    censor = np.concatenate([np.full(5, 100.0), censored])
    result = statistics.time_to_event_summary(times, censor)
    by_hand = kaplan_meier_by_hand(np.concatenate([events, censored]), np.arange(10) < 5)
    # F = 0.1, 0.2, 1 − 0.8·6/7, …; F(60) = 1 − 0.8 · 6/7 · 4/5 · 2/3 = 0.634
    assert by_hand[60.0] == pytest.approx(1 - 0.8 * 6 / 7 * 4 / 5 * 2 / 3, rel=1e-12)
    np.testing.assert_allclose([result.curve_cdf[result.curve_time == t][0] for t in by_hand], list(by_hand.values()),
                               rtol=1e-12)
    assert result.quantiles["km_median"][0] == 60.0  # F first reaches 0.5 at 60 s
    assert result.quantiles["km_q90"][0] == np.inf  # F ends at 0.634: "> run length"
    reference = stats.ecdf(stats.CensoredData(uncensored=events, right=censored)).cdf
    grid = np.unique(np.concatenate([events, censored]))
    first = grid[np.argmax(reference.evaluate(grid) >= 0.5)]
    assert result.quantiles["km_median"][0] == first
    band = reference.confidence_interval(0.95, method="log-log")
    upper, lower = band.high.evaluate(grid), band.low.evaluate(grid)
    assert result.quantiles["km_median"][1] == grid[np.argmax(upper >= 0.5)]
    assert result.quantiles["km_median"][2] == (grid[np.argmax(lower >= 0.5)] if (lower >= 0.5).any() else np.inf)
    assert (result.n_total, result.n_failed, result.n_censored) == (10, 0, 5)
    assert result.fraction_settled == 0.5
    interval = stats.binomtest(5, 10).proportion_ci(0.95, method="exact")
    assert result.fraction_settled_ci == (interval.low, interval.high)


def test_campaign_summary_censors_at_the_run_length_and_never_reports_the_settled_mean():
    """25 samples, run length 10 h: 15 settle at known times, 8 never settle, 2 fail. The Kaplan–Meier
    quantiles equal scipy.stats.ecdf on the same censored data; no statistic is the settled-only mean."""
    run_length = 36_000.0
    rng = np.random.default_rng(5)
    settled = np.sort(rng.uniform(600.0, 30_000.0, 15))
    values = np.concatenate([settled, np.full(10, np.nan)])
    failed = np.zeros(25, bool)
    failed[[23, 24]] = True
    summary = summarize_metrics(synthetic_metrics(values, failed, run_length=run_length), resamples=50)
    row = row_of(summary, "stabilisation_time")
    assert (row["n_total"], row["n_failed"], row["n_censored"]) == (25, 2, 8)
    assert row["fraction_settled"] == pytest.approx(15 / 25) and row["run_length"] == run_length
    reference = stats.ecdf(stats.CensoredData(uncensored=settled, right=np.full(10, run_length))).cdf
    grid = np.concatenate([settled, [run_length]])
    assert row["km_median"] == grid[np.argmax(reference.evaluate(grid) >= 0.5)] == settled[12]  # 13/25 ≥ ½
    assert row["km_q90"] == np.inf  # 15/25 settle: the 90 % quantile is "> 10 h"
    band = reference.confidence_interval(0.95, method="log-log")
    assert row["km_median_ci_low"] == grid[np.argmax(band.high.evaluate(grid) >= 0.5)]
    assert row["km_q90_ci_low"] == (grid[np.argmax(band.high.evaluate(grid) >= 0.9)]
                                    if (band.high.evaluate(grid) >= 0.9).any() else np.inf)
    settled_only = {settled.mean(), settled.mean() + 3 * settled.std(ddof=1), settled.mean() + 3 * settled.std()}
    reported = [v for name in summary.data_vars for v in np.ravel(summary[name].values).astype(float)]
    assert not any(np.isclose(v, s, rtol=1e-9) for v in reported for s in settled_only)
    assert all(np.isnan(row[name]) for name in ("mean", "std", "three_sigma"))
    from shiftmass.cli.summary import summary_record

    summary.attrs.update({"stabilisation_threshold_rad": 0.1, "batches_done": 1, "batches": 1})
    record = summary_record(summary)["metrics"]["stabilisation_time"]
    assert "mean" not in record and "three_sigma" not in record
    assert record["km_q90"]["value"] is None and "> 36000 s" in record["km_q90"]["null_because"]["value"]
    assert record["km_median"]["value"] == settled[12] and record["fraction_settled"]["value"] == pytest.approx(0.6)
    text = repr(record)
    assert not any(f"{s:.6g}"[:6] in text for s in settled_only)


def test_run_length_is_required_to_censor():
    data = synthetic_metrics(np.arange(5.0))
    del data["stabilisation_time"].attrs["run_length_s"]
    with pytest.raises(ValueError, match="run length"):
        summarize_metrics(data, resamples=10)
    assert summarize_metrics(data, resamples=10, run_length=10.0).attrs["run_length_s"] == 10.0


def test_bootstrap_is_seeded_and_independent_of_chunking(monkeypatch):
    values = np.random.default_rng(3).lognormal(size=(500, 4))
    first = statistics.bootstrap_mean_and_three_sigma(values, 300)
    np.testing.assert_array_equal(first[0], statistics.bootstrap_mean_and_three_sigma(values, 300)[0])
    monkeypatch.setattr(statistics, "_BOOTSTRAP_CHUNK_ELEMENTS", 1)
    second = statistics.bootstrap_mean_and_three_sigma(values, 300)
    np.testing.assert_allclose(first[0], second[0], rtol=1e-14)  # same draws; summation order differs
    np.testing.assert_allclose(first[1], second[1], rtol=1e-14)
    assert not np.array_equal(first[0], statistics.bootstrap_mean_and_three_sigma(values, 300, seed=1)[0])


def test_failures_are_counted_by_reason():
    values = np.linspace(0.0, 1.0, 50)
    failed = np.zeros(50, bool)
    failed[[3, 10, 11]] = True
    reasons = np.where(failed, "non-finite state", "").astype(object)
    reasons[3] = "left the valid envelope"
    summary = summarize_metrics(synthetic_metrics(values, failed, reasons), resamples=200)
    assert summary.attrs["samples"] == 50 and summary.attrs["failed"] == 3 and summary.attrs["succeeded"] == 47
    assert dict(zip(summary["reason"].values, summary["failures"].values.tolist())) == {
        "left the valid envelope": 1, "non-finite state": 2}
    assert np.isnan(summary["max_abs_euler"].sel(statistic="tolerance_99_95")).all()  # 50 < 299
    assert "299" in summary.attrs["notes"]
    np.testing.assert_array_equal(summary["max_abs_euler"].sel(statistic="n_failed"), 3)
    np.testing.assert_array_equal(summary["max_abs_euler"].sel(statistic="n_total"), 50)


def test_cell_statistics_of_many_cells_equal_each_cell_alone():
    """The studies' per-cell statistics in one bootstrap pass (analyses.common.cell_statistics) are those of each
    cell alone, to the bit; a cell with a failed or non-finite sample keeps +∞ moments, never a finite prefix."""
    from shiftmass.analyses.common import cell_statistics, sample_statistics

    rng = np.random.default_rng(3)
    values = rng.lognormal(1.0, 0.5, (12, 100))
    failed = np.zeros(values.shape, dtype=bool)
    failed[3, 7] = True
    values[5, 2] = np.nan
    together = cell_statistics(values, failed)
    for cell, flags, mine in zip(values, failed, together):
        alone = sample_statistics(cell, flags)
        assert mine.keys() == alone.keys()
        for key in alone:
            assert mine[key] == alone[key] or (np.isnan(mine[key]) and np.isnan(alone[key])), key
    assert together[3]["three_sigma"] == together[5]["three_sigma"] == np.inf
    assert together[3]["n_failed"] == together[5]["n_failed"] == 1
    assert np.isfinite(together[4]["three_sigma"])
