"""Fig. 4: Sentman sphere drag coefficient versus altitude and solar activity (a) and versus the energy
accommodation coefficient (b).

Conditions (documented in docs/aerodynamics.md): orbit averages along the 10:30 LTAN circular
sun-synchronous orbit of Figs. 2-3 (epoch 2024-06-21T00:00 UTC at the ascending node, one nodal period
sampled every 10 s; quick: 60 s), NRLMSISE-00 temperature and composition at each sample, relative speed
|v_rel| including the co-rotating atmosphere, wall temperature 300 K, Koppenwallner re-emission (Eq. 28),
mass-weighted mixture of the MSIS species. The curves are time means over the orbit, the bands of (a) the
range along it. (a) uses sigma_a = 0.9 (middle of the paper's 0.8-1 range), (b) moderate activity.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass import aero
from shiftmass.analyses.common import EPOCH, LTAN_H, write_figure
from shiftmass.models.environment.activity import ACTIVITY_PRESETS
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.models.environment.track import evaluate_environment

WALL_TEMPERATURE_K = 300.0
ACCOMMODATION_A = 0.9
ACTIVITY_B = "moderate"
ALTITUDES_B_KM = (200.0, 300.0, 400.0, 500.0)


def _sphere_cd_along_orbit(alt_km: float, activity, accommodations, quick: bool) -> np.ndarray:
    """C_D at the samples of one nodal period of the SSO at ``alt_km`` (km): (n_sigma, n_samples)."""
    orbit = sun_synchronous_orbit(alt_km * 1e3, LTAN_H, EPOCH)
    t_s = np.arange(0.0, orbit.period, 60.0 if quick else 10.0)
    samples = evaluate_environment(orbit, t_s, activity, wind="corotation")
    return np.array([aero.sphere_cd(samples.speed, samples.temperature, samples.number_density, sigma,
                                    WALL_TEMPERATURE_K) for sigma in accommodations])


def compute(quick: bool = False) -> xr.Dataset:
    """The data of Fig. 4 as an xarray Dataset (C_D dimensionless, altitude km, sigma_a dimensionless)."""
    altitudes = np.linspace(200.0, 500.0, 4 if quick else 31)
    accommodations = np.linspace(0.8, 1.0, 3 if quick else 11)
    along = [[_sphere_cd_along_orbit(h, activity, [ACCOMMODATION_A], quick)[0] for h in altitudes]
             for activity in ACTIVITY_PRESETS.values()]
    mean, low, high = (np.array([[reduce(cd) for cd in row] for row in along]) for reduce in (np.mean, np.min, np.max))
    cd_b = np.array([_sphere_cd_along_orbit(h, ACTIVITY_PRESETS[ACTIVITY_B], accommodations, quick).mean(axis=-1)
                     for h in ALTITUDES_B_KM])
    dims_a = ("activity", "altitude")
    coefficient = {"units": "1", "long_name": "sphere drag coefficient, A_ref = pi R^2"}
    return xr.Dataset(
        {
            "cd_vs_altitude": (dims_a, mean, {**coefficient, "description": "orbit-mean C_D, (a)"}),
            "cd_vs_altitude_min": (dims_a, low, {**coefficient, "description": "orbit minimum, (a)"}),
            "cd_vs_altitude_max": (dims_a, high, {**coefficient, "description": "orbit maximum, (a)"}),
            "cd_vs_accommodation": (("altitude_b", "accommodation"), cd_b,
                                    {**coefficient, "description": f"orbit-mean C_D, {ACTIVITY_B} activity, (b)"}),
            "f107": ("activity", [a.f107 for a in ACTIVITY_PRESETS.values()], {"units": "sfu"}),
            "ap": ("activity", [a.ap for a in ACTIVITY_PRESETS.values()], {"units": "1"}),
        },
        coords={
            "activity": ("activity", list(ACTIVITY_PRESETS), {"long_name": "solar activity preset"}),
            "altitude": ("altitude", altitudes, {"units": "km", "long_name": "circular-orbit altitude a - R_E"}),
            "altitude_b": ("altitude_b", np.array(ALTITUDES_B_KM),
                           {"units": "km", "long_name": "circular-orbit altitude a - R_E"}),
            "accommodation": ("accommodation", accommodations,
                              {"units": "1", "long_name": "energy accommodation coefficient sigma_a"}),
        },
        attrs={
            "title": "Fig. 4: Sentman sphere drag coefficient",
            "orbit": f"circular sun-synchronous, LTAN {LTAN_H} h, epoch {EPOCH} UTC at the ascending node",
            "averaging": "time mean over one nodal period (10 s samples; quick: 60 s)",
            "atmosphere": "NRLMSISE-00",
            "speed": "|v_rel| relative to the co-rotating atmosphere",
            "wall_temperature_K": WALL_TEMPERATURE_K,
            "accommodation_panel_a": ACCOMMODATION_A,
            "reemission_law": "koppenwallner (Eq. 28)",
            "mixture_rule": "mass_weighted",
            "caption": (
                "What was run: Sentman (1961) drag coefficient of a sphere (A_ref = πR², Eqs. 23–28, Koppenwallner "
                "re-emission, mass-weighted mixture of the NRLMSISE-00 species at each point) along one nodal period "
                f"of the 10:30 LTAN SSO (epoch {str(EPOCH)[:16]} UTC), speed relative to the co-rotating "
                f"atmosphere, wall temperature {WALL_TEMPERATURE_K:g} K; curves = orbit means, bands (a) = range "
                "along the orbit.\n"
                f"(a) σ_a = {ACCOMMODATION_A} for the three activity presets "
                + ", ".join(f"{name} (F10.7 = {a.f107:g}, Ap = {a.ap:g})" for name, a in ACTIVITY_PRESETS.items())
                + f"; (b) {ACTIVITY_B} activity, σ_a from 0.8 to 1.\n"
                "Open choices: σ_a = 0.9 in (a) (the paper's range is 0.8–1), wall temperature 300 K, the "
                "re-emission law and mixture rule (docs/aerodynamics.md)."),
        },
    )


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(11.0, 4.2), layout="constrained")
    panel_a, panel_b = figure.subplots(1, 2)
    for activity in data.activity.values:
        line, = panel_a.plot(data.altitude, data.cd_vs_altitude.sel(activity=activity), label=f"{activity} activity")
        panel_a.fill_between(data.altitude, data.cd_vs_altitude_min.sel(activity=activity),
                             data.cd_vs_altitude_max.sel(activity=activity), color=line.get_color(), alpha=0.2)
    panel_a.set(xlabel="orbit altitude h = a − R_E (km)", ylabel="sphere drag coefficient C_D (-)",
                title=f"(a) σ_a = {data.attrs['accommodation_panel_a']}, T_w = 300 K (bands: range along the orbit)")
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
    return write_figure(out_dir, "fig4_sphere_cd", compute(quick), _plot)
