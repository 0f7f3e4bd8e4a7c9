"""Fig. 4: Sentman sphere drag coefficient versus altitude and solar activity (a) and versus the energy
accommodation coefficient (b).

Conditions (documented in docs/aerodynamics.md): NRLMSISE-00 at the March equinox 2024-03-20 12:00 UTC,
averaged over a global latitude/longitude grid with cos(latitude) weights (all local times, so day and
night sides count); the shaded band of (a) is the range over the grid. Relative speed = circular orbital
speed ``sqrt(GM / (R_E + h))`` (co-rotation and winds change it by < 0.5 %); wall temperature 300 K;
Koppenwallner re-emission (Eq. 28); mass-weighted mixture of the MSIS species. (a) uses sigma_a = 0.9
(middle of the 0.8-1 range of the paper), (b) moderate activity.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass import aero
from shiftmass.environment import atmosphere
from shiftmass.models.environment.activity import ACTIVITY_PRESETS
from shiftmass.models.environment.constants import MU_EARTH, R_EARTH

EPOCH = np.datetime64("2024-03-20T12:00:00", "ns")
WALL_TEMPERATURE_K = 300.0
ACCOMMODATION_A = 0.9
ACTIVITY_B = "moderate"
ALTITUDES_B_KM = (200.0, 300.0, 400.0, 500.0)
NETCDF_ENGINE = "scipy"
"""netCDF-3 writer: the shared environment has h5netcdf but not h5py, without which h5netcdf cannot write."""


def _grid(quick: bool):
    latitudes = np.linspace(-75.0, 75.0, 4 if quick else 16)
    longitudes = np.arange(0.0, 360.0, 90.0 if quick else 15.0)
    lat, lon = np.meshgrid(latitudes, longitudes, indexing="ij")
    weights = np.cos(np.radians(lat))
    return lat, lon, weights / weights.sum()


def _sphere_cd_on_grid(alt_km, activity, accommodation, quick: bool):
    """C_D over the grid (lat, lon) at altitudes ``alt_km`` (km) for each accommodation: (n_alt, n_sigma, lat, lon)."""
    lat, lon, _ = _grid(quick)
    alt = np.asarray(alt_km, dtype=float)[:, None, None]
    state = atmosphere(EPOCH, alt, lat, lon, activity.f107, activity.f107a, activity.ap)
    speed = np.sqrt(MU_EARTH / (R_EARTH + alt * 1e3))
    return np.stack([aero.sphere_cd(speed, state.temperature, state.number_density, sigma, WALL_TEMPERATURE_K)
                     for sigma in accommodation], axis=1)


def compute(quick: bool = False) -> xr.Dataset:
    """The data of Fig. 4 as an xarray Dataset (C_D dimensionless, altitude km, sigma_a dimensionless)."""
    altitudes = np.linspace(200.0, 500.0, 4 if quick else 31)
    accommodations = np.linspace(0.8, 1.0, 3 if quick else 11)
    _, _, weights = _grid(quick)
    mean, low, high = [], [], []
    for activity in ACTIVITY_PRESETS.values():
        cd = _sphere_cd_on_grid(altitudes, activity, [ACCOMMODATION_A], quick)[:, 0]
        mean.append(np.sum(cd * weights, axis=(-2, -1)))
        low.append(cd.min(axis=(-2, -1)))
        high.append(cd.max(axis=(-2, -1)))
    cd_b = _sphere_cd_on_grid(ALTITUDES_B_KM, ACTIVITY_PRESETS[ACTIVITY_B], accommodations, quick)
    dims_a = ("activity", "altitude")
    coefficient = {"units": "1", "long_name": "sphere drag coefficient, A_ref = pi R^2"}
    return xr.Dataset(
        {
            "cd_vs_altitude": (dims_a, np.array(mean), {**coefficient, "description": "grid-mean C_D, (a)"}),
            "cd_vs_altitude_min": (dims_a, np.array(low), {**coefficient, "description": "grid minimum, (a)"}),
            "cd_vs_altitude_max": (dims_a, np.array(high), {**coefficient, "description": "grid maximum, (a)"}),
            "cd_vs_accommodation": (("altitude_b", "accommodation"), np.sum(cd_b * weights, axis=(-2, -1)),
                                    {**coefficient, "description": f"grid-mean C_D, {ACTIVITY_B} activity, (b)"}),
            "f107": ("activity", [a.f107 for a in ACTIVITY_PRESETS.values()], {"units": "sfu"}),
            "ap": ("activity", [a.ap for a in ACTIVITY_PRESETS.values()], {"units": "1"}),
        },
        coords={
            "activity": ("activity", list(ACTIVITY_PRESETS), {"long_name": "solar activity preset"}),
            "altitude": ("altitude", altitudes, {"units": "km", "long_name": "geodetic altitude"}),
            "altitude_b": ("altitude_b", np.array(ALTITUDES_B_KM), {"units": "km", "long_name": "geodetic altitude"}),
            "accommodation": ("accommodation", accommodations,
                              {"units": "1", "long_name": "energy accommodation coefficient sigma_a"}),
        },
        attrs={
            "title": "Fig. 4: Sentman sphere drag coefficient",
            "atmosphere": f"NRLMSISE-00 at {EPOCH} UTC, cos(latitude)-weighted mean over a global lat/lon grid",
            "speed": "circular orbital speed sqrt(GM/(R_E + h))",
            "wall_temperature_K": WALL_TEMPERATURE_K,
            "accommodation_panel_a": ACCOMMODATION_A,
            "reemission_law": "koppenwallner (Eq. 28)",
            "mixture_rule": "mass_weighted",
        },
    )


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(11.0, 4.2), layout="constrained")
    panel_a, panel_b = figure.subplots(1, 2)
    for activity in data.activity.values:
        line, = panel_a.plot(data.altitude, data.cd_vs_altitude.sel(activity=activity), label=f"{activity} activity")
        panel_a.fill_between(data.altitude, data.cd_vs_altitude_min.sel(activity=activity),
                             data.cd_vs_altitude_max.sel(activity=activity), color=line.get_color(), alpha=0.2)
    panel_a.set(xlabel="altitude h (km)", ylabel="sphere drag coefficient C_D (-)",
                title=f"(a) σ_a = {data.attrs['accommodation_panel_a']}, T_w = 300 K (bands: range over the globe)")
    for altitude in data.altitude_b.values:
        panel_b.plot(data.accommodation, data.cd_vs_accommodation.sel(altitude_b=altitude), marker="o",
                     markersize=3, label=f"h = {altitude:.0f} km")
    panel_b.set(xlabel="energy accommodation coefficient σ_a (-)", ylabel="sphere drag coefficient C_D (-)",
                title=f"(b) {ACTIVITY_B} activity, T_w = 300 K")
    for panel in (panel_a, panel_b):
        panel.grid(alpha=0.3)
        panel.legend()
    figure.savefig(path, dpi=150)


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``fig4_sphere_cd.png`` and the plotted data ``fig4_sphere_cd.nc`` into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    data = compute(quick)
    netcdf = out_dir / "fig4_sphere_cd.nc"
    png = out_dir / "fig4_sphere_cd.png"
    data.to_netcdf(netcdf, engine=NETCDF_ENGINE)
    _plot(data, png)
    return [png, netcdf]
