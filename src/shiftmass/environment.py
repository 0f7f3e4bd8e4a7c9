"""Public environment API.

``atmosphere(time_utc, alt_km, glat_deg, glon_deg, f107, f107a, ap)`` → ``AtmosphereState`` (mass density
kg/m³, temperature K, species number densities m⁻³; NRLMSISE-00 by default). Inputs are in the units the
models are published in (km, degrees, sfu) and broadcast against each other.
"""

from shiftmass.models.environment.atmosphere import atmosphere
from shiftmass.models.environment.hwm14 import hwm14

__all__ = [
    "atmosphere",
    "hwm14",
]
