"""Per-sample metrics of trajectories on NumPy arrays: the one implementation behind
``statistics.sample_metrics`` (xarray datasets) and the campaign workers' batches (plain arrays, so a worker
never imports xarray).

Inputs have the time axis second to last: ``euler`` and ``actuator_torque`` (..., time, axis), ``travel``
(..., time, mass), ``status`` (...) with 0 = ok. A sample that failed (status ≠ 0; its rows after the failure
are NaN) has no whole-run value: its metrics are NaN and ``failed`` is set — never the value of the finite
prefix. RMS values are time-weighted, sqrt(∫x² dt / T), and the effort is ∫|τ| dt, both by the trapezoid
rule; the stabilisation time is the first time after which max over axes of |euler| stays below the
threshold, the crossing interpolated linearly (0 if the run starts and stays below, NaN if it never settles
or holds non-finite rows).
"""

from __future__ import annotations

import numpy as np

DEFAULT_STABILISATION_THRESHOLD = float(np.deg2rad(5.0))  # rad, on max over axes of |euler|

METRIC_UNITS = {
    "max_abs_euler": "rad",
    "rms_euler": "rad",
    "max_abs_travel": "m",
    "rms_travel": "m",
    "actuator_effort": "N m s",
    "stabilisation_time": "s",
}
METRIC_COMPONENT = {"max_abs_euler": "axis", "rms_euler": "axis", "max_abs_travel": "mass", "rms_travel": "mass",
                    "actuator_effort": "axis", "stabilisation_time": None}
"""The dimension each metric keeps besides the leading ones (None: one value per sample)."""
METRIC_SOURCE = {"max_abs_euler": "euler", "rms_euler": "euler", "max_abs_travel": "travel", "rms_travel": "travel",
                 "actuator_effort": "actuator_torque", "stabilisation_time": "euler"}
"""The trajectory variable each metric reduces (its attributes carry over, the units replaced)."""


def check_threshold(stabilisation_threshold: float) -> float:
    if stabilisation_threshold <= 0.0 or not np.isfinite(stabilisation_threshold):
        raise ValueError(f"stabilisation_threshold = {stabilisation_threshold!r}: must be a finite angle > 0 rad")
    return float(stabilisation_threshold)


def metric_arrays(time: np.ndarray, euler: np.ndarray, travel: np.ndarray, actuator_torque: np.ndarray,
                  status: np.ndarray, stabilisation_threshold: float = DEFAULT_STABILISATION_THRESHOLD,
                  source_attrs: dict | None = None) -> dict:
    """``{name: (values, attrs)}`` of every metric of :data:`METRIC_UNITS` (values (..., component) or (...)) and
    ``failed`` (bool (...)); see the module docstring. ``source_attrs`` ({"euler": attrs, …}): the attributes
    of the trajectory variables, carried over to their metrics (:data:`METRIC_SOURCE`) with the units
    replaced."""
    threshold = check_threshold(stabilisation_threshold)
    time = np.asarray(time, dtype=float)
    failed = np.asarray(status) != 0
    time_last = {"euler": np.moveaxis(euler, -2, -1), "travel": np.moveaxis(travel, -2, -1),
                 "actuator_torque": np.moveaxis(actuator_torque, -2, -1)}
    values = {
        "max_abs_euler": max_abs(time_last["euler"], time),
        "rms_euler": rms(time_last["euler"], time),
        "max_abs_travel": max_abs(time_last["travel"], time),
        "rms_travel": rms(time_last["travel"], time),
        "actuator_effort": abs_integral(time_last["actuator_torque"], time),
        "stabilisation_time": settling_time(np.max(np.abs(euler), axis=-1), time, threshold),
    }
    result = {}
    for name, value in values.items():
        mask = failed if METRIC_COMPONENT[name] is None else failed[..., None]
        attrs = {**(source_attrs or {}).get(METRIC_SOURCE[name], {}), "units": METRIC_UNITS[name]}
        result[name] = (np.where(mask, np.nan, value), attrs)
    result["stabilisation_time"][1].update(threshold_rad=threshold,
                                          run_length_s=float(time[-1]) if time.size else float("nan"))
    result["failed"] = (failed, {})
    return result


def settling_time(envelope: np.ndarray, time: np.ndarray, threshold: float) -> np.ndarray:
    """First time after which ``envelope`` (..., time) stays below ``threshold`` (see the module docstring)."""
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


def max_abs(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    """max |values| over the last (time) axis; NaN where no value is finite."""
    magnitude = np.where(np.isfinite(values), np.abs(values), -np.inf).max(axis=-1)
    return np.where(np.isfinite(magnitude), magnitude, np.nan)


def _segments(values: np.ndarray, time: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Trapezoid means of ``values`` on each time step and the step lengths, both zero where invalid."""
    valid = np.isfinite(values[..., 1:]) & np.isfinite(values[..., :-1])
    mean = np.where(valid, 0.5 * (values[..., 1:] + values[..., :-1]), 0.0)
    step = np.where(valid, np.diff(time), 0.0)
    return mean * step, step


def abs_integral(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    """∫|values| dt over the last (time) axis, trapezoid rule."""
    area, _ = _segments(np.abs(values), time)
    return area.sum(axis=-1)


def rms(values: np.ndarray, time: np.ndarray) -> np.ndarray:
    """sqrt(∫values² dt / T) over the last (time) axis, trapezoid rule; NaN without a valid step."""
    area, step = _segments(values * values, time)
    duration = step.sum(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(duration > 0.0, np.sqrt(area.sum(axis=-1) / duration), np.nan)
