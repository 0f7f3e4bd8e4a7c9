"""Solar and geomagnetic activity levels for NRLMSISE-00 and HWM14.

Presets follow the low / moderate / high levels of ECSS-E-ST-10-04C as commonly cited: F10.7 (daily,
previous day) = F10.7a (81-day mean) = 65, 140, 250 sfu and daily Ap = 0, 15, 45. The same Ap is used as
HWM14's 3-hour ap (a steady activity level). Indices are always given explicitly: nothing is looked up
or downloaded.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from shiftmass.models.validation import choice, non_negative_array


@dataclass(frozen=True)
class SolarActivity:
    """F10.7 daily (sfu, previous day), F10.7a 81-day centred mean (sfu), daily Ap (2 nT units); all ≥ 0."""

    f107: float
    f107a: float
    ap: float

    def __post_init__(self) -> None:
        for name in ("f107", "f107a", "ap"):
            value = non_negative_array(name, getattr(self, name))
            if value.ndim:
                raise ValueError(f"{name} = {getattr(self, name)!r}: expected one number")
            object.__setattr__(self, name, float(value))


ACTIVITY_PRESETS: dict[str, SolarActivity] = {
    "low": SolarActivity(f107=65.0, f107a=65.0, ap=0.0),
    "moderate": SolarActivity(f107=140.0, f107a=140.0, ap=15.0),
    "high": SolarActivity(f107=250.0, f107a=250.0, ap=45.0),
}


def solar_activity(spec: str | SolarActivity | Mapping[str, float]) -> SolarActivity:
    """A preset name ("low", "moderate", "high"), a ``SolarActivity`` or a mapping with f107, f107a, ap."""
    if isinstance(spec, SolarActivity):
        return spec
    if isinstance(spec, str):
        return ACTIVITY_PRESETS[choice("activity", spec, ACTIVITY_PRESETS)]
    if isinstance(spec, Mapping):
        keys = {"f107", "f107a", "ap"}
        if set(spec) != keys:
            raise ValueError(f"activity = {dict(spec)!r}: expected exactly the keys {sorted(keys)}")
        return SolarActivity(**{k: spec[k] for k in keys})
    raise ValueError(f"activity = {spec!r}: expected a preset name {list(ACTIVITY_PRESETS)}, a SolarActivity "
                     "or a mapping with f107, f107a, ap")
