"""Per-sample metrics and campaign summaries against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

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


def test_failed_sample_uses_finite_rows_and_is_flagged():
    time = np.arange(0.0, 201.0)
    euler = np.full((2, time.size, 3), 0.01)
    euler[1, 101:] = np.nan  # failed at t = 100 s: remaining rows NaN
    torque = np.ones_like(euler)
    torque[1, 101:] = np.nan
    data = trajectories(time, euler, torque=torque, status=[0, 2], reason=["", "left the valid envelope"])
    metrics = sample_metrics(data, 0.05)
    np.testing.assert_allclose(metrics["rms_euler"], 0.01, rtol=1e-12)
    np.testing.assert_allclose(metrics["actuator_effort"].sel(sample=0), 200.0)
    np.testing.assert_allclose(metrics["actuator_effort"].sel(sample=1), 100.0)
    assert metrics["stabilisation_time"][0] == 0.0 and np.isnan(metrics["stabilisation_time"][1])
    assert metrics["failed"].values.tolist() == [False, True]


def synthetic_metrics(values: np.ndarray, failed=None, reasons=None) -> xr.Dataset:
    """Per-sample metrics with every metric (and component) equal to ``values``."""
    n = values.size
    failed = np.zeros(n, bool) if failed is None else np.asarray(failed)
    reasons = np.where(failed, "non-finite state", "") if reasons is None else np.asarray(reasons)
    axis3 = np.repeat(values[:, None], 3, axis=1)
    mass2 = np.repeat(values[:, None], 2, axis=1)
    return xr.Dataset(
        {
            "max_abs_euler": (("sample", "axis"), axis3), "rms_euler": (("sample", "axis"), axis3),
            "actuator_effort": (("sample", "axis"), axis3),
            "max_abs_travel": (("sample", "mass"), mass2), "rms_travel": (("sample", "mass"), mass2),
            "stabilisation_time": ("sample", values),
            "failed": ("sample", failed), "reason": ("sample", reasons.astype(object)),
        },
        coords={"sample": np.arange(n), "axis": AXES, "mass": ["m1", "m2"]},
    )


def test_bootstrap_confidence_interval_of_a_normal_sample():
    n, mean, sigma = 4000, 1.5, 2.0
    values = np.random.default_rng(7).normal(mean, sigma, n)
    summary = summarize_metrics(synthetic_metrics(values))["stabilisation_time"]
    row = dict(zip(summary["statistic"].values, summary.values))
    assert row["n"] == n
    assert row["mean"] == pytest.approx(values.mean(), rel=1e-12)
    assert row["std"] == pytest.approx(values.std(ddof=1), rel=1e-12)
    assert row["three_sigma"] == pytest.approx(values.mean() + 3 * values.std(ddof=1), rel=1e-12)
    half_width = 1.96 * sigma / np.sqrt(n)
    assert row["mean_ci_low"] == pytest.approx(values.mean() - half_width, abs=0.1 * half_width)
    assert row["mean_ci_high"] == pytest.approx(values.mean() + half_width, abs=0.1 * half_width)
    # var(mean + 3 s) ≈ σ²/n + 9 σ²/(2n) for a normal population
    half_width_3s = 1.96 * sigma * np.sqrt(5.5 / n)
    centre = row["three_sigma"]
    assert row["three_sigma_ci_low"] == pytest.approx(centre - half_width_3s, abs=0.1 * half_width_3s)
    assert row["three_sigma_ci_high"] == pytest.approx(centre + half_width_3s, abs=0.1 * half_width_3s)
    assert row["quantile_99_73"] == pytest.approx(np.quantile(values, 0.9973), rel=1e-12)


def test_bootstrap_is_seeded_and_independent_of_chunking(monkeypatch):
    values = np.random.default_rng(3).lognormal(size=(500, 4))
    first = statistics.bootstrap_mean_and_three_sigma(values, 300)
    np.testing.assert_array_equal(first[0], statistics.bootstrap_mean_and_three_sigma(values, 300)[0])
    monkeypatch.setattr(statistics, "_BOOTSTRAP_CHUNK_ELEMENTS", 1)
    second = statistics.bootstrap_mean_and_three_sigma(values, 300)
    np.testing.assert_allclose(first[0], second[0], rtol=1e-14)  # same draws; summation order differs
    np.testing.assert_allclose(first[1], second[1], rtol=1e-14)
    assert not np.array_equal(first[0], statistics.bootstrap_mean_and_three_sigma(values, 300, seed=1)[0])


def test_small_campaign_quantile_is_nan_with_a_note_and_failures_are_counted():
    values = np.linspace(0.0, 1.0, 50)
    failed = np.zeros(50, bool)
    failed[[3, 10, 11]] = True
    reasons = np.where(failed, "non-finite state", "").astype(object)
    reasons[3] = "left the valid envelope"
    summary = summarize_metrics(synthetic_metrics(values, failed, reasons), resamples=200)
    assert summary.attrs["samples"] == 50 and summary.attrs["failed"] == 3 and summary.attrs["succeeded"] == 47
    assert dict(zip(summary["reason"].values, summary["failures"].values.tolist())) == {
        "left the valid envelope": 1, "non-finite state": 2}
    assert np.isnan(summary["max_abs_euler"].sel(statistic="quantile_99_73")).all()
    assert "370" in summary.attrs["notes"]
    ok = np.delete(values, [3, 10, 11])
    np.testing.assert_allclose(summary["rms_travel"].sel(statistic="mean"), ok.mean(), rtol=1e-12)
    np.testing.assert_array_equal(summary["max_abs_euler"].sel(statistic="n"), 47)


def test_non_finite_metric_values_are_left_out_per_metric():
    values = np.arange(10.0)
    data = synthetic_metrics(values)
    data["stabilisation_time"][[0, 1]] = np.nan  # never settled
    summary = summarize_metrics(data, resamples=100)
    assert float(summary["stabilisation_time"].sel(statistic="n")) == 8
    assert float(summary["stabilisation_time"].sel(statistic="mean")) == pytest.approx(values[2:].mean())
    assert float(summary["rms_euler"].sel(axis="yaw", statistic="n")) == 10
