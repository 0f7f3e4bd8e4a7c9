"""Monte Carlo statistics: per-sample metrics of trajectories and campaign summaries.

Per-sample metrics (:func:`sample_metrics`) reduce each trajectory over ``time``; they are computed on
datasets with a ``sample`` dimension (one campaign batch) but work for any leading dimensions. Rows after
a failure are NaN in the trajectory: the integral and extreme-value metrics use the finite part, the
stabilisation time of a failed sample is NaN.

Campaign summaries (:func:`summarize_metrics`) use the samples that did not fail and whose metric is
finite: mean, standard deviation (ddof = 1), the paper's 3σ value (mean + 3·std), the empirical 99.73 %
quantile when at least :data:`MIN_SAMPLES_QUANTILE` values exist, and 95 % confidence intervals of the
mean and of the 3σ value by a percentile bootstrap with a fixed seed (:data:`BOOTSTRAP_SEED`), so a
summary is a deterministic function of the metric values.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

DEFAULT_STABILISATION_THRESHOLD = float(np.deg2rad(5.0))  # rad, on max over axes of |euler|
BOOTSTRAP_SEED = 20_240_621  # seed of the bootstrap Generator (fixed: summaries are reproducible)
BOOTSTRAP_RESAMPLES = 10_000
CONFIDENCE = 0.95
QUANTILE = 0.9973  # the 3σ probability of a normal distribution
MIN_SAMPLES_QUANTILE = 370  # ≈ 1 / (1 − 0.9973): below it the empirical quantile is an extrapolation
_BOOTSTRAP_CHUNK_ELEMENTS = 2**22  # drawn indices per vectorised bootstrap chunk (32 MB of int64)

METRIC_UNITS = {
    "max_abs_euler": "rad",
    "rms_euler": "rad",
    "max_abs_travel": "m",
    "rms_travel": "m",
    "actuator_effort": "N m s",
    "stabilisation_time": "s",
}
STATISTICS = ("n", "mean", "std", "three_sigma", "quantile_99_73",
              "mean_ci_low", "mean_ci_high", "three_sigma_ci_low", "three_sigma_ci_high")


def sample_metrics(trajectory: xr.Dataset,
                   stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD) -> xr.Dataset:
    """Metrics of each trajectory in ``trajectory`` (reduced over ``time``).

    Needs the variables ``euler`` (…, time, axis) rad, ``travel`` (…, time, mass) m,
    ``actuator_torque`` (…, time, axis) N·m and ``status`` (…, 0 = ok); ``time`` in s.

    Returns ``max_abs_euler``, ``rms_euler`` (per axis, rad), ``max_abs_travel``, ``rms_travel`` (per
    mass, m), ``actuator_effort`` = ∫|actuator_torque| dt (per axis, N·m·s, trapezoid rule),
    ``stabilisation_time`` (s, see :func:`stabilisation_time`) and ``failed`` (bool; the reason is the
    trajectory's own ``reason`` variable).
    RMS values are time-weighted: sqrt(∫x² dt / T) by the trapezoid rule over the finite rows.
    """
    if stabilisation_threshold <= 0.0 or not np.isfinite(stabilisation_threshold):
        raise ValueError(f"stabilisation_threshold = {stabilisation_threshold!r}: must be a finite angle > 0 rad")
    time = np.asarray(trajectory["time"].values, dtype=float)
    euler, travel = trajectory["euler"], trajectory["travel"]
    metrics = {
        "max_abs_euler": _reduce_time(euler, time, _max_abs),
        "rms_euler": _reduce_time(euler, time, _rms),
        "max_abs_travel": _reduce_time(travel, time, _max_abs),
        "rms_travel": _reduce_time(travel, time, _rms),
        "actuator_effort": _reduce_time(trajectory["actuator_torque"], time, _abs_integral),
        "stabilisation_time": stabilisation_time(euler, stabilisation_threshold),
        "failed": trajectory["status"] != 0,
    }
    result = xr.Dataset(metrics)
    for name, unit in METRIC_UNITS.items():
        result[name].attrs["units"] = unit
    result["stabilisation_time"].attrs["threshold_rad"] = float(stabilisation_threshold)
    return result


def stabilisation_time(euler: xr.DataArray, threshold: float) -> xr.DataArray:
    """First time (s) after which max over axes of |euler| stays below ``threshold`` (rad).

    The crossing is interpolated linearly between the last output point at or above the threshold and
    the next one. 0 (the first time) if the trajectory starts and stays below; NaN if it never settles
    before the end or if the trajectory holds non-finite rows (a failed sample).
    """
    envelope = abs(euler).max("axis", skipna=False)
    time = np.asarray(euler["time"].values, dtype=float)
    return xr.apply_ufunc(_settling_time, envelope, input_core_dims=[["time"]],
                          kwargs={"time": time, "threshold": float(threshold)})


def _settling_time(envelope: np.ndarray, time: np.ndarray, threshold: float) -> np.ndarray:
    above = envelope >= threshold
    count = envelope.shape[-1]
    if count < 2:
        return np.where(above.any(axis=-1) | ~np.isfinite(envelope).all(axis=-1), np.nan, time[0])
    last_above = count - 1 - np.argmax(above[..., ::-1], axis=-1)
    never_above = ~above.any(axis=-1)
    k = np.clip(last_above, 0, count - 2)
    e_k = np.take_along_axis(envelope, k[..., None], axis=-1)[..., 0]
    e_next = np.take_along_axis(envelope, (k + 1)[..., None], axis=-1)[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = (e_k - threshold) / (e_k - e_next)
    crossing = time[k] + fraction * (time[k + 1] - time[k])
    settled = np.where(never_above, time[0], crossing)
    unsettled = (~never_above & (last_above == count - 1)) | ~np.isfinite(envelope).all(axis=-1)
    return np.where(unsettled, np.nan, settled)


def _reduce_time(values: xr.DataArray, time: np.ndarray, reduction) -> xr.DataArray:
    return xr.apply_ufunc(reduction, values, input_core_dims=[["time"]], kwargs={"time": time})


def _max_abs(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    magnitude = np.where(np.isfinite(values), np.abs(values), -np.inf).max(axis=-1)
    return np.where(np.isfinite(magnitude), magnitude, np.nan)


def _segments(values: np.ndarray, time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Trapezoid means of ``values`` on each time step and the step lengths, both zero where invalid."""
    valid = np.isfinite(values[..., 1:]) & np.isfinite(values[..., :-1])
    mean = np.where(valid, 0.5 * (values[..., 1:] + values[..., :-1]), 0.0)
    step = np.where(valid, np.diff(time), 0.0)
    return mean * step, step


def _abs_integral(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    area, _ = _segments(np.abs(values), time)
    return area.sum(axis=-1)


def _rms(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    area, step = _segments(values * values, time)
    duration = step.sum(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(duration > 0.0, np.sqrt(area.sum(axis=-1) / duration), np.nan)


def summarize_metrics(metrics: xr.Dataset, resamples: int = BOOTSTRAP_RESAMPLES,
                      seed: int = BOOTSTRAP_SEED) -> xr.Dataset:
    """Campaign summary of per-sample ``metrics`` (dimension ``sample``; with ``failed`` and ``reason``).

    Each variable of :data:`METRIC_UNITS` becomes a variable with its component dimensions (axis, mass)
    plus ``statistic`` (see :data:`STATISTICS`; ``n`` is the number of samples used). ``failures``
    (dimension ``reason``) counts failed samples by reason; attrs hold the sample counts, the bootstrap
    settings and notes.
    """
    if resamples < 1:
        raise ValueError(f"resamples = {resamples!r}: must be ≥ 1")
    failed = np.asarray(metrics["failed"].values, dtype=bool)
    variables = [metrics[name].transpose("sample", ...) for name in METRIC_UNITS]
    columns = np.concatenate([v.values.reshape(v.shape[0], -1) for v in variables], axis=1)
    table = _summary_table(columns.astype(float), ~failed, resamples, seed)
    summary = xr.Dataset(coords={"statistic": list(STATISTICS)})
    first = 0
    for (name, unit), values in zip(METRIC_UNITS.items(), variables):
        width = int(np.prod(values.shape[1:], dtype=int))
        coords = {dim: values[dim].values for dim in values.dims[1:] if dim in values.coords}
        summary[name] = xr.DataArray(table[first:first + width].reshape(values.shape[1:] + (len(STATISTICS),)),
                                     dims=values.dims[1:] + ("statistic",), coords=coords, attrs={"units": unit})
        first += width
    reasons, counts = np.unique(np.asarray(metrics["reason"].values, dtype=str)[failed],
                                return_counts=True)
    summary["failures"] = xr.DataArray(counts.astype(np.int64), dims="reason", coords={"reason": reasons})
    notes = []
    if int((~failed).sum()) < MIN_SAMPLES_QUANTILE:
        notes.append(f"quantile_99_73 needs ≥ {MIN_SAMPLES_QUANTILE} valid samples; NaN where fewer")
    summary.attrs.update({
        "samples": int(failed.size), "succeeded": int((~failed).sum()), "failed": int(failed.sum()),
        "bootstrap_seed": int(seed), "bootstrap_resamples": int(resamples), "confidence": CONFIDENCE,
        "notes": "; ".join(notes),
    })
    return summary


def _summary_table(values: np.ndarray, usable: np.ndarray, resamples: int, seed: int) -> np.ndarray:
    """(components, statistic) table; columns sharing the same set of valid samples are bootstrapped together."""
    valid = usable[:, None] & np.isfinite(values)
    table = np.full((values.shape[1], len(STATISTICS)), np.nan)
    if values.shape[1] == 0:
        return table
    patterns, group_of_column = np.unique(valid.T, axis=0, return_inverse=True)
    for group, pattern in enumerate(patterns):
        columns = np.flatnonzero(group_of_column.ravel() == group)
        table[columns] = column_statistics(values[pattern][:, columns], resamples, seed).T
    return table


def column_statistics(values: np.ndarray, resamples: int = BOOTSTRAP_RESAMPLES,
                      seed: int = BOOTSTRAP_SEED) -> np.ndarray:
    """Statistics (rows in :data:`STATISTICS` order) of each column of ``values`` (samples × columns)."""
    n, columns = values.shape
    result = np.full((len(STATISTICS), columns), np.nan)
    result[0] = n
    if n == 0:
        return result
    result[1] = values.mean(axis=0)
    if n >= MIN_SAMPLES_QUANTILE:
        result[4] = np.quantile(values, QUANTILE, axis=0)
    if n < 2:
        return result
    result[2] = values.std(axis=0, ddof=1)
    result[3] = result[1] + 3.0 * result[2]
    boot_mean, boot_three_sigma = bootstrap_mean_and_three_sigma(values, resamples, seed)
    tail = 0.5 * (1.0 - CONFIDENCE)
    result[5:7] = np.quantile(boot_mean, [tail, 1.0 - tail], axis=0)
    result[7:9] = np.quantile(boot_three_sigma, [tail, 1.0 - tail], axis=0)
    return result


def bootstrap_mean_and_three_sigma(values: np.ndarray, resamples: int = BOOTSTRAP_RESAMPLES,
                                   seed: int = BOOTSTRAP_SEED) -> tuple[np.ndarray, np.ndarray]:
    """Bootstrap replicates (resamples × columns) of the mean and of mean + 3·std (ddof = 1).

    Each resample draws n row indices with replacement from ``numpy.random.default_rng(seed)``; it is
    reduced through its multiplicity counts, so the means and second moments of all columns are one
    matrix product (values are centred on their mean first, which keeps the moment formula accurate).
    Resamples are processed in chunks of at most :data:`_BOOTSTRAP_CHUNK_ELEMENTS` drawn indices
    (memory bounded whatever n); the chunking does not change the draws.
    """
    n, columns = values.shape
    rng = np.random.default_rng(seed)
    centre = values.mean(axis=0)
    deviations = values - centre
    moments = np.concatenate([deviations, deviations * deviations], axis=1)  # (n, 2 columns)
    chunk = max(1, _BOOTSTRAP_CHUNK_ELEMENTS // n)
    means = np.empty((resamples, columns))
    three_sigma = np.empty((resamples, columns))
    for start in range(0, resamples, chunk):
        stop = min(start + chunk, resamples)
        rows = stop - start
        drawn = rng.integers(0, n, size=(rows, n)) + n * np.arange(rows)[:, None]
        counts = np.bincount(drawn.ravel(), minlength=rows * n).reshape(rows, n).astype(float)
        sums = counts @ moments  # (rows, 2 columns): Σ d and Σ d² of each resample
        mean_deviation = sums[:, :columns] / n
        variance = (sums[:, columns:] - n * mean_deviation * mean_deviation) / (n - 1)
        means[start:stop] = centre + mean_deviation
        three_sigma[start:stop] = means[start:stop] + 3.0 * np.sqrt(np.maximum(variance, 0.0))
    return means, three_sigma
