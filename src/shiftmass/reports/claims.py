"""The paper's claims, one sentence each, assessed from the data files the analyses wrote.

Every number here is read from a netCDF file of the reproduction (never typed), so a change of the data
changes the report. Each assessor takes the folder of the data files and returns :class:`Claim` rows; a
missing or unreadable file gives a row with the verdict ``failed`` naming the file, never an exception.

Verdicts: ``reproduced`` (our result shows what the paper says, at the stated precision), ``partly`` (the
trend holds with a stated difference, or a model substitution limits the comparison), ``differs`` (our
result contradicts the sentence; the reason says why), ``failed`` (the part did not run or its data are
missing), ``new`` (a study the paper names but does not show; the expectation we test is stated).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

VERDICTS = ("reproduced", "partly", "differs", "failed", "new")
NETCDF_ENGINE = "h5netcdf"
EARTH_ROTATION_RAD_S = 7.292115e-5
EQUATORIAL_RADIUS_M = 6378137.0
MU_EARTH = 3.986004418e14


@dataclass(frozen=True)
class Claim:
    """One row of the report: the paper's claim, our numbers, the verdict and its reason."""

    figure: str
    claim: str
    result: str
    verdict: str
    reason: str

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} unknown; one of {VERDICTS}")


class MissingData(Exception):
    """A data file of the reproduction is missing or unreadable."""


def _open(folder: Path, name: str) -> xr.Dataset:
    path = Path(folder) / f"{name}.nc"
    if not path.is_file():
        raise MissingData(f"{path.name} was not written")
    try:
        with xr.open_dataset(path, engine=NETCDF_ENGINE) as data:
            return data.load()
    except (OSError, ValueError) as exc:
        raise MissingData(f"{path.name} is unreadable ({exc})") from None


def _fmt(values, unit: str = "", digits: int = 3) -> str:
    values = np.atleast_1d(np.asarray(values, dtype=float))
    text = ", ".join("n/a" if not math.isfinite(v) else f"{v:.{digits}g}" for v in values)
    return f"{text}{(' ' + unit) if unit else ''}"


def _km(values) -> str:
    return "/".join(f"{v:g}" for v in np.asarray(values, dtype=float)) + " km"


# ---------------------------------------------------------------------------------------------- Fig. 2

def fig2(folder: Path) -> list[Claim]:
    data = _open(folder, "fig2_density")
    ptp = np.ptp(data.density_variation.values, axis=1)
    level = np.ptp(data.density_variation_constant_height.values, axis=1)
    altitudes = data.altitude.values
    strong = bool(np.all(level > 20.0))
    verdict = "reproduced" if strong else "differs"
    return [Claim(
        "fig2",
        "Along a 10:30 LTAN sun-synchronous orbit in moderate activity the density varies strongly around its "
        "orbit mean (day–night and latitude), and so do the aerodynamic forces and torques.",
        f"peak-to-peak variation at {_km(altitudes)}: {_fmt(ptp, '%', 2)} along the circular orbit; "
        f"{_fmt(level, '%', 2)} at a constant geodetic height",
        verdict,
        "the paper gives no numbers; the variation exceeds 20 % peak-to-peak at every altitude even at a constant "
        "geodetic height (the circular orbit's ellipsoid effect adds the rest)" if strong else
        "the variation at a constant geodetic height stays below 20 % peak-to-peak at some altitude")]


# ---------------------------------------------------------------------------------------------- Fig. 3

def fig3(folder: Path) -> list[Claim]:
    rows = []
    wind = _open(folder, "fig3a_winds")
    speed = wind.wind_speed.values
    rows.append(Claim(
        "fig3a", "Thermospheric winds at 450 km reach on the order of 100 m/s and vary strongly with position "
                 "(HWM93, June solstice, moderate activity).",
        f"HWM14 at {wind.attrs['altitude_km']:g} km: max {np.max(speed):.0f} m/s, median {np.median(speed):.0f} m/s "
        f"over the grid",
        "partly" if 50.0 < np.max(speed) < 500.0 else "differs",
        "model substitution: HWM14 stands in for HWM93 (not distributed here), so the pattern is comparable, "
        "not identical; the magnitude is of the paper's order"))
    slip = _open(folder, "fig3b_sideslip")
    corotation = np.max(np.abs(slip.sideslip_corotation.values), axis=1)
    total = np.max(np.abs(slip.sideslip_hwm14.values), axis=1)
    expected = _corotation_sideslip_deg(slip.altitude.values * 1e3)
    error = np.max(np.abs(corotation - expected))
    rows.append(Claim(
        "fig3b", "Co-rotation and wind turn the relative flow away from the inertial velocity by a few degrees "
                 "(sideslip), the wind adding a variable part to the co-rotation's.",
        f"max |ψ_flow| at {_km(slip.altitude.values)}: co-rotation only {_fmt(corotation, '°')} (closed form "
        f"atan(ω_E r sin i / (v − ω_E r cos i)): {_fmt(expected, '°')}), with HWM14 {_fmt(total, '°')}",
        "reproduced" if error < 0.1 and np.all(total > 0.5 * corotation) else "differs",
        f"co-rotation agrees with the closed form to {error:.3f}°; HWM14 in place of the paper's HWM07 for the wind "
        "part"))
    return rows


