"""Monte Carlo statistics: per-sample metrics of trajectories and campaign summaries that never drop a run.

Per-sample metrics (:func:`sample_metrics`) reduce each trajectory over ``time``; they are computed on
datasets with a ``sample`` dimension (one campaign batch) but work for any leading dimensions. A sample
that failed (status ≠ 0; its rows after the failure are NaN) has no whole-run value: its metrics are NaN and
``failed`` is set — never the value of the finite prefix.

Campaign summaries (:func:`summarize_metrics`) use every sample. Per metric they report ``n_total``,
``n_failed`` and ``n_censored``, and

- for the bounded quantities (angles, travel, effort): the empirical median and 99 % quantile (order
  statistics, failed samples counted as exceeding every value, i.e. +∞), a distribution-free confidence
  interval of the 99 % quantile, the one-sided Wilks tolerance bound "99 % of runs below X with 95 %
  confidence" (:func:`tolerance_bound`) and the sample count it needs, and the paper's 3σ value
  (mean + 3 std over all samples; +∞ when a sample failed) with a flag when it exceeds the physical bound;
- for the time-to-event metric (stabilisation time, right-censored at the run length): the fraction
  settled by the end (Clopper–Pearson interval), the Kaplan–Meier median and 90 % quantile
  (``scipy.stats.ecdf`` on ``scipy.stats.CensoredData``) with confidence intervals from the pointwise
  log-log band; a quantile the estimate does not reach is +∞ ("> run length"). No mean of the settled
  subset is computed. Failed samples never settle: they are censored at the run length.

Everything is a deterministic function of the metric values (the bootstrap of the 3σ value has a fixed
seed, :data:`BOOTSTRAP_SEED`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import xarray as xr

from shiftmass.simulation.metrics import (DEFAULT_STABILISATION_THRESHOLD, METRIC_COMPONENT, METRIC_UNITS,
                                          check_threshold, metric_arrays, settling_time)

BOOTSTRAP_SEED = 20_240_621  # seed of the bootstrap Generator (fixed: summaries are reproducible)
BOOTSTRAP_RESAMPLES = 10_000
CONFIDENCE = 0.95
QUANTILE = 0.9973  # the 3σ probability of a normal distribution (legacy column_statistics)
MIN_SAMPLES_QUANTILE = 370  # ≈ 1 / (1 − 0.9973): below it the empirical quantile is an extrapolation
COVERAGE = 0.99  # the population fraction of quantile_99 and tolerance_99_95
KM_QUANTILES = {"km_median": 0.5, "km_q90": 0.9}
_BOOTSTRAP_CHUNK_ELEMENTS = 2**22  # drawn indices per vectorised bootstrap chunk (32 MB of int64)
_PROBABILITY_TOLERANCE = 1e-12  # F(t) ≥ p − tol counts as reaching p (products of fractions are not exact)

TIME_TO_EVENT_METRICS = ("stabilisation_time",)
BOUNDED_METRICS = tuple(name for name in METRIC_UNITS if name not in TIME_TO_EVENT_METRICS)
COUNT_STATISTICS = ("n_total", "n_failed", "n_censored")
BOUNDED_STATISTICS = ("median", "quantile_99", "quantile_99_ci_low", "quantile_99_ci_high", "tolerance_99_95",
                      "tolerance_99_95_n_needed", "mean", "std", "three_sigma", "three_sigma_ci_low",
                      "three_sigma_ci_high", "physical_bound", "three_sigma_exceeds_bound")
TIME_STATISTICS = ("run_length", "fraction_settled", "fraction_settled_ci_low", "fraction_settled_ci_high",
                   "km_median", "km_median_ci_low", "km_median_ci_high", "km_q90", "km_q90_ci_low", "km_q90_ci_high")
SUMMARY_STATISTICS = COUNT_STATISTICS + BOUNDED_STATISTICS + TIME_STATISTICS
"""The ``statistic`` coordinate of a summary; a statistic that does not apply to a metric's kind is NaN.
+∞ means "exceeds": a quantile or bound that falls on a failed sample, or a Kaplan–Meier quantile not
reached by the run length; NaN means undefined (too few samples, or not applicable)."""
STATISTICS = ("n", "mean", "std", "three_sigma", "quantile_99_73",
              "mean_ci_low", "mean_ci_high", "three_sigma_ci_low", "three_sigma_ci_high")
"""Rows of :func:`column_statistics` (moments of a set of finite values, with bootstrap intervals)."""


def sample_metrics(trajectory: xr.Dataset,
                   stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD) -> xr.Dataset:
    """Metrics of each trajectory in ``trajectory`` (reduced over ``time``; ``metrics.metric_arrays``).

    Needs the variables ``euler`` (…, time, axis) rad, ``travel`` (…, time, mass) m,
    ``actuator_torque`` (…, time, axis) N·m and ``status`` (…, 0 = ok); ``time`` in s.

    Returns ``max_abs_euler``, ``rms_euler`` (per axis, rad), ``max_abs_travel``, ``rms_travel`` (per
    mass, m), ``actuator_effort`` = ∫|actuator_torque| dt (per axis, N·m·s, trapezoid rule),
    ``stabilisation_time`` (s, see :func:`stabilisation_time`; attrs ``run_length_s`` = the last output
    time, where a sample that has not settled is censored) and ``failed`` (bool; the reason is the
    trajectory's own ``reason`` variable).
    RMS values are time-weighted: sqrt(∫x² dt / T) by the trapezoid rule. A failed sample's metrics are NaN:
    its run has no whole-run maximum, RMS or effort, and the finite prefix would understate them.
    """
    check_threshold(stabilisation_threshold)
    status = trajectory["status"]
    leading = status.dims
    euler = trajectory["euler"].transpose(*leading, "time", "axis")
    travel = trajectory["travel"].transpose(*leading, "time", "mass")
    torque = trajectory["actuator_torque"].transpose(*leading, "time", "axis")
    arrays = metric_arrays(trajectory["time"].values, euler.values, travel.values, torque.values, status.values,
                           stabilisation_threshold, {name: trajectory[name].attrs
                                                     for name in ("euler", "travel", "actuator_torque")})
    result = {}
    for name, (values, attrs) in arrays.items():
        component = METRIC_COMPONENT.get(name)
        dims = leading + ((component,) if component else ())
        coords = {key: coord for key, coord in trajectory.coords.items() if set(coord.dims) <= set(dims)}
        result[name] = xr.DataArray(values, dims=dims, coords=coords, attrs=attrs)
    return xr.Dataset(result)


def stabilisation_time(euler: xr.DataArray, threshold: float) -> xr.DataArray:
    """First time (s) after which max over axes of |euler| stays below ``threshold`` (rad).

    The crossing is interpolated linearly between the last output point at or above the threshold and
    the next one. 0 (the first time) if the trajectory starts and stays below; NaN if it never settles
    before the end or if the trajectory holds non-finite rows (a failed sample).
    """
    envelope = abs(euler).max("axis", skipna=False)
    time = np.asarray(euler["time"].values, dtype=float)
    return xr.apply_ufunc(settling_time, envelope, input_core_dims=[["time"]],
                          kwargs={"time": time, "threshold": float(threshold)})


def _scipy_stats():
    """``scipy.stats``, imported on first use (≈ 1 s: only summaries and sizing need it)."""
    from scipy import stats

    return stats


# ---------------------------------------------------------------------------------------------------------
# Distribution-free order statistics (bounded quantities; reusable by sizing)


@dataclass(frozen=True)
class ToleranceBound:
    """One-sided upper tolerance bound: with confidence ``confidence``, at least ``coverage`` of the
    population lies below ``value`` (Wilks: the ``order``-th smallest of ``n`` values).

    ``value`` is +∞ when that order statistic is a failed sample (which exceeds every requirement) and NaN
    when ``n < n_needed`` (no order statistic reaches the confidence; ``order`` is then 0)."""

    value: float
    order: int
    n: int
    n_needed: int
    coverage: float
    confidence: float

    @property
    def available(self) -> bool:
        return self.order > 0


@dataclass(frozen=True)
class RequirementCheck:
    """Whether "``coverage`` of the runs have metric ≤ ``limit``" holds with confidence ``confidence``.

    ``met``: the tolerance bound ``bound`` is ≤ ``limit`` (False when too few samples); ``margin`` =
    limit − bound; ``n_exceeding``: samples above the limit, failed ones included;
    ``confidence_achieved``: the largest confidence at which the statement holds with these samples,
    P(Binomial(n, coverage) ≤ n − n_exceeding − 1)."""

    met: bool
    limit: float
    bound: float
    margin: float
    n: int
    n_exceeding: int
    n_needed: int
    coverage: float
    confidence: float
    confidence_achieved: float


def _check_probability(name: str, value: float) -> float:
    value = float(value)
    if not 0.0 < value < 1.0:
        raise ValueError(f"{name} = {value!r}: must be a probability strictly between 0 and 1")
    return value


def exceeding_values(values, failed=None) -> np.ndarray:
    """``values`` (1-D) as floats with failed or non-finite entries set to +∞ (they exceed everything)."""
    values = np.asarray(values, dtype=float).ravel()
    bad = ~np.isfinite(values)
    if failed is not None:
        failed = np.asarray(failed, dtype=bool).ravel()
        if failed.shape != values.shape:
            raise ValueError(f"failed has {failed.size} entries for {values.size} values")
        bad |= failed
    return np.where(bad, np.inf, values)


@lru_cache(maxsize=256)
def tolerance_order(n: int, coverage: float = COVERAGE, confidence: float = CONFIDENCE) -> int:
    """Smallest k (1-based) with P(X₍ₖ₎ ≥ q_coverage) = P(Binomial(n, coverage) ≤ k − 1) ≥ confidence;
    0 when even the largest of n values does not reach the confidence."""
    coverage, confidence = _check_probability("coverage", coverage), _check_probability("confidence", confidence)
    if n < 1:
        return 0
    k = np.arange(1, n + 1)
    reached = _scipy_stats().binom.cdf(k - 1, n, coverage) >= confidence
    return int(k[np.argmax(reached)]) if reached.any() else 0


@lru_cache(maxsize=256)
def samples_needed(coverage: float = COVERAGE, confidence: float = CONFIDENCE, exceedances: int = 0) -> int:
    """Smallest n for which the (n − exceedances)-th order statistic is a tolerance bound (Wilks): 299 for
    99 %/95 % with none above it, 473 with one, …"""
    coverage, confidence = _check_probability("coverage", coverage), _check_probability("confidence", confidence)
    if exceedances < 0:
        raise ValueError(f"exceedances = {exceedances!r}: must be ≥ 0")
    n = exceedances + 1
    while True:
        candidates = np.arange(n, 2 * n + 64)
        reached = _scipy_stats().binom.cdf(candidates - exceedances - 1, candidates, coverage) >= confidence
        if reached.any():
            return int(candidates[np.argmax(reached)])
        n = int(candidates[-1]) + 1


def tolerance_bound(values, coverage: float = COVERAGE, confidence: float = CONFIDENCE,
                    failed=None) -> ToleranceBound:
    """One-sided distribution-free upper tolerance bound of ``values`` (Wilks); failed (or non-finite)
    samples count as +∞. See :class:`ToleranceBound`."""
    ordered = np.sort(exceeding_values(values, failed))
    k = tolerance_order(int(ordered.size), float(coverage), float(confidence))
    return ToleranceBound(value=float(ordered[k - 1]) if k else float("nan"), order=k, n=int(ordered.size),
                          n_needed=samples_needed(coverage, confidence), coverage=float(coverage),
                          confidence=float(confidence))


def requirement_met(values, limit: float, coverage: float = COVERAGE, confidence: float = CONFIDENCE,
                    failed=None) -> RequirementCheck:
    """Check "metric ≤ ``limit`` for ``coverage`` of the runs, with ``confidence``" on the samples
    ``values``; failed or non-finite samples count as exceeding any limit. See :class:`RequirementCheck`."""
    values = exceeding_values(values, failed)
    bound = tolerance_bound(values, coverage, confidence)
    n_exceeding = int(np.count_nonzero(values > limit))
    achieved = float(_scipy_stats().binom.cdf(values.size - n_exceeding - 1, values.size, coverage)) if values.size else 0.0
    met = bool(bound.available and bound.value <= limit)
    return RequirementCheck(met=met, limit=float(limit), bound=bound.value, margin=float(limit - bound.value),
                            n=bound.n, n_exceeding=n_exceeding, n_needed=bound.n_needed, coverage=bound.coverage,
                            confidence=bound.confidence, confidence_achieved=achieved)


def empirical_quantile(values, probability: float, failed=None) -> float:
    """The order statistic X₍⌈n p⌉₎ (inverse of the empirical CDF); failed samples count as +∞."""
    ordered = np.sort(exceeding_values(values, failed))
    if ordered.size == 0:
        return float("nan")
    return float(ordered[max(int(np.ceil(ordered.size * probability - _PROBABILITY_TOLERANCE)), 1) - 1])


def quantile_interval(values, probability: float, confidence: float = CONFIDENCE,
                      failed=None) -> tuple[float, float]:
    """Distribution-free two-sided interval [X₍ₗ₎, X₍ᵤ₎] of the ``probability`` quantile with at least
    ``confidence`` coverage, equal tails: l the largest with P(Binomial(n, p) ≤ l − 1) ≤ α/2, u the smallest
    with P(Binomial(n, p) ≤ u − 1) ≥ 1 − α/2. An end that needs more samples is NaN; failed samples +∞."""
    probability, confidence = (_check_probability("probability", probability),
                               _check_probability("confidence", confidence))
    ordered = np.sort(exceeding_values(values, failed))
    n = ordered.size
    if n == 0:
        return float("nan"), float("nan")
    tail = 0.5 * (1.0 - confidence)
    cdf = _scipy_stats().binom.cdf(np.arange(n), n, probability)  # P(B ≤ k − 1) for k = 1 … n
    lower = np.flatnonzero(cdf <= tail)
    upper = np.flatnonzero(cdf >= 1.0 - tail)
    low = float(ordered[lower[-1]]) if lower.size else float("nan")
    high = float(ordered[upper[0]]) if upper.size else float("nan")
    return low, high


# ---------------------------------------------------------------------------------------------------------
# Time to event (right-censored at the run length)


@dataclass(frozen=True)
class TimeToEvent:
    """Kaplan–Meier summary of a right-censored time to event (``scipy.stats.ecdf``).

    ``quantiles``: {name: (estimate, ci_low, ci_high)}, +∞ where the estimate (or band) does not reach the
    probability by the end of observation ("> run length"). ``curve_time``, ``curve_cdf``, ``curve_low``,
    ``curve_high``: the estimate F(t) = P(settled by t) and its pointwise band, as step functions."""

    n_total: int
    n_failed: int
    n_censored: int
    run_length: float
    fraction_settled: float
    fraction_settled_ci: tuple[float, float]
    quantiles: dict
    confidence: float
    curve_time: np.ndarray
    curve_cdf: np.ndarray
    curve_low: np.ndarray
    curve_high: np.ndarray


def censored_data(times, censoring_time, failed=None):
    """``scipy.stats.CensoredData`` of event ``times`` (NaN: no event by ``censoring_time``, scalar or per
    sample); failed samples never reach the event and are censored at their ``censoring_time``."""
    times = np.asarray(times, dtype=float).ravel()
    censor = np.broadcast_to(np.asarray(censoring_time, dtype=float), times.shape)
    if not np.isfinite(censor).all():
        raise ValueError("censoring_time must be finite (the run length)")
    failed = np.zeros(times.shape, bool) if failed is None else np.asarray(failed, dtype=bool).ravel()
    observed = np.isfinite(times) & ~failed
    if np.any(times[observed] > censor[observed]):
        raise ValueError("an event time exceeds its censoring time (run length)")
    return _scipy_stats().CensoredData(uncensored=times[observed], right=censor[~observed]), observed, failed


def time_to_event_summary(times, censoring_time, failed=None, confidence: float = CONFIDENCE,
                          quantiles: dict | None = None) -> TimeToEvent:
    """Kaplan–Meier summary of ``times`` (see :func:`censored_data`): ``n_censored`` counts the samples that
    did not fail and had no event by the end; ``fraction_settled`` = events / n_total with its exact
    (Clopper–Pearson) interval; the quantiles (default :data:`KM_QUANTILES`) are the first time where the
    estimate F(t) reaches p, with the interval from the pointwise log-log band of F (where the upper band
    reaches p, where the lower band does)."""
    confidence = _check_probability("confidence", confidence)
    quantiles = KM_QUANTILES if quantiles is None else quantiles
    data, observed, failed = censored_data(times, censoring_time, failed)
    n = observed.size
    run_length = float(np.max(np.broadcast_to(np.asarray(censoring_time, float), (max(n, 1),))))
    n_events, n_failed = int(observed.sum()), int(failed.sum())
    nan = float("nan")
    if n == 0:
        empty = np.array([])
        return TimeToEvent(0, 0, 0, run_length, nan, (nan, nan), {name: (nan, nan, nan) for name in quantiles},
                           confidence, empty, empty, empty, empty)
    interval = _scipy_stats().binomtest(n_events, n).proportion_ci(confidence, method="exact")
    result = _scipy_stats().ecdf(data).cdf
    curve_time, curve_cdf = np.asarray(result.quantiles, float), np.asarray(result.probabilities, float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the band is undefined where F = 0 or 1
        band = result.confidence_interval(confidence, method="log-log")
    low = np.where(np.isfinite(band.low.probabilities), band.low.probabilities, curve_cdf)
    high = np.where(np.isfinite(band.high.probabilities), band.high.probabilities, curve_cdf)
    table = {name: (_first_reaching(curve_time, curve_cdf, p), _first_reaching(curve_time, high, p),
                    _first_reaching(curve_time, low, p)) for name, p in quantiles.items()}
    return TimeToEvent(n_total=n, n_failed=n_failed, n_censored=n - n_events - n_failed, run_length=run_length,
                       fraction_settled=n_events / n, fraction_settled_ci=(float(interval.low), float(interval.high)),
                       quantiles=table, confidence=confidence, curve_time=curve_time, curve_cdf=curve_cdf,
                       curve_low=low, curve_high=high)


def _first_reaching(time: np.ndarray, probability: np.ndarray, p: float) -> float:
    """First ``time`` where the step function ``probability`` reaches ``p``; +∞ if it never does."""
    reached = probability >= p - _PROBABILITY_TOLERANCE
    return float(time[np.argmax(reached)]) if reached.any() else float("inf")


# ---------------------------------------------------------------------------------------------------------
# Campaign summaries

EULER_BOUNDS = {"roll": np.pi, "pitch": 0.5 * np.pi, "yaw": np.pi}
"""Physical bound of |Euler| per axis (rad): 3-2-1 sequence, θ ∈ [−π/2, π/2], φ, ψ ∈ (−π, π]."""


def summarize_metrics(metrics: xr.Dataset, resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED,
                      run_length: float | None = None, travel_limits: dict | None = None,
                      coverage: float = COVERAGE, confidence: float = CONFIDENCE,
                      default_run_length: float | None = None) -> xr.Dataset:
    """Campaign summary of per-sample ``metrics`` (dimension ``sample``; with ``failed`` and ``reason``).

    Each variable of :data:`METRIC_UNITS` becomes a variable with its component dimensions (axis, mass)
    plus ``statistic`` (:data:`SUMMARY_STATISTICS`), computed over every sample (module docstring).
    ``run_length`` (s) censors the stabilisation time (default: its ``run_length_s`` attribute, else
    ``default_run_length``);
    ``travel_limits`` ({mass name: largest |travel| allowed, m}) bounds the travel metrics, the Euler
    angles are bounded by :data:`EULER_BOUNDS`. ``failures`` (dimension ``reason``) counts failed samples by
    reason; attrs hold the sample counts, the settings and notes.
    """
    if resamples < 1:
        raise ValueError(f"resamples = {resamples!r}: must be ≥ 1")
    coverage, confidence = _check_probability("coverage", coverage), _check_probability("confidence", confidence)
    failed = np.asarray(metrics["failed"].values, dtype=bool)
    if run_length is None:
        run_length = metrics["stabilisation_time"].attrs.get("run_length_s", default_run_length)
    if run_length is None or not np.isfinite(run_length):
        raise ValueError("summarize_metrics needs the run length (s) to censor the stabilisation time: pass "
                         "run_length=… (per-sample metrics of this version carry it as an attribute)")
    summary = xr.Dataset(coords={"statistic": list(SUMMARY_STATISTICS)})
    variables = {name: metrics[name].transpose("sample", ...) for name in METRIC_UNITS}
    columns = {name: values.values.reshape(values.shape[0], -1).astype(float) for name, values in variables.items()}
    bounded = np.concatenate([columns[name] for name in BOUNDED_METRICS], axis=1)
    bounds = np.concatenate([_physical_bounds(name, variables[name], travel_limits) for name in BOUNDED_METRICS])
    bounded_table = _bounded_table(bounded, failed, bounds, resamples, seed, coverage, confidence)  # one bootstrap
    first = 0
    for name, unit in METRIC_UNITS.items():
        values, width = variables[name], columns[name].shape[1]
        if name in TIME_TO_EVENT_METRICS:
            table = np.stack([_time_statistics(column, failed, float(run_length), coverage, confidence)
                              for column in columns[name].T])
        else:
            table, first = bounded_table[first:first + width], first + width
        component_dims = values.dims[1:]
        coords = {dim: values[dim].values for dim in component_dims if dim in values.coords}
        summary[name] = xr.DataArray(table.reshape(values.shape[1:] + (len(SUMMARY_STATISTICS),)),
                                     dims=component_dims + ("statistic",), coords=coords, attrs={"units": unit})
    summary["stabilisation_time"].attrs["kind"] = "time to event, right-censored at the run length"
    reasons, counts = np.unique(np.asarray(metrics["reason"].values, dtype=str)[failed], return_counts=True)
    summary["failures"] = xr.DataArray(counts.astype(np.int64), dims="reason", coords={"reason": reasons})
    n_needed = samples_needed(coverage, confidence)
    notes = []
    if failed.size < n_needed:
        notes.append(f"tolerance_99_95 needs ≥ {n_needed} samples ({failed.size} run); NaN")
    if failed.any():
        notes.append(f"{int(failed.sum())} failed samples count as exceeding every requirement (+∞); "
                     "mean and 3σ are undefined for the metrics they affect")
    summary.attrs.update({
        "samples": int(failed.size), "succeeded": int((~failed).sum()), "failed": int(failed.sum()),
        "run_length_s": float(run_length), "coverage": coverage, "confidence": confidence,
        "tolerance_samples_needed": n_needed,
        "bootstrap_seed": int(seed), "bootstrap_resamples": int(resamples), "notes": "; ".join(notes),
    })
    return summary


def _physical_bounds(name: str, values: xr.DataArray, travel_limits: dict | None) -> np.ndarray:
    """Largest physically possible value of each component of metric ``name`` (NaN: none known)."""
    width = int(np.prod(values.shape[1:], dtype=int))
    if name in ("max_abs_euler", "rms_euler") and "axis" in values.dims:
        return np.array([EULER_BOUNDS.get(str(axis), np.nan) for axis in values["axis"].values], dtype=float)
    if name in ("max_abs_travel", "rms_travel") and "mass" in values.dims and travel_limits:
        return np.array([float(travel_limits.get(str(mass), np.nan)) for mass in values["mass"].values])
    return np.full(width, np.nan)


def _bounded_table(columns: np.ndarray, failed: np.ndarray, bounds: np.ndarray, resamples: int, seed: int,
                   coverage: float, confidence: float) -> np.ndarray:
    """(components, statistic) table of bounded metrics over all samples (failed or non-finite = +∞)."""
    n, width = columns.shape
    index = {name: i for i, name in enumerate(SUMMARY_STATISTICS)}
    table = np.full((width, len(SUMMARY_STATISTICS)), np.nan)
    complete = []
    n_needed = samples_needed(coverage, confidence)
    for j in range(width):
        values = exceeding_values(columns[:, j], failed)
        row = table[j]
        bad = int(np.isinf(values).sum())
        row[index["n_total"]], row[index["n_failed"]], row[index["n_censored"]] = n, bad, 0
        row[index["median"]] = empirical_quantile(values, 0.5)
        row[index["quantile_99"]] = empirical_quantile(values, coverage)
        row[index["quantile_99_ci_low"]], row[index["quantile_99_ci_high"]] = \
            quantile_interval(values, coverage, confidence)
        row[index["tolerance_99_95"]] = tolerance_bound(values, coverage, confidence).value
        row[index["tolerance_99_95_n_needed"]] = n_needed
        row[index["physical_bound"]] = bounds[j]
        if bad:
            for name in ("mean", "three_sigma", "three_sigma_ci_low", "three_sigma_ci_high"):
                row[index[name]] = np.inf  # a failed sample exceeds everything: the moments are not finite
        elif n:
            complete.append(j)
    if complete:
        moments = column_statistics(columns[:, complete], resamples, seed)
        for source, target in (("mean", "mean"), ("std", "std"), ("three_sigma", "three_sigma"),
                               ("three_sigma_ci_low", "three_sigma_ci_low"),
                               ("three_sigma_ci_high", "three_sigma_ci_high")):
            table[complete, index[target]] = moments[STATISTICS.index(source)]
    three_sigma, bound = table[:, index["three_sigma"]], table[:, index["physical_bound"]]
    with np.errstate(invalid="ignore"):
        table[:, index["three_sigma_exceeds_bound"]] = np.where(np.isfinite(bound) & np.isfinite(three_sigma),
                                                                (three_sigma > bound).astype(float), np.nan)
    return table


def _time_statistics(times: np.ndarray, failed: np.ndarray, run_length: float, coverage: float,
                     confidence: float) -> np.ndarray:
    """Statistic row of a time-to-event metric column (NaN time: not settled by ``run_length``)."""
    index = {name: i for i, name in enumerate(SUMMARY_STATISTICS)}
    row = np.full(len(SUMMARY_STATISTICS), np.nan)
    event = time_to_event_summary(times, run_length, failed, confidence)
    row[index["n_total"]], row[index["n_failed"]], row[index["n_censored"]] = \
        event.n_total, event.n_failed, event.n_censored
    row[index["run_length"]] = run_length
    row[index["fraction_settled"]] = event.fraction_settled
    row[index["fraction_settled_ci_low"]], row[index["fraction_settled_ci_high"]] = event.fraction_settled_ci
    for name, (estimate, low, high) in event.quantiles.items():
        row[index[name]], row[index[f"{name}_ci_low"]], row[index[f"{name}_ci_high"]] = estimate, low, high
    # censored times are > run length ≥ every observed time, so +∞ keeps the order: Wilks still applies
    row[index["tolerance_99_95"]] = tolerance_bound(times, coverage, confidence, failed).value
    row[index["tolerance_99_95_n_needed"]] = samples_needed(coverage, confidence)
    return row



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
