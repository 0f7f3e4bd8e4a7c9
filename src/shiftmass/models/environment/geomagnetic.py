"""Geomagnetic main field: IGRF-14 through ``ppigrf`` (geocentric ``igrf_gc``), one vectorised call per
trajectory.

The Gauss coefficients are evaluated at one date per call (the middle of the trajectory): the secular
variation (< 200 nT per year) changes the field by < 1 nT per day, far below the model's own error.
Results are in tesla, as ECEF or ECI vectors.
"""

from __future__ import annotations

import datetime

import numpy as np

from shiftmass.models.environment.frames import rotate, transpose
from shiftmass.models.environment.time import utc

NT = 1e-9
"""Tesla per nanotesla."""

IGRF_VALIDITY = (np.datetime64("1900-01-01", "ns"), np.datetime64("2030-01-01", "ns"))
"""Dates covered by the IGRF-14 coefficients shipped with ppigrf."""


def igrf_ecef(r_ecef: np.ndarray, date) -> np.ndarray:
    """IGRF magnetic field (T) in ECEF components at ECEF points (m, (n, 3)), coefficients at ``date`` (UTC)."""
    when = utc(date, "date")
    if np.ndim(when) or not IGRF_VALIDITY[0] <= when <= IGRF_VALIDITY[1]:
        raise ValueError(f"date = {date!r}: expected one UTC date in [1900-01-01, 2030-01-01] (IGRF-14)")
    r = np.asarray(r_ecef, dtype=np.float64)
    radius = np.linalg.norm(r, axis=-1)
    colatitude = np.arccos(np.clip(r[..., 2] / radius, -1.0, 1.0))
    longitude = np.arctan2(r[..., 1], r[..., 0])
    moment = datetime.datetime(1970, 1, 1) + datetime.timedelta(microseconds=int(when.astype(np.int64) // 1000))
    import ppigrf  # imports pandas: only when a field is evaluated

    b_r, b_theta, b_phi = (component[0] * NT for component in
                           ppigrf.igrf_gc(radius / 1e3, np.degrees(colatitude), np.degrees(longitude), moment))
    st, ct = np.sin(colatitude), np.cos(colatitude)
    sp, cp = np.sin(longitude), np.cos(longitude)
    r_hat = np.stack([st * cp, st * sp, ct], axis=-1)
    theta_hat = np.stack([ct * cp, ct * sp, -st], axis=-1)
    phi_hat = np.stack([-sp, cp, np.zeros_like(sp)], axis=-1)
    return b_r[..., None] * r_hat + b_theta[..., None] * theta_hat + b_phi[..., None] * phi_hat


def igrf_eci(r_eci: np.ndarray, ecef_from_eci: np.ndarray, date) -> np.ndarray:
    """IGRF magnetic field (T) in ECI components at ECI points (m, (n, 3)); R_ECEF,ECI (n, 3, 3) given."""
    b_ecef = igrf_ecef(rotate(ecef_from_eci, r_eci), date)
    return rotate(transpose(ecef_from_eci), b_ecef)
