"""Fig. 7: stabilisation time of the 25 cm sphere under quaternion feedback with two shifting masses, from a
25-sample Monte Carlo per altitude (paper, "Three rotational degrees-of-freedom case") — as a right-censored
time to event: runs that have not settled by the end of the run are censored there, never dropped.

Conditions (paper): sphere R = 0.25 m (ρ_S = 500 kg/m³, κ = 0.1), CoM leading the CoP by 3 % of R, two 3 %
masses along pitch and yaw (travel ±R/2), ideal roll actuator, gains of Eq. (44) with ω_cl = 2 ω_n and
ξ = 0.7; random initial attitude (uniform on SO(3)) and an initial rate of uniform magnitude in
[0, 0.5] deg/s about a random axis; truth C_D normal 2.2 ± 0.22 (Table 1). Not stated in the paper and
chosen here: altitudes 250–450 km, 10:30 LTAN SSO, moderate activity, co-rotation + HWM14 winds,
dt = 1 s with controller and driver at 1 Hz, 30-orbit runs (the authority of the masses falls with the
density, ~5× from 300 to 400 km); "stabilised" = the largest Euler angle relative to the orbit frame stays
below 5° from then on.

Statistics (``simulation.statistics.time_to_event_summary``): per altitude the fraction settled by the end
(exact binomial 95 % interval) and the Kaplan–Meier estimate of P(settled by t) (``scipy.stats.ecdf``) with
its median and 90 % quantile and 95 % intervals; a quantile not reached within the run is "> T". Failed
samples never settle (censored at the run length) and are counted. Where fewer than 90 % settle, the
unsettled samples of that altitude are run again twice as long, up to :data:`MAX_ORBITS` (each sample censored
at the end of its own last run); what is still unsettled then is shown as "> T". No mean or mean + 3σ of the settled runs is computed (it would describe only the runs that were
fast enough to finish).
Quick: 300 and 450 km, 4 samples, 10-orbit runs, not lengthened.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import ALTITUDES_KM, EPOCH, LTAN_H, map_altitudes, plural, write_figure
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.engine import build_sample, prepare
from shiftmass.simulation.scenario import parse_scenario
from shiftmass.simulation.statistics import CONFIDENCE, stabilisation_time, time_to_event_summary

THRESHOLD_DEG = 5.0
SAMPLES = 25
ORBITS = 30.0
MAX_ORBITS = 60.0  # longest run when lengthening (one doubling of ORBITS, unsettled samples only)
SETTLED_TARGET = 0.9  # lengthen an altitude's runs while fewer than this fraction settle
CURVE_POINTS = 400


def scenario_document(altitude_km: float, samples: int, orbits: float, profile: str = "paper") -> dict:
    """The paper's 3-DOF detumbling case at one altitude, starting from the uncertainty ``profile``
    (docs/uncertainty.md; the keys below win over the profile's)."""
    masses = [{"name": name, "mass_fraction": 0.03, "axis": axis, "travel_over_radius": [-0.5, 0.5]}
              for name, axis in (("pitch", [0.0, 1.0, 0.0]), ("yaw", [0.0, 0.0, 1.0]))]
    return {
        "scenario": {"name": f"fig7_{altitude_km:g}km", "description": "paper Fig. 7 design point", "profile": profile},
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


def run_altitude(altitude_km: float, samples: int, orbits: float, indices=None, profile: str = "paper",
                 earlier: dict | None = None) -> tuple[np.ndarray, np.ndarray, float, dict]:
    """Stabilisation time of samples ``indices`` (default all; NaN: not settled by the end, or failed), their
    failed flags, the run length (s, the last output time: where unsettled samples are censored) and the runs
    ({index: closed_loop.RunResult}). ``earlier``: shorter runs of these samples to go on from (the steps they
    ran are not run again)."""
    scenario = parse_scenario(scenario_document(altitude_km, samples, orbits, profile), source="fig7_stabilisation")
    context = prepare(scenario)
    indices = range(samples) if indices is None else indices
    runs, data = {}, []
    for i in indices:
        sample = build_sample(scenario, int(i), context)
        runs[int(i)] = sample.simulate(resume=None if earlier is None else earlier[int(i)])
        data.append(result_dataset(sample.plant, runs[int(i)]))
    failed = np.array([run.status != 0 for run in runs.values()], dtype=bool)
    euler = xr.concat([run.euler for run in data], dim="sample")
    times = stabilisation_time(euler, np.radians(THRESHOLD_DEG)).values
    return np.where(failed, np.nan, times), failed, float(euler["time"].values[-1]), runs


def settle_altitude(altitude_km: float, samples: int, orbits: float, longest: float, profile: str = "paper"):
    """Run every sample for ``orbits``; while fewer than :data:`SETTLED_TARGET` have settled and a doubled run
    fits within ``longest`` orbits, run the samples that have not settled (and did not fail) on, twice as
    long: each goes on from the end of its shorter run (``closed_loop.simulate(resume=…)``), on an
    environment track evaluated for the longer run (the two tracks agree to their interpolation tolerance), so
    the orbits already flown are not flown again. A sample's draws do not depend on the run length; each
    sample is censored at the end of its own last run (Kaplan–Meier takes per-sample censoring). Returns
    (times, failed, censoring times, longest run in orbits, summary)."""
    times, failed, run_length, runs = run_altitude(altitude_km, samples, orbits, profile=profile)
    censoring = np.full(samples, run_length)
    length = orbits
    summary = time_to_event_summary(times, censoring, failed)
    while summary.fraction_settled < SETTLED_TARGET and 2.0 * length <= longest:
        length *= 2.0
        pending = np.flatnonzero(~np.isfinite(times) & ~failed)
        times[pending], failed[pending], censoring[pending], longer = run_altitude(
            altitude_km, samples, length, pending, profile=profile, earlier={int(i): runs[int(i)] for i in pending})
        runs.update(longer)
        summary = time_to_event_summary(times, censoring, failed)
    return times, failed, censoring, length, summary


def compute(quick: bool = False, profile: str = "realistic") -> xr.Dataset:
    """Stabilisation time of every sample at every altitude and its censored-data statistics, with the
    uncertainty ``profile`` ("paper": Table 1 as written; "realistic": docs/uncertainty.md)."""
    altitudes = (300.0, 450.0) if quick else ALTITUDES_KM
    samples, orbits, longest = (4, 10.0, 10.0) if quick else (SAMPLES, ORBITS, MAX_ORBITS)
    # the highest altitudes first: they settle slowest and are run longest, so on a pool they start first
    results = map_altitudes(partial(settle_altitude, samples=samples, orbits=orbits, longest=longest, profile=profile),
                            altitudes[::-1])[::-1]
    curve_time = np.linspace(0.0, max(float(result[2].max()) for result in results), CURVE_POINTS)
    quantile_names = ("km_median", "km_q90")
    seconds = {"units": "s"}
    interval = f"{100 * CONFIDENCE:g} % interval"
    data = {
        "stabilisation_time": (("altitude", "sample"), np.array([r[0] for r in results]),
                               {**seconds, "long_name": f"time after which max |Euler| stays below {THRESHOLD_DEG:g} "
                                                        "deg; NaN: not settled within the run (censored) or failed"}),
        "failed_sample": (("altitude", "sample"), np.array([r[1] for r in results]),
                          {"long_name": "sample flagged by the engine (never settles; censored at the run length)"}),
        "censoring_time": (("altitude", "sample"), np.array([r[2] for r in results]),
                           {**seconds, "long_name": "end of the sample's (last) run, where it is censored if unsettled"}),
        "run_length": ("altitude", np.array([r[2].max() for r in results]),
                       {**seconds, "long_name": "longest run (T): quantiles not reached by it are > T"}),
        "orbits_per_run": ("altitude", np.array([r[3] for r in results]),
                           {"units": "orbits", "long_name": "length of the longest run"}),
        "n_total": ("altitude", np.array([r[4].n_total for r in results]), {"units": "1"}),
        "n_failed": ("altitude", np.array([r[4].n_failed for r in results]), {"units": "1"}),
        "n_censored": ("altitude", np.array([r[4].n_censored for r in results]),
                       {"units": "1", "long_name": "samples not settled by the end of the run (not failed)"}),
        "fraction_settled": ("altitude", np.array([r[4].fraction_settled for r in results]),
                             {"units": "1", "long_name": "fraction of all samples settled by the end of the run"}),
        "fraction_settled_ci": (("altitude", "bound"), np.array([r[4].fraction_settled_ci for r in results]),
                                {"units": "1", "long_name": f"exact binomial {interval}"}),
    }
    for name, label in zip(quantile_names, ("median", "90 % quantile")):
        table = np.array([r[4].quantiles[name] for r in results])
        data[name] = ("altitude", table[:, 0], {**seconds, "long_name": f"Kaplan-Meier {label} of the "
                                                "stabilisation time; +inf: not reached within the run (> T)"})
        data[f"{name}_ci"] = (("altitude", "bound"), table[:, 1:],
                              {**seconds, "long_name": f"{interval} (log-log band of the Kaplan-Meier estimate)"})
    for name, field in (("km_cdf", "curve_cdf"), ("km_cdf_low", "curve_low"), ("km_cdf_high", "curve_high")):
        data[name] = (("altitude", "km_time"), np.array([_step(r[4].curve_time, getattr(r[4], field), curve_time,
                                                              float(r[2].max()))
                                                        for r in results]),
                      {"units": "1", "long_name": "Kaplan-Meier P(settled by t)" + ("" if name == "km_cdf" else
                                                                                   f", {interval} bound")})
    return xr.Dataset(
        data,
        coords={"altitude": ("altitude", np.array(altitudes), {"units": "km"}), "sample": np.arange(samples),
                "bound": ["low", "high"], "km_time": ("km_time", curve_time, seconds)},
        attrs={"title": "Fig. 7: stabilisation time, quaternion feedback with two shifting masses",
               "threshold_deg": THRESHOLD_DEG, "samples": samples, "confidence": CONFIDENCE, "profile": profile,
               "orbits_per_run": orbits,  # of the first runs; the variable orbits_per_run has each altitude's
               "settled_target": SETTLED_TARGET, "max_orbits": longest,
               "statistics": "right-censored at the run length; Kaplan-Meier (scipy.stats.ecdf); failed samples "
                             "counted and censored; no settled-only mean",
               "caption": (
                   "What was run: the 25 cm sphere (ρ_S = 500 kg/m³, κ = 0.1, CoM 3 % of R ahead of the CoP) with two "
                   "3 % masses along pitch and yaw (travel ±R/2) and an ideal roll actuator, quaternion feedback with "
                   "Eq. (44) gains (ω_cl = 2 ω_n, ξ = 0.7); " + ", ".join(f"{a:g}" for a in altitudes) + " km, "
                   f"{plural(samples, 'sample')} per altitude from a random attitude (uniform on SO(3)) and a rate "
                   "uniform in [0, 0.5]°/s about a random axis; truth C_D normal 2.2 ± 0.22; NRLMSISE-00 moderate, "
                   "co-rotation + HWM14, 10:30 LTAN SSO, epoch 2024-06-21; dt = 1 s, control at 1 Hz. Uncertainty "
                   f"profile \"{profile}\" (docs/uncertainty.md: \"paper\" = Table 1 as written, \"realistic\" "
                   "adds environment, mass-property, disturbance and sensor uncertainty).\n"
                   f"Settling threshold: max |Euler| stays below {THRESHOLD_DEG:g}° from then on. Longest runs "
                   + ", ".join(f"{r[3]:g}" for r in results) + " orbits (the unsettled runs repeated ×2 longer where "
                   f"< {100 * SETTLED_TARGET:g} % settle, up to {longest:g}); runs not settled by the end are "
                   "right-censored at it (Kaplan–Meier, scipy.stats.ecdf, 95 % log-log band; settled fraction with an "
                   "exact binomial interval; '> T' where a quantile is not reached), failed runs never settle; no "
                   "mean or 3σ of the settled runs is formed.\nOpen choices: the altitudes, run length, threshold, "
                   "orbit and epoch.")},
    )


def _step(knots: np.ndarray, values: np.ndarray, grid: np.ndarray, run_length: float) -> np.ndarray:
    """Right-continuous step function (``values`` from each knot on) on ``grid``; NaN after ``run_length``."""
    index = np.searchsorted(knots, grid, side="right") - 1
    curve = np.where(index >= 0, values[np.clip(index, 0, None)], 0.0)
    return np.where(grid <= run_length * (1 + 1e-12), curve, np.nan)





def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(13.0, 4.8), layout="constrained")
    curves, times, fractions = figure.subplots(1, 3)
    hours = data.km_time.values / 3600.0
    for altitude in data.altitude.values:
        point = data.sel(altitude=altitude)
        line, = curves.step(hours, point.km_cdf.values, where="post", label=f"{altitude:g} km")
        curves.fill_between(hours, point.km_cdf_low.values, point.km_cdf_high.values, step="post",
                            color=line.get_color(), alpha=0.15)
    curves.axhline(0.5, color="0.5", lw=0.8, ls=":")
    curves.axhline(0.9, color="0.5", lw=0.8, ls=":")
    curves.set(xlabel="time since the start (h)", ylabel="P(settled by t)", ylim=(0.0, 1.02),
               title="(a) Kaplan–Meier estimate, 95 % band")
    curves.legend(fontsize=8)
    altitude = data.altitude.values
    run_hours = data.run_length.values / 3600.0
    for name, label, marker, offset in (("km_median", "median", "o", -2.0), ("km_q90", "90 % quantile", "s", 2.0)):
        value = data[name].values / 3600.0
        bounds = data[f"{name}_ci"].values / 3600.0
        x = altitude + offset
        reached = np.isfinite(value)
        high = np.where(np.isfinite(bounds[:, 1]), bounds[:, 1], run_hours)
        low = np.where(np.isfinite(bounds[:, 0]), bounds[:, 0], run_hours)
        shown = np.where(reached, value, run_hours)
        container = times.errorbar(x[reached], shown[reached], yerr=[shown[reached] - low[reached],
                                                                     high[reached] - shown[reached]],
                                   marker=marker, ls="none", capsize=3, label=label)
        color = container[0].get_color()
        for xi, yi, lo in zip(x[~reached], shown[~reached], low[~reached]):  # "> T": arrow up from the run end
            times.annotate("", (xi, yi * 1.2), (xi, yi), arrowprops={"arrowstyle": "->", "color": color})
            times.plot([xi, xi], [lo, yi], color=color, lw=1.0)  # the interval's finite lower end up to T
            times.plot([xi], [yi], marker=marker, color=color, mfc="none")
            times.annotate(f"> {yi:.3g} h", (xi, yi * 1.2), textcoords="offset points", xytext=(3 * offset, 3),
                           ha="right" if offset < 0 else "left", fontsize=7, color=color)
    times.plot(altitude, run_hours, color="0.6", lw=0.8, ls="--", label="run length T")
    times.set_ylim(0.0, 1.4 * float(run_hours.max()))
    times.set(xlabel="altitude (km)", ylabel="stabilisation time (h)",
              title="(b) Kaplan–Meier median and 90 % quantile, 95 % CI")
    times.legend(fontsize=8)
    value = data.fraction_settled.values
    bounds = data.fraction_settled_ci.values
    fractions.errorbar(altitude, value, yerr=[value - bounds[:, 0], bounds[:, 1] - value], marker="o", capsize=4,
                       ls="none")
    for x, y, n, total, failed, orbits in zip(altitude, value, data.n_censored.values, data.n_total.values,
                                              data.n_failed.values, data.orbits_per_run.values):
        fractions.annotate(f"{total - n - failed}/{total} in {orbits:g} orbits" + (f", {failed} failed" if failed else ""),
                           (x, y), textcoords="offset points", xytext=(0, 8), ha="center", fontsize=7)
    fractions.axhline(data.attrs["settled_target"], color="0.5", lw=0.8, ls=":")
    fractions.set(xlabel="altitude (km)", ylabel="fraction settled by the end of the run", ylim=(-0.02, 1.1),
                  title="(c) settled fraction, exact 95 % CI")
    for panel in (curves, times, fractions):
        panel.grid(alpha=0.3)
    figure.suptitle(f"25 cm sphere, 2 × 3 % masses, quaternion feedback (ω_cl = 2 ω_n), {data.attrs.get('profile', 'paper')} profile: "
                    f"{int(data.attrs['samples'])} samples per altitude\nstabilised = max |Euler| stays below "
                    f"{data.attrs['threshold_deg']:g}°; unsettled runs censored at T (never dropped), failed runs never "
                    "settle")
    figure.savefig(path, dpi=150)


def run(out_dir: Path, quick: bool = False, profile: str = "realistic") -> list[Path]:
    """Write ``fig7_stabilisation.png`` and the plotted data ``fig7_stabilisation.nc`` into ``out_dir``."""
    return write_figure(out_dir, "fig7_stabilisation", compute(quick, profile), _plot)
