"""Vehicle size: the 1-DOF study of Figs. 5–6 repeated for spheres of 5 to 25 cm radius (the paper names the
spacecraft size among the parameters of its Monte Carlo analysis but shows no figure for it).

Each design point is the 1-DOF yaw-PID case of ``analyses/pid_study.py`` (crossover 4 ω_n, phase margin 30°,
truth C_D 2.2 ± 0.22) with m/M = 3 % and the CoM 3 % of R ahead of the CoP, so the geometry scales with R.
Expectation from the static balance of Eq. (37): the mass must hold y ≈ d_p ψ_flow (M + m)/m, so the range in
% of R does not depend on R while the range in mm grows ∝ R; ω_n ∝ 1/R (D ∝ R², d_p ∝ R, I ∝ R⁵).
Full: 5 radii × 3 altitudes × 50 samples × 4 orbits; quick: 2 radii × 1 altitude × 8 samples × 1 orbit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import plural, write_figure
from shiftmass.analyses.pid_study import sweep

RADII_M = (0.05, 0.10, 0.15, 0.20, 0.25)
ALTITUDES_KM = (250.0, 350.0, 450.0)
SAMPLES = 50
MASS_FRACTION = 0.03
D_P_OVER_RADIUS = 0.03


def compute(quick: bool = False) -> xr.Dataset:
    radii = (RADII_M[0], RADII_M[-1]) if quick else RADII_M
    altitudes = (300.0,) if quick else ALTITUDES_KM
    data = sweep("radius", radii, {"mass_fraction": MASS_FRACTION, "d_p_over_radius": D_P_OVER_RADIUS}, quick,
                 altitudes=altitudes, samples=None if quick else SAMPLES)
    data["radius"].attrs.update({"units": "m", "long_name": "sphere radius R"})
    range_mm = data.shifting_range_3sigma * data.radius * 10.0  # % of R × R (m) × 1000 mm/m / 100 %
    data["shifting_range_3sigma_mm"] = range_mm.assign_attrs(units="mm", long_name="mean + 3 std of max |travel|")
    samples, orbits = int(data.attrs["samples"]), float(data.attrs["orbits_per_run"])
    data.attrs.update({
        "title": "Vehicle size: 1-DOF yaw PID for 5-25 cm spheres",
        "caption": (
            f"What was run: the 1-DOF yaw-PID study of Figs. 5–6 (crossover 4 ω_n, phase margin 30°, one mass along "
            f"j) for sphere radii {', '.join(f'{100 * r:g}' for r in radii)} cm at "
            f"{', '.join(f'{a:g}' for a in altitudes)} km, m/M = {100 * MASS_FRACTION:g} %, d_p = "
            f"{100 * D_P_OVER_RADIUS:g} % of R (CoM ahead), {plural(samples, 'sample')} × {plural(orbits, 'orbit')} "
            "per point, truth C_D 2.2 ± 0.22 (normal), NRLMSISE-00 moderate activity, co-rotation + HWM14, 10:30 "
            "LTAN SSO, epoch 2024-06-21.\nA study the paper names but does not plot; expectation (Eq. 37 static "
            "balance): the range in % of R is independent of R when d_p scales with R.")})
    return data


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(12.0, 4.4), layout="constrained")
    panels = figure.subplots(1, 3)
    radius_cm = 100.0 * data.radius.values
    styles = ("-o", "--s", ":^")
    for index, altitude in enumerate(data.altitude.values):
        point = data.sel(altitude=altitude)
        style = styles[index % len(styles)]
        panels[0].plot(radius_cm, point.shifting_range_3sigma, style, label=f"{altitude:g} km")
        panels[1].plot(radius_cm, point.shifting_range_3sigma_mm, style, label=f"{altitude:g} km")
        panels[2].plot(radius_cm, point.attitude_error_3sigma, style, label=f"{altitude:g} km")
    for panel, ylabel, title in ((panels[0], "shifting range, 3σ (% of R)", "(a) relative range"),
                                 (panels[1], "shifting range, 3σ (mm)", "(b) absolute range"),
                                 (panels[2], "attitude error |ψ|, 3σ (deg)", "(c) attitude error")):
        panel.set(xlabel="sphere radius R (cm)", ylabel=ylabel, title=title)
        panel.grid(alpha=0.3)
        panel.legend(title="altitude")
    figure.suptitle(f"Vehicle size, m/M = {100 * MASS_FRACTION:g} %, d_p = {100 * D_P_OVER_RADIUS:g} % R: "
                    f"{plural(int(data.attrs['samples']), 'sample')} × {plural(float(data.attrs['orbits_per_run']), 'orbit')} "
                    "per point")
    figure.savefig(path, dpi=150)


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``size_study.png`` and ``size_study.nc`` into ``out_dir``."""
    return write_figure(out_dir, "size_study", compute(quick), _plot)
