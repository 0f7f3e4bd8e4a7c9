"""Fig. 3: wind pattern and sideslip angle (paper, "Wind Model").

(a) HWM14 horizontal wind (quiet + DWM07 disturbance, 3-hour ap = 15) on a latitude/longitude grid at
450 km on the June solstice 2024-06-21 at 12:00 UT, moderate activity; quiver plot of (zonal, meridional).
(b) Sideslip ψ_flow (flow yaw in the orbit frame, docs/conventions.md) of a spacecraft pointed along its
inertial velocity on the 10:30 LTAN circular SSO of Fig. 2 (same epoch, altitudes and activity), caused by
co-rotation + HWM14 wind, with co-rotation alone for reference. Two nodal periods at 10 s (quick: one
period, 60 s).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import (ACTIVITY, ALTITUDES_KM, EPOCH, LTAN_H, orbit_track_coordinates, plural,
                                       write_figure)
from shiftmass.models.environment.activity import solar_activity
from shiftmass.models.environment.hwm14 import hwm14
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.time import day_of_year
from shiftmass.models.environment.track import evaluate_environment

MAP_ALTITUDE_KM = 450.0
MAP_UT_S = 12 * 3600.0


def compute_wind_map(quick: bool = False) -> xr.Dataset:
    """HWM14 (meridional, zonal) wind (m/s) on a geodetic latitude/longitude grid at 450 km (Fig. 3a)."""
    step = 30.0 if quick else 10.0
    latitudes = np.arange(-80.0, 80.0 + step / 2, step)
    longitudes = np.arange(-180.0, 180.0, step)
    lat, lon = np.meshgrid(latitudes, longitudes, indexing="ij")
    activity = solar_activity(ACTIVITY)
    meridional, zonal = hwm14(day_of_year(EPOCH), MAP_UT_S, MAP_ALTITUDE_KM, lat, lon, activity.ap)
    dims = ("latitude", "longitude")
    return xr.Dataset(
        {
            "meridional_wind": (dims, meridional, {"units": "m s-1", "long_name": "HWM14 meridional wind, +north"}),
            "zonal_wind": (dims, zonal, {"units": "m s-1", "long_name": "HWM14 zonal wind, +east"}),
            "wind_speed": (dims, np.hypot(meridional, zonal), {"units": "m s-1",
                                                               "long_name": "horizontal wind speed"}),
        },
        coords={"latitude": ("latitude", latitudes, {"units": "degrees_north", "long_name": "geodetic latitude"}),
                "longitude": ("longitude", longitudes, {"units": "degrees_east", "long_name": "east longitude"})},
        attrs={"title": "Fig. 3a: HWM14 wind at 450 km, June solstice, moderate activity",
               "date": str(EPOCH)[:10], "ut_s": MAP_UT_S, "altitude_km": MAP_ALTITUDE_KM, "ap3h": activity.ap,
               "model_substitution": "HWM14 (Drob et al. 2015) in place of the paper's HWM93",
               "caption": (
                   f"What was run: HWM14 horizontal wind (quiet-time model + DWM07 disturbance winds, 3-hour "
                   f"ap = {activity.ap:g}) at {MAP_ALTITUDE_KM:.0f} km geodetic height on a {step:g}° latitude/"
                   f"longitude grid, {str(EPOCH)[:10]} (northern summer solstice) {MAP_UT_S / 3600:.0f}:00 UT.\n"
                   "Model substitution: the paper's Fig. 3a uses HWM93; HWM14 is its successor (the NRL release "
                   "shipped with shiftmass, checked against the official check values to 1.5e-3 m/s).\n"
                   "Open choices: the UT of the map (not stated in the paper; 12:00 UT).")},
    )


def compute_sideslip(quick: bool = False) -> xr.Dataset:
    """Sideslip ψ_flow (deg) along the SSO with co-rotation + HWM14 and with co-rotation only (Fig. 3b)."""
    orbits, samples_per_orbit = (1, 90) if quick else (2, 540)
    phase = np.arange(orbits * samples_per_orbit + 1) / samples_per_orbit
    activity = solar_activity(ACTIVITY)
    with_wind, corotation, latitude = [], [], []
    for altitude in ALTITUDES_KM:
        orbit = sun_synchronous_orbit(altitude * 1e3, LTAN_H, EPOCH)
        t = phase * orbit.period
        windy = evaluate_environment(orbit, t, activity, wind="hwm14")
        with_wind.append(np.degrees(windy.psi_flow))
        corotation.append(np.degrees(evaluate_environment(orbit, t, activity, wind="corotation").psi_flow))
        latitude.append(np.degrees(windy.latitude))
    dims = ("altitude", "orbit_phase")
    return xr.Dataset(
        {
            "sideslip_hwm14": (dims, np.array(with_wind), {"units": "degree",
                                                           "long_name": "psi_flow, co-rotation + HWM14 wind"}),
            "sideslip_corotation": (dims, np.array(corotation), {"units": "degree",
                                                                 "long_name": "psi_flow, co-rotation only"}),
            "geodetic_latitude": (dims, np.array(latitude), {"units": "degrees_north",
                                                             "long_name": "WGS-84 geodetic latitude"}),
        },
        coords=orbit_track_coordinates(phase),
        attrs={"title": "Fig. 3b: sideslip angle along a 10:30 LTAN sun-synchronous orbit",
               "epoch": str(EPOCH), "ltan_h": LTAN_H, "activity": ACTIVITY, "ap3h": activity.ap,
               "attitude": "pointed along the inertial velocity (orbit frame)",
               "model_substitution": "HWM14 (Drob et al. 2015) in place of the paper's HWM07",
               "caption": (
                   f"What was run: flow yaw ψ_flow in the orbit frame of a spacecraft pointed along its inertial "
                   f"velocity, circular 10:30 LTAN SSO (secular J2), {plural(orbits, 'nodal period')} sampled "
                   f"{samples_per_orbit} times per orbit, epoch {str(EPOCH)[:16]} UTC at the ascending node, "
                   f"{ACTIVITY} activity; relative flow = inertial velocity − (co-rotating air + HWM14 wind).\n"
                   "Co-rotation alone (dotted black line, drawn once): its curves at the five altitudes differ "
                   f"by at most {np.max(np.ptp(np.array(corotation), axis=0)):.2f}°, so they coincide.\n"
                   "Model substitution: HWM14 in place of the paper's HWM07 (its predecessor, not distributed).")},
    )


def _plot_map(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(9.0, 4.8), layout="constrained")
    axes = figure.subplots()
    lon, lat = np.meshgrid(data.longitude, data.latitude)
    arrows = axes.quiver(lon, lat, data.zonal_wind, data.meridional_wind, data.wind_speed, cmap="viridis",
                         angles="uv", scale_units="inches", scale=300.0, width=0.0025)
    axes.quiverkey(arrows, 0.9, 1.03, 100.0, "100 m/s", labelpos="E")
    figure.colorbar(arrows, ax=axes, label="horizontal wind speed (m/s)")
    axes.set(xlabel="geodetic longitude (deg east)", ylabel="geodetic latitude (deg north)", xlim=(-185, 185),
             ylim=(-90, 90), title=f"(a) HWM14 at {data.attrs['altitude_km']:.0f} km, {data.attrs['date']} "
                                   f"{data.attrs['ut_s'] / 3600:.0f}:00 UT, ap = {data.attrs['ap3h']:.0f}")
    axes.grid(alpha=0.3)
    figure.savefig(path, dpi=150)


def _plot_sideslip(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(8.0, 4.5), layout="constrained")
    axes = figure.subplots()
    for altitude in data.altitude.values:
        axes.plot(data.orbit_phase, data.sideslip_hwm14.sel(altitude=altitude), label=f"{altitude:.0f} km")
    middle = data.altitude.values[len(data.altitude) // 2]
    axes.plot(data.orbit_phase, data.sideslip_corotation.sel(altitude=middle), color="black", linestyle=":",
              linewidth=1.5, label="co-rotation only (all altitudes)")
    axes.set(xlabel="time since ascending node (orbits)", ylabel="sideslip angle ψ_flow (deg)",
             title="(b) 10:30 LTAN SSO, co-rotation + HWM14 wind, moderate activity")
    axes.grid(alpha=0.3)
    axes.legend(ncols=2, fontsize="small")
    figure.savefig(path, dpi=150)


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``fig3a_winds.png/.nc`` and ``fig3b_sideslip.png/.nc`` into ``out_dir``."""
    return (write_figure(out_dir, "fig3a_winds", compute_wind_map(quick), _plot_map)
            + write_figure(out_dir, "fig3b_sideslip", compute_sideslip(quick), _plot_sideslip))
