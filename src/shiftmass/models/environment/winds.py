"""Velocity of the local atmosphere in ECI (paper, "Wind Model").

The atmosphere co-rotates rigidly with the Earth, ω_E × r, and HWM14 adds a horizontal wind (meridional
+north, zonal +east, m/s, vertical wind not modelled) given in the local geodetic ENU frame, rotated here
to ECI. Model names: "corotation" (co-rotation only) and "hwm14" (co-rotation + HWM14).
HWM14's 3-hour ap is taken from the activity level (< 0 would mean quiet time only).
"""

from __future__ import annotations

import numpy as np

from shiftmass.models.validation import choice
from shiftmass.models.environment.frames import enu_basis, rotate, transpose
from shiftmass.models.environment.hwm14 import hwm14
from shiftmass.models.environment.time import day_of_year, ut_seconds

WIND_MODELS = ("corotation", "hwm14")


def corotation_velocity_eci(r_eci: np.ndarray, omega_eci: np.ndarray) -> np.ndarray:
    """Velocity (m/s, ECI) of air rotating rigidly with the Earth: ω_E × r."""
    return np.cross(omega_eci, r_eci)


def hwm14_wind_enu(times, lat: np.ndarray, lon: np.ndarray, alt_m: np.ndarray, ap3h: float,
                   mlt_node_step_s: float | None = None) -> np.ndarray:
    """HWM14 horizontal wind (m/s) in local ENU components (..., 3), up component 0.

    ``lat``, ``lon`` geodetic (rad), ``alt_m`` geodetic height (m), ``ap3h`` the 3-hour ap index;
    ``mlt_node_step_s`` as in :func:`hwm14.hwm14` (times in order only).
    """
    meridional, zonal = hwm14(day_of_year(times), ut_seconds(times), np.asarray(alt_m) / 1e3,
                              np.degrees(lat), np.degrees(lon), ap3h, mlt_node_step_s)
    return np.stack([zonal, meridional, np.zeros_like(zonal)], axis=-1)


def atmosphere_velocity_eci(model: str, times, r_eci: np.ndarray, omega_eci: np.ndarray, lat: np.ndarray,
                            lon: np.ndarray, alt_m: np.ndarray, ecef_from_eci: np.ndarray,
                            ap3h: float, mlt_node_step_s: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Inertial velocity of the air at the spacecraft (m/s, ECI) and the horizontal wind alone (ECI).

    ``model``: "corotation" (wind = 0) or "hwm14". ``ecef_from_eci``: R_ECEF,ECI (n, 3, 3) at ``times``;
    ``mlt_node_step_s`` as in :func:`hwm14_wind_enu`.
    """
    corotation = corotation_velocity_eci(r_eci, omega_eci)
    if choice("wind", model, WIND_MODELS) == "corotation":
        return corotation, np.zeros_like(corotation)
    wind_ecef = rotate(enu_basis(lat, lon), hwm14_wind_enu(times, lat, lon, alt_m, ap3h, mlt_node_step_s))
    wind = rotate(transpose(ecef_from_eci), wind_ecef)
    return corotation + wind, wind
