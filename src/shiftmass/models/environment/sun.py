"""The Sun: geocentric position, local solar time and the cylindrical Earth shadow.

Position: geometric geocentric Sun = −(heliocentric Earth) from erfa ``epv00`` (TDB ≈ TT), in GCRS axes
(BCRS/ICRS-aligned); light time and annual aberration (≈ 20″) are neglected. Evaluated on hourly nodes
and interpolated linearly (direction error < 1e-7 rad).

Local solar time. *Mean* local solar time is the one NRLMSISE-00 and HWM14 use, LST = UT + λ/15° (UT1 =
UTC); the LTAN of ``orbit.py`` is a mean local time by default, which a sun-synchronous node keeps
(the mean Sun moves uniformly at 360° per tropical year). *True* (apparent) local solar time is the hour
angle of the real Sun + 12 h; true − mean is the equation of time (−14 min in February … +16 min in
early November).
"""

from __future__ import annotations

import erfa
import numpy as np

from shiftmass.models.environment.constants import ASTRONOMICAL_UNIT, R_EARTH
from shiftmass.models.environment.frames import gcrs_to_cirs, rotate
from shiftmass.models.environment.time import interpolate_slow, julian_date, ut_seconds

SUN_NODE_STEP_S = 3600.0


def _sun_exact(times: np.ndarray) -> np.ndarray:
    heliocentric, _ = erfa.epv00(*julian_date(times, "TT"))
    return -heliocentric["p"] * ASTRONOMICAL_UNIT


def sun_position_eci(times) -> np.ndarray:
    """Geocentric position of the Sun (m) in ECI (GCRS) components, shape (n, 3)."""
    return interpolate_slow(_sun_exact, times, SUN_NODE_STEP_S)


def mean_local_solar_time(times, lon: np.ndarray) -> np.ndarray:
    """Mean local solar time (h, [0, 24)) at east longitude ``lon`` (rad): UT + λ/15°."""
    return np.mod(ut_seconds(times) / 3600.0 + np.asarray(lon) * 12.0 / np.pi, 24.0)


def true_local_solar_time(times, direction_eci: np.ndarray) -> np.ndarray:
    """True local solar time (h, [0, 24)) of the meridian through an ECI direction (n, 3).

    12 h plus the right ascension of the direction minus that of the true Sun, both on the equator of date
    (CIRS).
    """
    c2i = gcrs_to_cirs(times)
    sun = rotate(c2i, sun_position_eci(times))
    point = rotate(c2i, np.asarray(direction_eci, dtype=np.float64))
    hour_angle = np.arctan2(point[..., 1], point[..., 0]) - np.arctan2(sun[..., 1], sun[..., 0])
    return np.mod(12.0 + hour_angle * 12.0 / np.pi, 24.0)


def shadow_margin(r_eci: np.ndarray, sun_eci: np.ndarray, radius: float = R_EARTH) -> np.ndarray:
    """Signed distance (m) from the cylindrical Earth shadow boundary; negative inside the shadow.

    On the anti-Sun side it is (distance from the shadow axis) − ``radius``; on the Sun side |r| − radius,
    which joins continuously at the terminator plane and stays positive there. A smooth, interpolable
    eclipse indicator: eclipse ⇔ margin < 0.
    """
    s_hat = sun_eci / np.linalg.norm(sun_eci, axis=-1, keepdims=True)
    along = np.sum(r_eci * s_hat, axis=-1)
    across = np.linalg.norm(r_eci - along[..., None] * s_hat, axis=-1)
    return np.where(along < 0.0, across, np.linalg.norm(r_eci, axis=-1)) - radius


def in_cylindrical_shadow(r_eci: np.ndarray, sun_eci: np.ndarray, radius: float = R_EARTH) -> np.ndarray:
    """True where a point (m, ECI) is inside the Earth's cylindrical shadow (anti-Sun side)."""
    return shadow_margin(r_eci, sun_eci, radius) < 0.0
