"""Fig. 7: stabilisation time of the 25 cm sphere under quaternion feedback with two shifting masses — mean
and 3σ maximum (mean + 3 std) of a 25-sample Monte Carlo per altitude (paper, "Three rotational
degrees-of-freedom case").

Conditions (paper): sphere R = 0.25 m (ρ_S = 500 kg/m³, κ = 0.1), CoM leading the CoP by 3 % of R, two 3 %
masses along pitch and yaw (travel ±R/2), ideal roll actuator, gains of Eq. (44) with ω_cl = 2 ω_n and
ξ = 0.7; random initial attitude (uniform on SO(3)) and an initial rate of uniform magnitude in
[0, 0.5] deg/s about a random axis; truth C_D normal 2.2 ± 0.22 (Table 1). Not stated in the paper and
chosen here: altitudes 250–450 km, 10:30 LTAN SSO, moderate activity, co-rotation + HWM14 winds,
dt = 1 s with controller and driver at 1 Hz, 30 orbits per run (the authority of the masses falls with the
density, ~5× from 300 to 400 km); "stabilised" = the largest Euler angle
relative to the orbit frame stays below 5° from then on (runs that never settle within the run are counted
and left out of the statistics). 95 % confidence intervals by seeded bootstrap.
Quick: 300 and 350 km, 4 samples, 10 orbits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import ALTITUDES_KM, EPOCH, LTAN_H, finite_statistics, write_figure
from shiftmass.simulation.engine import prepare, simulate_sample
from shiftmass.simulation.scenario import parse_scenario
from shiftmass.simulation.statistics import stabilisation_time

THRESHOLD_DEG = 5.0
SAMPLES = 25


def scenario_document(altitude_km: float, samples: int, orbits: float) -> dict:
    """The paper's 3-DOF detumbling case at one altitude."""
    masses = [{"name": name, "mass_fraction": 0.03, "axis": axis, "travel_over_radius": [-0.5, 0.5]}
              for name, axis in (("pitch", [0.0, 1.0, 0.0]), ("yaw", [0.0, 0.0, 1.0]))]
    return {
        "scenario": {"name": f"fig7_{altitude_km:g}km", "description": "paper Fig. 7 design point"},
        "host": {"kind": "sphere", "radius_m": 0.25, "density_kg_m3": 500.0, "kappa": 0.1, "d_p_over_radius": 0.03},
        "masses": masses,
        "orbit": {"altitude_km": altitude_km, "ltan_h": LTAN_H, "epoch": str(EPOCH)[:19], "duration_orbits": orbits},
        "environment": {"activity": "moderate", "wind": "hwm14"},
        "aerodynamics": {"model": "fixed_cd", "cd": 2.2},
        "controller": {"kind": "quaternion_feedback", "rate_hz": 1.0, "bandwidth_factor": 2.0, "damping": 0.7},
        "driver": {"rate_hz": 1.0},
        "integrator": {"dt_s": 1.0},
        "outputs": {"interval_s": 60.0},
        "campaign": {"samples": samples, "seed": 7},
        "dispersions": {"cd": {"distribution": "normal", "mean": 2.2, "std": 0.22},
                        "initial_attitude": "uniform_so3",
                        "initial_rate_deg_s": {"distribution": "uniform", "low": 0.0, "high": 0.5}},
    }


def compute(quick: bool = False) -> xr.Dataset:
    """Stabilisation time of every sample at every altitude, and its Monte Carlo statistics."""
    altitudes = (300.0, 350.0) if quick else ALTITUDES_KM
    samples, orbits = (4, 10.0) if quick else (SAMPLES, 30.0)
    times, failed = [], []
    for altitude in altitudes:
        scenario = parse_scenario(scenario_document(altitude, samples, orbits), source="fig7_stabilisation")
        context = prepare(scenario)
        runs = [simulate_sample(scenario, i, context) for i in range(samples)]
        failed.append(sum(run.attrs["status"] != 0 for run in runs))
        euler = xr.concat([run.euler for run in runs], dim="sample")
        times.append(stabilisation_time(euler, np.radians(THRESHOLD_DEG)).values)  # NaN: never settled or failed
    times = np.array(times)
    rows = [finite_statistics(row) for row in times]
    mean = np.array([row["mean"] for row in rows])
    three_sigma = np.array([row["three_sigma"] for row in rows])
    settled = np.array([row["n"] for row in rows])
    ci = np.array([[row["mean_ci_low"], row["mean_ci_high"], row["three_sigma_ci_low"], row["three_sigma_ci_high"]]
                   for row in rows])
    seconds = {"units": "s"}
    return xr.Dataset(
        {
            "stabilisation_time": (("altitude", "sample"), times,
                                   {**seconds, "long_name": f"time after which max |Euler| stays below {THRESHOLD_DEG:g} deg"}),
            "mean": ("altitude", mean, {**seconds, "long_name": "mean stabilisation time"}),
            "three_sigma": ("altitude", three_sigma, {**seconds, "long_name": "mean + 3 std of the stabilisation time"}),
            "mean_ci": (("altitude", "bound"), ci[:, :2], {**seconds, "long_name": "95 % bootstrap CI of the mean"}),
            "three_sigma_ci": (("altitude", "bound"), ci[:, 2:], {**seconds, "long_name": "95 % bootstrap CI of 3σ"}),
            "settled": ("altitude", settled, {"units": "1", "long_name": "samples that settled within the run"}),
            "failed": ("altitude", np.array(failed), {"units": "1", "long_name": "samples flagged by the engine"}),
        },
        coords={"altitude": ("altitude", np.array(altitudes), {"units": "km"}), "sample": np.arange(samples),
                "bound": ["low", "high"]},
        attrs={"title": "Fig. 7: stabilisation time, quaternion feedback with two shifting masses",
               "threshold_deg": THRESHOLD_DEG, "orbits_per_run": orbits, "samples": samples},
    )


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(8.0, 4.8), layout="constrained")
    axes = figure.subplots()
    altitude = data.altitude.values
    for name, label, marker in (("mean", "mean", "o"), ("three_sigma", "3σ maximum (mean + 3 std)", "s")):
        value = data[name].values / 3600.0
        bounds = data[f"{name}_ci"].values / 3600.0
        axes.errorbar(altitude, value, yerr=[value - bounds[:, 0], bounds[:, 1] - value], marker=marker,
                      capsize=4, label=label)
    samples = int(data.attrs["samples"])
    for x, y, settled in zip(altitude, data["three_sigma"].values / 3600.0, data["settled"].values):
        if np.isfinite(y):
            axes.annotate(f"{int(settled)}/{samples} settled", (x, y), textcoords="offset points", xytext=(0, 8),
                          ha="center", fontsize=8)
    axes.set(xlabel="altitude (km)", ylabel="stabilisation time (h)",
             title=f"25 cm sphere, 2 × 3 % masses, quaternion feedback (ω_cl = 2 ω_n)\n{samples} samples per "
                   f"altitude, {data.attrs['orbits_per_run']:g}-orbit runs, error bars: 95 % bootstrap CI")
    axes.grid(alpha=0.3)
    axes.legend()
    figure.savefig(path, dpi=150)


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``fig7_stabilisation.png`` and the plotted data ``fig7_stabilisation.nc`` into ``out_dir``."""
    return write_figure(out_dir, "fig7_stabilisation", compute(quick), _plot)
