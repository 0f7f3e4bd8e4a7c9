"""Fig. 2: density variation from the orbit mean along a 10:30 LTAN circular sun-synchronous orbit at
250, 300, 350, 400 and 450 km, moderate activity (paper, "Atmospheric Density Model").

Conditions: NRLMSISE-00 (total mass density incl. anomalous O), moderate activity (F10.7 = F10.7a = 140,
Ap = 15), epoch 2024-06-21T00:00 UTC at the ascending node, mean-Sun LTAN 10:30, secular J2 circular
orbit (altitude above the equatorial radius; the geodetic height rises by ≈ 21 km over the poles, which
is part of the variation), three nodal periods sampled every 10 s (quick: one period, 60 s).
Variation = ρ / ρ̄ − 1 with ρ̄ the time mean over the plotted orbits. For comparison the data also hold
the variation at a constant geodetic height (the orbit-mean height, same times and positions): the part of
the plotted variation that comes from the ellipsoid, not from the atmosphere.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import (ACTIVITY, ALTITUDES_KM, EPOCH, LTAN_H, orbit_track_coordinates, plural,
                                       write_figure)
from shiftmass.models.environment.activity import solar_activity
from shiftmass.models.environment.atmosphere import atmosphere_si
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.track import evaluate_environment



def orbit_phase_grid(quick: bool) -> np.ndarray:
    """Sample times in nodal periods (orbits): three orbits at ≈ 10 s, or one orbit at ≈ 60 s when quick."""
    orbits, samples_per_orbit = (1, 90) if quick else (3, 540)
    return np.arange(orbits * samples_per_orbit + 1) / samples_per_orbit


def compute(quick: bool = False) -> xr.Dataset:
    """Density along the orbit at each altitude (kg/m³) and its variation from the orbit mean (%)."""
    phase = orbit_phase_grid(quick)
    activity = solar_activity(ACTIVITY)
    density, height, latitude, level = [], [], [], []
    for altitude in ALTITUDES_KM:
        orbit = sun_synchronous_orbit(altitude * 1e3, LTAN_H, EPOCH)
        samples = evaluate_environment(orbit, phase * orbit.period, activity, wind="corotation")
        density.append(samples.density)
        height.append(samples.altitude / 1e3)
        latitude.append(np.degrees(samples.latitude))
        constant = np.full_like(samples.altitude, samples.altitude.mean())
        level.append(atmosphere_si(samples.times, constant, samples.latitude, samples.longitude, activity).mass_density)
    density, level = np.array(density), np.array(level)
    mean = density.mean(axis=1)
    level_variation = 100.0 * (level / level.mean(axis=1)[:, None] - 1.0)
    variation = 100.0 * (density / mean[:, None] - 1.0)
    dims = ("altitude", "orbit_phase")
    orbits = float(phase[-1])
    caption = (
        f"What was run: NRLMSISE-00 (pymsis) total mass density along a circular 10:30 LTAN (mean Sun) "
        f"sun-synchronous orbit, secular J2 propagation, {plural(orbits, 'nodal period')} sampled every "
        f"{orbits * orbit.period / (len(phase) - 1):.0f} s, epoch {str(EPOCH)[:16]} UTC at the ascending node, "
        f"{ACTIVITY} activity (F10.7 = F10.7a = {activity.f107:g} sfu, Ap = {activity.ap:g}).\n"
        "Altitude = orbit radius minus the equatorial radius (circular orbit): the geodetic height rises by "
        f"≈ {np.ptp(height[0]):.0f} km towards the poles, which is part of the plotted variation. At a constant "
        "geodetic height the peak-to-peak variation would be "
        + ", ".join(f"{np.ptp(v):.0f} %" for v in level_variation) + " instead of "
        + ", ".join(f"{np.ptp(v):.0f} %" for v in variation) + " (250 … 450 km; data: density_variation_constant_height).\n"
        "Open choices: the epoch (the paper gives none; June solstice 2024, also the season of Fig. 3a).")
    return xr.Dataset(
        {
            "density": (dims, density, {"units": "kg m-3", "long_name": "NRLMSISE-00 total mass density"}),
            "density_variation": (dims, variation,
                                  {"units": "percent", "long_name": "variation from the orbit-mean density"}),
            "density_variation_constant_height": (dims, level_variation, {
                "units": "percent", "long_name": "variation from the mean at a constant geodetic height (the "
                                                 "orbit-mean height), same times and positions"}),
            "mean_density": ("altitude", mean, {"units": "kg m-3", "long_name": "orbit-mean density"}),
            "geodetic_height": (dims, np.array(height), {"units": "km", "long_name": "WGS-84 geodetic height"}),
            "geodetic_latitude": (dims, np.array(latitude), {"units": "degrees_north",
                                                             "long_name": "WGS-84 geodetic latitude"}),
        },
        coords=orbit_track_coordinates(phase),
        attrs={"title": "Fig. 2: density variation along a 10:30 LTAN sun-synchronous orbit",
               "epoch": str(EPOCH), "ltan_h": LTAN_H, "ltan_reference": "mean Sun", "activity": ACTIVITY,
               "f107": activity.f107, "f107a": activity.f107a, "ap": activity.ap,
               "atmosphere": "NRLMSISE-00 (pymsis version 0)", "caption": caption},
    )


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(8.0, 4.5), layout="constrained")
    axes = figure.subplots()
    for altitude in data.altitude.values:
        axes.plot(data.orbit_phase, data.density_variation.sel(altitude=altitude), label=f"{altitude:.0f} km")
    axes.axhline(0.0, color="0.5", linewidth=0.8)
    axes.set(xlabel="time since ascending node (orbits)", ylabel="density variation from orbit mean (%)",
             title=f"10:30 LTAN SSO, {data.attrs['activity']} activity, NRLMSISE-00, epoch {data.attrs['epoch'][:10]}")
    axes.grid(alpha=0.3)
    axes.legend(title="altitude")
    figure.savefig(path, dpi=150)


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``fig2_density.png`` and the plotted data ``fig2_density.nc`` into ``out_dir``."""
    return write_figure(out_dir, "fig2_density", compute(quick), _plot)
