"""Neutral atmosphere: NRLMSISE-00 (default) or NRLMSIS 2.1 through ``pymsis`` (paper, "Atmospheric
Density Model").

Solar and geomagnetic indices are always passed to pymsis explicitly, so it never reads or downloads an
index file. pymsis derives the local solar time from UT and longitude (LST = UT + λ/15°), day of year
and seconds of day from the UTC date-time (it truncates to whole seconds; < 1e-5 relative density).

Mass density: pymsis returns the *total* mass density including anomalous oxygen, i.e. what the
NRLMSISE-00 Fortran/C routine ``gtd7d`` returns ("effective mass density for drag"), not the ``gtd7``
value that excludes it. Above ~500 km anomalous O matters (e.g. +23 % at 1000 km, official case 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shiftmass.models.environment.activity import SolarActivity
from shiftmass.models.validation import array_in_range, choice, finite_array, non_negative_array
from shiftmass.models.environment.time import utc

SPECIES: tuple[str, ...] = ("N2", "O2", "O", "He", "H", "Ar", "N", "O_anomalous", "NO")
"""Order of the last axis of ``AtmosphereState.number_density`` (pymsis order)."""

MODELS: dict[str, float] = {"nrlmsise00": 0, "nrlmsis2.1": 2.1}
"""Model names accepted as ``model`` and the pymsis version each selects."""

ALTITUDE_RANGE_KM = (0.0, 1000.0)
"""Geodetic altitudes (km) accepted: the published validity range of NRLMSISE-00 and NRLMSIS 2.1."""


@dataclass(frozen=True)
class AtmosphereState:
    """Atmosphere at a set of points (arrays of the broadcast input shape).

    Attributes
    ----------
    mass_density : total mass density ρ (kg/m³), anomalous oxygen included (gtd7d convention).
    temperature : neutral temperature at the altitude (K).
    number_density : species number densities (m⁻³), last axis in the order of ``SPECIES``:
        N2, O2, O, He, H, Ar, N, anomalous O, NO. NO is NaN for NRLMSISE-00 (not modelled).
    """

    mass_density: np.ndarray
    temperature: np.ndarray
    number_density: np.ndarray

    species = SPECIES

    def species_density(self, name: str) -> np.ndarray:
        """Number density (m⁻³) of one species of ``SPECIES``."""
        return self.number_density[..., SPECIES.index(choice("species", name, SPECIES))]


def atmosphere(time_utc, alt_km, glat_deg, glon_deg, f107, f107a, ap, *, ap_history=None,
               model: str = "nrlmsise00") -> AtmosphereState:
    """Public wrapper in the units the model is published in; inputs broadcast against each other.

    Parameters
    ----------
    time_utc : UTC date-times (``datetime64``, ISO strings or ``datetime``).
    alt_km : geodetic altitude above the WGS-84 ellipsoid (km), in [0, 1000].
    glat_deg, glon_deg : geodetic latitude in [−90, 90] and longitude (east positive) (degrees).
    f107, f107a : daily F10.7 of the previous day and its 81-day centred mean (sfu), ≥ 0.
    ap : daily Ap, ≥ 0.
    ap_history : optional (..., 6) array of 3-hour ap for now, −3 h, −6 h, −9 h and the means over
        12–33 h and 36–57 h before; selects the storm-time ap mode (MSIS switch 9 = −1).
    model : "nrlmsise00" (default) or "nrlmsis2.1".
    """
    times = utc(time_utc)
    alt = array_in_range("alt_km", alt_km, *ALTITUDE_RANGE_KM, unit="km")
    lat = array_in_range("glat_deg", glat_deg, -90.0, 90.0, unit="deg")
    lon = finite_array("glon_deg", glon_deg, unit="deg")
    flux = non_negative_array("f107", f107, unit="sfu")
    flux_mean = non_negative_array("f107a", f107a, unit="sfu")
    daily_ap = non_negative_array("ap", ap)
    history = None if ap_history is None else non_negative_array("ap_history", ap_history)
    if history is not None and (history.ndim == 0 or history.shape[-1] != 6):
        raise ValueError(f"ap_history has shape {history.shape}: the last axis must hold 6 values")
    return _evaluate(times, alt, lat, lon, flux, flux_mean, daily_ap, history, choice("model", model, MODELS))


def atmosphere_si(times, alt_m, lat_rad, lon_rad, activity: SolarActivity,
                  model: str = "nrlmsise00") -> AtmosphereState:
    """Internal SI entry: geodetic altitude (m), latitude and longitude (rad), a ``SolarActivity``."""
    alt_km = array_in_range("alt_m", alt_m, ALTITUDE_RANGE_KM[0] * 1e3, ALTITUDE_RANGE_KM[1] * 1e3, "m") / 1e3
    lat_deg = np.degrees(array_in_range("lat_rad", lat_rad, -np.pi / 2, np.pi / 2, "rad"))
    lon_deg = np.degrees(finite_array("lon_rad", lon_rad, "rad"))
    return _evaluate(utc(times), alt_km, lat_deg, lon_deg, np.float64(activity.f107),
                     np.float64(activity.f107a), np.float64(activity.ap), None, choice("model", model, MODELS))


def _evaluate(times, alt_km, lat_deg, lon_deg, f107, f107a, ap, history, model) -> AtmosphereState:
    """Broadcast, flatten and call pymsis in fly-through mode; inputs already validated."""
    shape = np.broadcast_shapes(times.shape, alt_km.shape, lat_deg.shape, lon_deg.shape, f107.shape,
                                f107a.shape, ap.shape, () if history is None else history.shape[:-1])
    n = int(np.prod(shape))
    flat = [np.broadcast_to(a, shape).reshape(n) for a in (times, alt_km, lat_deg, lon_deg, f107, f107a, ap)]
    times_f, alt_f, lat_f, lon_f, f107_f, f107a_f, ap_f = flat
    aps = np.empty((n, 7))
    aps[:, 0] = ap_f
    if history is None:
        aps[:, 1:] = ap_f[:, None]
        switches = {}
    else:
        aps[:, 1:] = np.broadcast_to(history, shape + (6,)).reshape(n, 6)
        switches = {"geomagnetic_activity": -1}
    import pymsis  # imported on first use: its Fortran extension is not needed to import the engine

    out = pymsis.calculate(times_f, lon_f, lat_f, alt_f, f107_f, f107a_f, aps, version=MODELS[model],
                           **switches).astype(np.float64)
    return AtmosphereState(
        mass_density=out[:, 0].reshape(shape),
        temperature=out[:, 10].reshape(shape),
        number_density=out[:, 1:10].reshape(shape + (len(SPECIES),)),
    )