def _corotation_sideslip_deg(radius_minus_re_m: np.ndarray) -> np.ndarray:
    """Largest sideslip of co-rotation alone on a circular SSO (equator crossing, where the air's velocity
    ω_E r is most nearly perpendicular to the orbital velocity), inclination from the J2 nodal condition."""
    j2 = 1.08262668e-3
    radius = EQUATORIAL_RADIUS_M + np.asarray(radius_minus_re_m, dtype=float)
    speed = np.sqrt(MU_EARTH / radius)
    nodal_rate = 2.0 * math.pi / (365.2421897 * 86400.0)
    cos_i = -nodal_rate / (1.5 * j2 * math.sqrt(MU_EARTH) * EQUATORIAL_RADIUS_M**2 * radius ** -3.5)
    sin_i = np.sqrt(1.0 - cos_i**2)
    air = EARTH_ROTATION_RAD_S * radius
    return np.degrees(np.arctan2(air * sin_i, speed - air * cos_i))


# ---------------------------------------------------------------------------------------------- Fig. 4

def fig4(folder: Path) -> list[Claim]:
    data = _open(folder, "fig4_sphere_cd")
    by_altitude = data.cd_vs_altitude.values  # (activity, altitude)
    rising = bool(np.all(np.diff(by_altitude, axis=1) > 0.0))
    by_sigma = data.cd_vs_accommodation.values  # (altitude_b, accommodation)
    falling = bool(np.all(np.diff(by_sigma, axis=1) < 0.0))
    spread = np.ptp(by_altitude, axis=0)
    activities = [str(a) for a in data.activity.values]
    return [Claim(
        "fig4", "The sphere's drag coefficient changes with altitude, solar activity and the energy accommodation "
                "coefficient σ_a.",
        f"C_D from {np.min(by_altitude):.3f} to {np.max(by_altitude):.3f} over {data.altitude.values[0]:g}–"
        f"{data.altitude.values[-1]:g} km ({', '.join(activities)} activity); spread between activities up to "
        f"{np.max(spread):.3f}; over σ_a = {data.accommodation.values[0]:g}–{data.accommodation.values[-1]:g}: "
        f"from {np.max(by_sigma):.3f} to {np.min(by_sigma):.3f}",
        "reproduced" if rising and falling and np.max(spread) > 0.01 else "differs",
        "C_D rises with altitude for every activity and falls with σ_a at every altitude "
        f"({'monotone' if rising and falling else 'not monotone'}); the paper shows the same three dependences "
        "without tabulated values")]


# ------------------------------------------------------------------------------------------ Figs. 5 and 6

def _statistic(data: xr.Dataset, name: str) -> tuple[np.ndarray, str]:
    """The plotted Monte Carlo statistic of ``name`` (parameter, altitude) and its label."""
    for suffix, label in (("_3sigma", "3σ (mean + 3 std)"), ("_q99", "99 % quantile")):
        if f"{name}{suffix}" in data:
            return data[f"{name}{suffix}"].values, label
    values = data[name].values
    return np.nanmean(values, axis=-1) + 3.0 * np.nanstd(values, axis=-1, ddof=1), "3σ (mean + 3 std)"


def _failures(data: xr.Dataset) -> int:
    return int(np.sum(data["failed"].values)) if "failed" in data else 0


