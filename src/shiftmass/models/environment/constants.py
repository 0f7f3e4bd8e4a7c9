"""Earth and Sun constants used by the environment models (SI).

Gravity: EGM2008 values (GM and the unnormalised J2 = -sqrt(5) C20 referred to the WGS-84 equatorial
radius). Shape and rotation: WGS-84. Solar: IAU 2015 nominal total solar irradiance at 1 AU.
"""

from __future__ import annotations

import math

MU_EARTH = 3.986004418e14
"""Earth's gravitational parameter GM (m³/s²), EGM2008/WGS-84."""

J2_EARTH = 1.08262668e-3
"""Unnormalised second zonal harmonic J2 (dimensionless), EGM2008, reference radius R_EARTH."""

R_EARTH = 6378137.0
"""WGS-84 equatorial radius a (m); also the J2 reference radius and the cylindrical-shadow radius."""

WGS84_FLATTENING = 1.0 / 298.257223563
"""WGS-84 flattening f (dimensionless)."""

OMEGA_EARTH = 7.292115e-5
"""Earth rotation rate ω_E (rad/s), WGS-84; equals the rate of the IAU 2000 Earth rotation angle to 1e-8."""

TROPICAL_YEAR_S = 365.2422 * 86400.0
"""Length of the tropical year (s) used for the sun-synchronous nodal rate."""

SUN_SYNCHRONOUS_NODAL_RATE = 2.0 * math.pi / TROPICAL_YEAR_S
"""Required secular drift of the ascending node of a sun-synchronous orbit, dΩ/dt (rad/s)."""

ASTRONOMICAL_UNIT = 149597870700.0
"""Astronomical unit (m), IAU 2012."""

SOLAR_IRRADIANCE_1AU = 1361.0
"""Total solar irradiance at 1 AU (W/m²), IAU 2015 nominal value."""

SPEED_OF_LIGHT = 299792458.0
"""Speed of light in vacuum (m/s)."""
