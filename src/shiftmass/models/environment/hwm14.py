"""HWM14 horizontal wind model: quiet-time HWM14 plus DWM07 disturbance winds (public edge).

Implemented in NumPy from the clean-room specification ``shared/data/hwm14/MODEL.md`` and NRL's
coefficient files shipped with the package or overridden by ``SHIFTMASS_DATA_DIR`` (see ``hwm14_files``).

Units at this edge are the model's published ones: day of year (integer), UT in seconds, altitude in
km, geodetic latitude/longitude in degrees, magnetic local time in hours, ap/Kp indices. They are
converted to SI (m, rad, s) here, once (:func:`_geographic_si`); the model modules below work in SI.
Winds are m/s in the local geographic frame at (glat, glon): meridional positive northward, zonal
positive eastward. All functions broadcast their inputs like NumPy and return float64 arrays of the
broadcast shape (0-d arrays for scalar inputs). Bad inputs raise ``ValueError`` before anything is
computed.
"""

from __future__ import annotations

import numpy as np

from shiftmass.models.environment.dwm07 import disturbance_wind, magnetic_wind
from shiftmass.models.environment.hwm14_basis import HOUR_ANGLE_RATE
from shiftmass.models.environment.hwm14_files import KM, load_coefficients
from shiftmass.models.environment.hwm14_quiet import CHUNK_POINTS, quiet_wind

DAY_RANGE = (0, 999)  # MODEL.md §9: any integer day number 0..999 is used as is (no leap-year logic)
MLT_RAD_PER_HOUR = HOUR_ANGLE_RATE * 3600.0  # ϕ = 15°·MLT


def _finite(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=np.float64)
    bad = ~np.isfinite(array)
    if bad.any():
        raise ValueError(f"{name} must be finite; got {float(array[bad].flat[0])!r} ({int(bad.sum())} non-finite value(s))")
    return array


def _within(name: str, array: np.ndarray, low: float, high: float, unit: str) -> None:
    bad = (array < low) | (array > high)
    if bad.any():
        raise ValueError(
            f"{name} must lie in [{low:g}, {high:g}] {unit}; got {float(array[bad].flat[0])!r} "
            f"({int(bad.sum())} value(s) out of range)"
        )


def _day_number(day_of_year) -> np.ndarray:
    day = _finite("day_of_year", day_of_year)
    fractional = day != np.round(day)
    if fractional.any():
        raise ValueError(
            f"day_of_year must be an integer day number in [{DAY_RANGE[0]}, {DAY_RANGE[1]}]; got "
            f"{float(day[fractional].flat[0])!r} (put the fraction of the day into ut_seconds)"
        )
    _within("day_of_year", day, *DAY_RANGE, "(integer day number)")
    return day


def _geographic_si(day_of_year, ut_seconds, alt_km, glat_deg, glon_deg, *extra):
    """Validate, broadcast and convert to SI: (shape, day, ut_s, alt_m, glat_rad, glon_rad, *extra), 1-D."""
    day = _day_number(day_of_year)
    ut = _finite("ut_seconds", ut_seconds)
    alt = _finite("alt_km", alt_km)
    _within("alt_km", alt, 0.0, np.inf, "km (MODEL.md §9: negative altitudes are undefined)")
    glat = _finite("glat_deg", glat_deg)
    _within("glat_deg", glat, -90.0, 90.0, "degrees")
    glon = _finite("glon_deg", glon_deg)
    arrays = np.broadcast_arrays(day, ut, alt, glat, glon, *extra)
    shape = arrays[0].shape
    day, ut, alt, glat, glon, *extra = (a.ravel() for a in arrays)
    return (shape, day, ut, alt * KM, np.deg2rad(glat), np.deg2rad(glon), *extra)


def hwm14_quiet(day_of_year, ut_seconds, alt_km, glat_deg, glon_deg):
    """Quiet-time HWM14 wind (MODEL.md §5): returns (meridional, zonal) in m/s.

    Parameters: day_of_year (integer 0..999, only the day number is used), ut_seconds (UT in s of
    that day, any real, not wrapped), alt_km (≥ 0, km), glat_deg (geodetic latitude, −90..90°, used
    as spherical latitude), glon_deg (east longitude, any real, degrees).
    """
    shape, day, ut, alt, glat, glon = _geographic_si(day_of_year, ut_seconds, alt_km, glat_deg, glon_deg)
    meridional, zonal = quiet_wind(day, ut, alt, glat, glon, load_coefficients().quiet)
    return meridional.reshape(shape), zonal.reshape(shape)