def fig5(folder: Path) -> list[Claim]:
    data = _open(folder, "fig5_mass_fraction")
    fractions = data.mass_fraction.values
    travel, label = _statistic(data, "shifting_range")
    error, error_label = _statistic(data, "attitude_error")
    altitudes = data.altitude.values
    j = int(np.argmin(np.abs(altitudes - 300.0)))
    # Eq. (37): the mass moves the system CoM by m/(M+m) of its travel, so the range scales as (1 + μ)/μ, μ = m/M
    predicted = ((1.0 + fractions) / fractions) / ((1.0 + fractions[0]) / fractions[0])
    measured = travel[:, j] / travel[0, j]
    scaling_error = float(np.max(np.abs(measured / predicted - 1.0)))
    error_spread = float(np.max(np.ptp(error, axis=0) / np.mean(error, axis=0)))
    slope = np.diff(travel, axis=1)
    rows = [
        Claim("fig5", "Small shifting masses with a limited shifting range suffice to reject the aerodynamic "
                      "disturbance of a 10 cm sphere with the CoM 3 % of R ahead of the CoP.",
              f"{label} shifting range at {altitudes[j]:g} km: "
              + ", ".join(f"m/M = {100 * f:g} %: {v:.3g} % of R" for f, v in zip(fractions, travel[:, j]))
              + f"; ratio to m/M = {100 * fractions[0]:g} % vs (1+μ)/μ scaling: max deviation "
                f"{100 * scaling_error:.2g} %; failed samples: {_failures(data)}",
              "reproduced" if np.all(travel[:, j] < 100.0) and scaling_error < 0.05 else "partly",
              "the range stays within the sphere and scales with the mass fraction as the static balance of "
              "Eq. (37) predicts"),
        Claim("fig5", "With a constant closed-loop bandwidth the attitude error is the same for every mass fraction.",
              f"{error_label} attitude error across mass fractions: relative spread up to {100 * error_spread:.2g} % "
              f"(at {_km(altitudes)}: " + "; ".join(_fmt(error[:, k], '°') for k in range(len(altitudes))) + ")",
              "reproduced" if error_spread < 0.05 else "partly",
              "the curves coincide (drawn with distinct styles, shifted by ±1 km so each stays visible)" if error_spread < 0.05 else
              "the curves differ by more than 5 %"),
    ]
    if len(altitudes) > 1:
        rising = bool(np.all(slope > 0.0))
        rows.append(Claim(
            "fig5", "The relative shifting range increases slightly with altitude (less dense air needs a larger "
                    "shift for the same acceleration).",
            f"{label} range from {altitudes[0]:g} to {altitudes[-1]:g} km: "
            + "; ".join(f"m/M = {100 * f:g} %: {travel[i, 0]:.3g} → {travel[i, -1]:.3g} % of R"
                        for i, f in enumerate(fractions)),
            "reproduced" if rising else "partly",
            "monotone increase at every mass fraction" if rising else "not monotone at every mass fraction"))
    return rows


def fig6(folder: Path) -> list[Claim]:
    data = _open(folder, "fig6_com_offset")
    offsets = data.d_p_over_radius.values
    travel, label = _statistic(data, "shifting_range")
    altitudes = data.altitude.values
    rows = []
    stable = offsets > 0
    unstable = offsets < 0
    pairs = [(o, -o) for o in offsets[stable] if np.any(np.isclose(offsets, -o))]
    if pairs:
        worse = []
        for positive, negative in pairs:
            i, k = int(np.argmin(np.abs(offsets - positive))), int(np.argmin(np.abs(offsets - negative)))
            worse.append(bool(np.all(travel[k] > travel[i])))
        rows.append(Claim(
            "fig6", "Unstable configurations (d_p < 0, CoM trailing the CoP) need a larger shifting range than "
                    "their stable counterparts.",
            "; ".join(f"d_p = ±{100 * p:g} % R: {_fmt(travel[int(np.argmin(np.abs(offsets - n)))], '% R')} vs "
                      f"{_fmt(travel[int(np.argmin(np.abs(offsets - p)))], '% R')} at {_km(altitudes)}"
                      for p, n in pairs) + f" ({label}); failed samples: {_failures(data)}",
            "reproduced" if all(worse) else "differs",
            "larger at every altitude for every pair" if all(worse) else "not larger at every altitude"))
    for side, mask in (("stable", stable), ("unstable", unstable)):
        if np.count_nonzero(mask) >= 2:
            order = np.argsort(np.abs(offsets[mask]))
            ranges = travel[mask][order]
            decreasing = bool(np.all(np.diff(ranges, axis=0) > 0.0))
            rows.append(Claim(
                "fig6", f"The required shifting range decreases as the CoP gets closer to the CoM ({side} side).",
                "; ".join(f"|d_p| = {100 * abs(v):g} % R: {_fmt(r, '% R')}" for v, r in
                          zip(offsets[mask][order], ranges)) + f" at {_km(altitudes)}",
                "reproduced" if decreasing else "differs",
                "monotone in |d_p| at every altitude" if decreasing else "not monotone at every altitude"))
    return rows


# ---------------------------------------------------------------------------------------------- Fig. 7

