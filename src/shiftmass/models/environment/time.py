"""UTC handling for the environment models (docs/conventions.md, "Time").

Times are UTC as ``numpy.datetime64[ns]``. UT1 = UTC (|UT1 − UTC| < 0.9 s moves the Earth by < 0.4 km);
TT = UTC + 69.184 s (TAI − UTC = 37 s since 2017) is used only for the Sun and the precession-nutation.
Julian dates are returned in the two-part form erfa expects, split at the preceding midnight so the
fraction keeps nanosecond resolution.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from shiftmass.models.validation import finite_array

TT_MINUS_UTC_S = 69.184
"""TT − UTC (s) assumed for every date (37 s leap seconds + 32.184 s)."""

UNIX_EPOCH_JD = 2440587.5
"""Julian date of 1970-01-01T00:00 UTC."""

NS_PER_S = 1_000_000_000
NS_PER_DAY = 86_400 * NS_PER_S


def utc(value, name: str = "time_utc") -> np.ndarray:
    """``value`` (datetime64, ISO string, ``datetime`` or arrays of them) as ``datetime64[ns]``.

    Raises ValueError naming ``name`` for numbers (ambiguous epoch), unparsable strings and NaT.
    """
    raw = np.asarray(value)
    if raw.dtype.kind in "iufcb":
        raise ValueError(f"{name} = {value!r}: expected UTC date-times (numpy.datetime64, ISO 8601 string or "
                         "datetime), not numbers")
    try:
        times = raw.astype("datetime64[ns]")
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: not a UTC date-time (numpy.datetime64, ISO 8601 string or "
                         "datetime)") from None
    bad = np.isnat(times)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0]) if times.ndim else ()
        raise ValueError(f"{name}{list(index) if index else ''} = NaT: times must be finite")
    return times


def after(epoch: np.datetime64, seconds, name: str = "seconds") -> np.ndarray:
    """UTC instants ``epoch + seconds`` (``seconds`` finite, float s) as ``datetime64[ns]``."""
    offsets = finite_array(name, seconds, "s")
    return utc(epoch, "epoch") + np.rint(offsets * NS_PER_S).astype("timedelta64[ns]")


def day_of_year(times) -> np.ndarray:
    """Day of the year, 1 on January 1st (int64)."""
    t = utc(times)
    return (t.astype("datetime64[D]") - t.astype("datetime64[Y]")).astype(np.int64) + 1


def ut_seconds(times) -> np.ndarray:
    """Seconds since the preceding UTC midnight, in [0, 86400) (float64)."""
    t = utc(times)
    return (t - t.astype("datetime64[D]")).astype(np.int64) / NS_PER_S


def julian_date(times, scale: str = "UTC") -> tuple[np.ndarray, np.ndarray]:
    """Two-part Julian date (jd1 at 0h, jd2 the day fraction) in the time scale "UTC" (= UT1) or "TT"."""
    t = utc(times)
    if scale == "TT":
        t = t + np.timedelta64(int(round(TT_MINUS_UTC_S * NS_PER_S)), "ns")
    elif scale != "UTC":
        raise ValueError(f"scale = {scale!r}: unknown; choose one of ['UTC', 'TT']")
    ns = t.astype(np.int64)
    days, rest = np.divmod(ns, NS_PER_DAY)
    return UNIX_EPOCH_JD + days.astype(np.float64), rest / NS_PER_DAY


_NODE_VALUES: dict = {}  # per process: the last node evaluations of interpolate_slow, oldest first
_NODE_LOCK = threading.Lock()


def interpolate_slow(function: Callable[[np.ndarray], np.ndarray], times, step_s: float) -> np.ndarray:
    """Evaluate a slowly varying ``function(times) -> array (n, ...)`` on nodes and interpolate linearly.

    The nodes span ``times`` with spacing ≤ ``step_s``; used for the precession-nutation matrix and the
    Sun, whose second time derivatives make a one-hour linear interpolation exact to < 1e-10 rad. The node
    values of the last few spans are kept (a track evaluates the frames on two grids of one span).
    """
    t = np.atleast_1d(utc(times))
    start, stop = t.min(), t.max()
    span = (stop - start).astype(np.int64) / NS_PER_S
    if span == 0.0:
        return function(t)
    count = max(2, int(np.ceil(span / step_s)) + 1)
    node_s = np.linspace(0.0, span, count)
    key = (function, int(start.astype(np.int64)), span, count)
    values = _NODE_VALUES.get(key)
    if values is None:
        values = function(after(start, node_s))
        values.flags.writeable = False
        with _NODE_LOCK:
            _NODE_VALUES[key] = values
            while len(_NODE_VALUES) > 8:
                _NODE_VALUES.pop(next(iter(_NODE_VALUES)))
    query_s = (t - start).astype(np.int64) / NS_PER_S
    flat = values.reshape(count, -1)
    out = np.empty((t.size, flat.shape[1]))
    for column in range(flat.shape[1]):
        out[:, column] = np.interp(query_s, node_s, flat[:, column])
    return out.reshape((t.size,) + values.shape[1:])


def spline_onto(t_coarse: np.ndarray, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Not-a-knot cubic spline of ``values`` (m, k) on the uniform ``t_coarse``, evaluated at ``t`` (n,)."""
    step = float(t_coarse[1] - t_coarse[0])
    # numba: on demand, not for scenario checks
    from shiftmass.kernels.interpolation import cubic_evaluate_many, cubic_spline_coefficients

    coefficients = cubic_spline_coefficients(np.ascontiguousarray(values.reshape(len(t_coarse), -1)), step)
    out = np.empty((len(t), coefficients.shape[1]))
    cubic_evaluate_many(coefficients, float(t_coarse[0]), step, np.ascontiguousarray(t, dtype=np.float64), out)
    return out.reshape((len(t),) + values.shape[1:])