def dwm07(day_of_year, ut_seconds, alt_km, glat_deg, glon_deg, ap3h):
    """DWM07 disturbance wind alone (MODEL.md §6): returns (meridional, zonal) in m/s.

    Same arguments as :func:`hwm14`; ap3h is the 3-hour ap index, clamped to [0, 400] (so negative
    values give the Kp = 0 disturbance, as the reference's standalone ``dwm07`` entry does).
    """
    ap = _finite("ap3h", ap3h)
    shape, day, ut, alt, glat, glon, ap = _geographic_si(day_of_year, ut_seconds, alt_km, glat_deg, glon_deg, ap)
    coeffs = load_coefficients()
    meridional, zonal = disturbance_wind(day, ut, alt, glat, glon, ap, coeffs.disturbance, coeffs.quasi_dipole)
    return meridional.reshape(shape), zonal.reshape(shape)


def hwm14(day_of_year, ut_seconds, alt_km, glat_deg, glon_deg, ap3h, mlt_node_step_s: float | None = None):
    """HWM14 horizontal wind: returns (meridional, zonal) in m/s, +north and +east (MODEL.md §1.3).

    Parameters (published units, broadcast against each other):
    - day_of_year: integer day number 0..999 (only D is used; no year, no leap-year logic);
    - ut_seconds: universal time in s of that day (any real; values beyond 86400 are not wrapped);
    - alt_km: altitude in km, ≥ 0 (no upper limit; above 200 km the winds relax to the top level);
    - glat_deg: geodetic latitude in degrees, −90..90 (used as spherical latitude);
    - glon_deg: east longitude in degrees, any real (360° periodic);
    - ap3h: current 3-hour ap index. ap3h < 0 selects the quiet-time model only; ap3h ≥ 0 adds the
      DWM07 disturbance wind (ap3h = 0 means Kp = 0, still a nonzero disturbance).

    Total = :func:`hwm14_quiet` + (:func:`dwm07` where ap3h ≥ 0). Non-finite inputs, alt_km < 0,
    |glat_deg| > 90 or a non-integer day raise ``ValueError``; missing or corrupted coefficient files
    raise ``HWM14DataError`` / ``HWM14ChecksumError`` with installation instructions.

    ``mlt_node_step_s``: for points in time order (a track), the antisolar point's QD longitude of the
    magnetic local time is splined from nodes this far apart (``quasi_dipole.magnetic_local_time_angle``,
    < 1e-6 rad); ``None`` evaluates it at every point.
    """
    ap = _finite("ap3h", ap3h)
    shape, day, ut, alt, glat, glon, ap = _geographic_si(day_of_year, ut_seconds, alt_km, glat_deg, glon_deg, ap)
    coeffs = load_coefficients()
    meridional, zonal = np.empty(alt.size), np.empty(alt.size)
    # in blocks, so the quiet wind and the QD conversion of a block share its latitude functions
    for start in range(0, alt.size, CHUNK_POINTS):
        part = slice(start, start + CHUNK_POINTS)
        mer, zon = quiet_wind(day[part], ut[part], alt[part], glat[part], glon[part], coeffs.quiet)
        disturbed = ap[part] >= 0.0  # MODEL.md §1.3
        if disturbed.all():
            d_mer, d_zon = disturbance_wind(day[part], ut[part], alt[part], glat[part], glon[part], ap[part],
                                            coeffs.disturbance, coeffs.quasi_dipole, mlt_node_step_s)
            mer, zon = mer + d_mer, zon + d_zon
        elif disturbed.any():
            i = np.flatnonzero(disturbed) + start
            d_mer, d_zon = disturbance_wind(day[i], ut[i], alt[i], glat[i], glon[i], ap[i], coeffs.disturbance,
                                            coeffs.quasi_dipole, mlt_node_step_s)
            mer[i - start] += d_mer
            zon[i - start] += d_zon
        meridional[part], zonal[part] = mer, zon
    return meridional.reshape(shape), zonal.reshape(shape)


def dwm07b(mlt_h, mlat_deg, kp):
    """DWM07b disturbance wind in magnetic coordinates (MODEL.md §6.4): returns (mer, zon) in m/s.

    mlt_h: magnetic local time in hours (any real, not wrapped); mlat_deg: quasi-dipole latitude in
    degrees, −90..90; kp: Kp index (clamped to [0, 8]). mer is QD-meridional (+north), zon QD-zonal
    (+east).
    """
    mlt = _finite("mlt_h", mlt_h)
    mlat = _finite("mlat_deg", mlat_deg)
    _within("mlat_deg", mlat, -90.0, 90.0, "degrees")
    kp = _finite("kp", kp)
    mlt, mlat, kp = np.broadcast_arrays(mlt, mlat, kp)
    shape = mlt.shape
    mer, zon = magnetic_wind(
        MLT_RAD_PER_HOUR * mlt.ravel(), np.deg2rad(mlat.ravel()), kp.ravel(), load_coefficients().disturbance
    )
    return mer.reshape(shape), zon.reshape(shape)