def fig7(folder: Path) -> list[Claim]:
    data = _open(folder, "fig7_stabilisation")
    altitudes = data.altitude.values
    n_total = data.n_total.values
    settled = np.rint(data.fraction_settled.values * n_total).astype(int)
    orbits = data.orbits_per_run.values
    hours = data.run_length.values / 3600.0

    def quantile(name: str, k: int) -> str:
        value = float(data[name].values[k])
        return f"> {hours[k]:.3g} h" if not math.isfinite(value) else f"{value / 3600.0:.2g} h"

    everywhere = bool(np.all(settled == n_total))
    return [Claim(
        "fig7", "Two shifting masses with an ideal roll actuator stabilise the 25 cm sphere from a random attitude "
                "and up to 0.5°/s (25-sample Monte Carlo per altitude).",
        "settled by the end of the run: " + ", ".join(
            f"{a:g} km {s}/{n} ({o:g}-orbit runs)" for a, s, n, o in zip(altitudes, settled, n_total, orbits))
        + "; Kaplan–Meier median " + ", ".join(quantile("km_median", k) for k in range(len(altitudes)))
        + "; 90 % quantile " + ", ".join(quantile("km_q90", k) for k in range(len(altitudes)))
        + f"; failed samples {int(np.sum(data.n_failed.values))}, censored {int(np.sum(data.n_censored.values))}",
        "reproduced" if everywhere else "partly",
        "every sample settles at every altitude" if everywhere else
        "not every sample settles within the run where the aerodynamic authority is weakest (the runs there were "
        "lengthened up to the stated orbits); they are right-censored, so the paper's mean and 3σ of the "
        "stabilisation time cannot be formed and none are reported from the settled subset")]


# ------------------------------------------------------------------------------------------ Figs. 8 and 9

def fig8(folder: Path) -> list[Claim]:
    data = _open(folder, "fig8_cubesat_model")
    authority = 1e3 * data.control_authority.values
    cop = data.centre_of_pressure.values
    return [Claim(
        "fig8", "The Shift-Mass Sat's three 150 g masses with 70 mm travel give a 1.82 mm control authority on the "
                "vehicle's CoM.",
        f"authority per mass {_fmt(authority, 'mm')}; CoP {1e3 * cop[0]:+.1f} mm along roll from the host CoM "
        f"(CoM leads: stable)",
        "reproduced" if np.all(np.abs(authority - 1.82) < 0.005) else "differs",
        "by construction: the paper gives neither the host mass nor the CoM offset; the host mass (2.435 kg) was "
        "chosen so that m·(travel/2)/M_tot = 1.82 mm (docstring of simulation/cubesat.py)")]


def fig9(folder: Path) -> list[Claim]:
    data = _open(folder, "fig9_cubesat")
    euler = np.degrees(np.abs(data.euler.values))  # (time, axis)
    time_h = data.time.values / 3600.0
    worst = np.max(euler, axis=1)
    above = np.nonzero(worst > 1.0)[0]
    settle = time_h[above[-1] + 1] if above.size and above[-1] + 1 < time_h.size else (
        time_h[0] if not above.size else math.inf)
    tail = time_h >= time_h[-1] * 0.8
    bias = 1e3 * np.mean(data.travel.values[tail], axis=0)
    status = int(data.attrs.get("status", 0))
    settled = math.isfinite(settle)
    return [Claim(
        "fig9", "The LQR with three masses and magnetorquers detumbles the 3U CubeSat at 300 km from 0.01 rad/s per "
                "axis and holds it; the masses then show a steady bias because the CoM is off the roll axis.",
        (f"max |Euler| below 1° from {settle:.2f} h on" if settled else "max |Euler| does not stay below 1°")
        + f" (run {time_h[-1]:.2f} h); steady mass positions over the last 20 %: "
        + ", ".join(f"{m} {b:+.1f} mm" for m, b in zip(data.mass.values, bias)) + f"; engine status {status}",
        "reproduced" if settled and np.max(np.abs(bias)) > 1.0 and status == 0 else "differs",
        "detumbled within the run, with a steady bias of the masses; the bias comes from the chosen CoM offset "
        "(+0.5, −0.3) mm (Fig. 8), so its size is ours, not the paper's")]


# ------------------------------------------------------------------------------------------ vehicle size

def size(folder: Path) -> list[Claim]:
    data = _open(folder, "size_study")
    radius_cm = 100.0 * data.radius.values
    relative = data.shifting_range_3sigma.values  # (radius, altitude), % of R
    absolute = data.shifting_range_3sigma_mm.values
    spread = np.ptp(relative, axis=0) / np.mean(relative, axis=0)
    growth = absolute[-1] / absolute[0]
    ratio = radius_cm[-1] / radius_cm[0]
    return [Claim(
        "size", "The paper names the spacecraft size among the parameters of its Monte Carlo analysis (no figure); "
                "from the static balance of Eq. (37), with d_p scaled with R, the shifting range in % of R should not "
                "depend on R and the range in mm should grow ∝ R.",
        f"3σ range at {_km(data.altitude.values)} for R = {', '.join(f'{r:g}' for r in radius_cm)} cm: "
        + "; ".join(_fmt(relative[:, k], '% of R') for k in range(relative.shape[1]))
        + f"; spread across sizes {_fmt(100 * spread, '%', 2)}; range in mm grows ×{_fmt(growth, '', 3)} for "
          f"×{ratio:g} in R",
        "new",
        f"the static expectation holds within {100 * np.min(spread):.2g} % at {data.altitude.values[np.argmin(spread)]:g} "
        f"km and departs by up to {100 * np.max(spread):.2g} % at {data.altitude.values[np.argmax(spread)]:g} km: "
        "ω_n ∝ 1/R, so for large spheres in thin air the loop's bandwidth approaches the orbit-rate disturbance and "
        "the response is no longer quasi-static")]


# ------------------------------------------------------------------------------------- actuator savings

def savings(folder: Path) -> list[Claim]:
    data = _open(folder, "savings")
    altitudes = data.altitude.values
    claims = []
    for vehicle in data.vehicle.values:
        point = data.sel(vehicle=vehicle)
        energy = point.magnetorquer_energy_median
        without, with_masses = energy.sel(configuration="mtq_only").values, energy.sel(configuration="masses_mtq").values
        pointing = point.pointing_rms_median
        unloading = point.sel(configuration="wheels_masses")
        bounded = point.limit_bounded_fraction.values
        failed = int(point.failed.sum()) + int(point.limit_failed.sum())
        spared = without / np.where(with_masses > 0.0, with_masses, np.nan)
        claims.append(Claim(
            "savings",
            f"{vehicle}: shifting masses spare the traditional actuators (the paper's premise; no figure): with the "
            "masses the magnetorquers should work less, and the masses alone should be able to unload reaction wheels.",
            f"median magnetorquer energy per {float(data.attrs['orbits_per_run']):g}-orbit run at {_km(altitudes)}: "
            f"{_fmt(without, 'J')} with magnetorquers only vs {_fmt(with_masses, 'J')} with the masses "
            f"(×{_fmt(spared, '', 2)} less); RMS pointing {_fmt(pointing.sel(configuration='mtq_only').values, '°')} "
            f"vs {_fmt(pointing.sel(configuration='masses_mtq').values, '°')}; wheels + mass unloading: median dipole "
            f"RMS {_fmt(unloading.dipole_rms_median.values, 'A·m²')}, wheel peak "
            f"{_fmt(100 * unloading.wheel_capacity_peak_median.values, '% of capacity')}; "
            f"{float(data.attrs['limit_orbits']):g}-orbit runs with no magnetorquers bounded in "
            f"{_fmt(100 * bounded, '%', 3)} of the runs; {failed} failed runs counted",
            "new",
            "a study the paper promises but does not show; the wheel sizes, unloading thresholds and rod power are our "
            "choices (docs/savings.md); the masses-locked sets fly controllers designed for the masses, so they are "
            "the masses' saving for this design, not against a magnetorquer-only design; mass unloading is bounded "
            f"with no magnetorquer use in every long run up to {_bounded_up_to(altitudes, bounded)}"))
    return claims


def _bounded_up_to(altitudes: np.ndarray, fraction: np.ndarray) -> str:
    """The highest altitude below which every long run stayed bounded ('no altitude' when the lowest did not)."""
    ok = np.cumprod(fraction >= 1.0).astype(bool)
    return f"{altitudes[ok][-1]:g} km" if ok.any() else "no altitude studied"


ASSESSORS: dict[str, Callable[[Path], list[Claim]]] = {
    "fig2": fig2, "fig3": fig3, "fig4": fig4, "fig5": fig5, "fig6": fig6, "fig7": fig7, "fig8": fig8, "fig9": fig9,
    "size": size, "savings": savings,
}


def assess(name: str, folder: Path) -> list[Claim]:
    """The claim rows of part ``name`` from the data in ``folder``; a missing file gives one ``failed`` row."""
    try:
        return ASSESSORS[name](Path(folder))
    except MissingData as exc:
        return [Claim(name, "(the part's claims)", str(exc), "failed", "the part did not write its data")]
    except (KeyError, IndexError, ValueError) as exc:
        return [Claim(name, "(the part's claims)", f"data not as expected: {exc!r}", "failed",
                      "the data file lacks a variable the assessment reads")]
