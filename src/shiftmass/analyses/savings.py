"""Actuator savings: how much magnetorquer and reaction-wheel effort the shifting masses spare (issue 11; the
paper's promise that shifting masses relieve the traditional actuators).

Two vehicles, each at 250–450 km under the realistic uncertainty profile (docs/uncertainty.md), holding the
orbit frame from the aligned attitude for :data:`ORBITS` orbits, four actuator sets flown on the *same*
samples (same draws, same truth environment, same sensor errors: common random numbers):

=================  ==============================================================================
``mtq_only``       magnetorquers only: the vehicle's own controller with the masses locked at home
``masses_mtq``     shifting masses + magnetorquers: the vehicle's own controller (the paper's set)
``wheels_mtq``     reaction wheels + magnetorquer unloading (masses locked at home)
``wheels_masses``  reaction wheels + momentum management by the masses (magnetorquers only as a
                   fallback above :data:`UNLOAD_ON` of the wheel capacity)
=================  ==============================================================================

* 3U CubeSat (``analyses/fig9_cubesat.py``): gain-scheduled magnetic LQR with three 150 g masses, 0.2 A·m²
  rods; wheels :data:`CUBESAT_WHEELS`.
* 25 cm sphere (``analyses/fig7_stabilisation.py``'s vehicle): quaternion feedback with two 3 % masses and
  magnetorquers for the torque the masses cannot give (``roll_actuator = "magnetorquers"``); wheels
  :data:`SPHERE_WHEELS`.

Wheel attitude loop: quaternion feedback on the wheels with ω_cl = :data:`WHEEL_BANDWIDTH`, ξ = 0.7
(``kernels/plugins/wheel_control.py``). Magnetorquer unloading: cross-product law, gain
:data:`MAGNETIC_GAIN`, hysteresis on above :data:`UNLOAD_ON`, off below :data:`UNLOAD_OFF` of the wheel
capacity. Masses: CoM bias with gain :data:`MASS_GAIN` on the stored momentum.

Per sample (the first orbit is left out of the pointing statistics: the transient of the masses and the
LQR's schedule): pointing error = rotation angle of B0 from the orbit frame (RMS and max, deg); magnetorquer
dipole RMS (|m|, A·m²) and energy E = P_rod Σ_n ∫ (m_n/m_max)² dt with :data:`ROD_POWER` W per rod at full
dipole (resistive coils: P ∝ I² ∝ m²; an assumed CubeSat-class figure; the integral by the trapezoidal rule
over the 10 s output rows of the dipole held at 1 Hz); wheel momentum peak max|h_w|
(N·m·s, and as a fraction of the per-wheel capacity max_n |h_n|/h_max); unloading events = times the
magnetorquers switch on (rising edges of |m| > 0 in the 10 s output rows; the hysteresis keeps every event
longer than that). Failed samples are flagged and counted (+inf in the statistics), never dropped.

Quick (``--quick``): the CubeSat and the sphere at 300 km, 2 samples, 1 orbit (seconds, for tests).
"""

from __future__ import annotations

import copy
import warnings
from functools import partial
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import ALTITUDES_KM, EPOCH, LTAN_H, iter_altitudes, plural, write_figure
from shiftmass.analyses.fig9_cubesat import scenario_document as cubesat_document
from shiftmass.models.control.wheels import RPM, UNLOAD_MAGNETORQUERS, UNLOAD_MASSES, ReactionWheels
from shiftmass.simulation.closed_loop import output_arrays
from shiftmass.simulation.engine import build_sample, prepare
from shiftmass.simulation.scenario import parse_scenario
from shiftmass.simulation.wheels import wheel_controller, with_locked_masses, with_wheels

SAMPLES = 25
ORBITS = 4.0
OUTPUT_INTERVAL = 10.0
VEHICLES = ("cubesat_3u", "sphere_25cm")
CONFIGURATIONS = ("mtq_only", "masses_mtq", "wheels_mtq", "wheels_masses")
CONFIGURATION_LABELS = {"mtq_only": "magnetorquers only", "masses_mtq": "masses + magnetorquers",
                        "wheels_mtq": "wheels + magnetorquer unloading", "wheels_masses": "wheels + mass unloading"}
MAX_DIPOLE = 0.2
"""Magnetorquer dipole limit per rod (A·m²), both vehicles."""
ROD_POWER = 0.2
"""Assumed electrical power of one rod at full dipole (W)."""
CUBESAT_WHEELS = ReactionWheels(inertia=0.5e-3 / (6000.0 * RPM), max_speed=6000.0 * RPM, max_torque=1e-4)
"""Pico-class wheels: 0.5 mN·m·s at 6000 rpm, 0.1 mN·m (chosen)."""
SPHERE_WHEELS = ReactionWheels(inertia=10e-3 / (6000.0 * RPM), max_speed=6000.0 * RPM, max_torque=1e-3)
"""Microsatellite-class wheels for the 33 kg sphere: 10 mN·m·s at 6000 rpm, 1 mN·m (chosen)."""
WHEEL_BANDWIDTH = 0.05
"""ω_cl of the wheel attitude loop (rad/s)."""
MASS_GAIN = 2e-3
"""k_u of the masses' unloading (1/s): τ_u = −k_u h_w (≈ 2 n at 300 km)."""
MAGNETIC_GAIN = 1e-2
"""k_m of the cross-product unloading law (1/s)."""
UNLOAD_ON, UNLOAD_OFF = 0.2, 0.05
"""Magnetorquer unloading hysteresis: on above, off below this fraction of the wheel capacity."""
SETTLE_ORBITS = 1.0
"""Orbits left out of the pointing statistics."""
LIMIT_ORBITS = 30.0
LIMIT_SAMPLES = 5
"""Long runs of the unloading limit: wheels + mass unloading with no magnetorquers at all, per point."""
GROWTH_BOUND = 1.25
"""Bounded: the peak |h_n| of the last third of a long run below :data:`SATURATION` of the capacity, and either
≤ this × the peak of the middle third (a momentum growing linearly from zero gives 1.5) or below :data:`FLOOR`
of the capacity (a momentum that small needs no unloading, whatever its orbit-to-orbit fluctuation)."""
SATURATION = 0.9
FLOOR = 0.05


def sphere_document(orbits: float) -> dict:
    """The 25 cm sphere of Fig. 7 with magnetorquers instead of the ideal roll actuator, holding the orbit frame."""
    masses = [{"name": name, "mass_fraction": 0.03, "axis": axis, "travel_over_radius": [-0.5, 0.5]}
              for name, axis in (("pitch", [0.0, 1.0, 0.0]), ("yaw", [0.0, 0.0, 1.0]))]
    return {
        "scenario": {"name": "savings_sphere", "description": "actuator savings, 25 cm sphere"},
        "host": {"kind": "sphere", "radius_m": 0.25, "density_kg_m3": 500.0, "kappa": 0.1, "d_p_over_radius": 0.03},
        "masses": masses,
        "orbit": {"altitude_km": 300.0, "ltan_h": LTAN_H, "epoch": str(EPOCH)[:19], "duration_orbits": orbits},
        "environment": {"activity": "moderate", "wind": "hwm14"},
        "aerodynamics": {"model": "fixed_cd", "cd": 2.2},
        "controller": {"kind": "quaternion_feedback", "rate_hz": 1.0, "bandwidth_factor": 2.0, "damping": 0.7,
                       "roll_actuator": "magnetorquers", "magnetorquer_dipole_am2": MAX_DIPOLE},
        "driver": {"rate_hz": 1.0},
        "integrator": {"dt_s": 1.0},
        "outputs": {"interval_s": 60.0},
        "campaign": {"samples": 1},
    }


def scenario_document(vehicle: str, altitude_km: float, samples: int, orbits: float) -> dict:
    """One design point: ``vehicle`` at ``altitude_km`` under the realistic profile, from the aligned attitude."""
    document = copy.deepcopy(cubesat_document(orbits) if vehicle == "cubesat_3u" else sphere_document(orbits))
    document["scenario"] = {"name": f"savings_{vehicle}_{altitude_km:g}km",
                            "description": "actuator savings design point", "profile": "realistic"}
    document["orbit"]["altitude_km"] = float(altitude_km)
    document["outputs"]["interval_s"] = OUTPUT_INTERVAL
    document["campaign"] = {"samples": samples, "seed": 11}
    document["dispersions"] = {"initial_attitude": "aligned"}
    return document


def configurations(run, vehicle: str, drag_scale: float) -> dict:
    """The four actuator sets of the engine's sample ``run`` (module docstring), all on the wheel plant."""
    wheels = CUBESAT_WHEELS if vehicle == "cubesat_3u" else SPHERE_WHEELS
    locked = with_locked_masses(run)
    options = {"mass_gain": MASS_GAIN, "magnetic_gain": MAGNETIC_GAIN, "on_fraction": UNLOAD_ON,
               "off_fraction": UNLOAD_OFF}
    return {
        "mtq_only": with_wheels(locked, wheels),
        "masses_mtq": with_wheels(run, wheels),
        "wheels_mtq": with_wheels(locked, wheels, wheel_controller(locked, wheels, drag_scale, UNLOAD_MAGNETORQUERS,
                                                                   MAX_DIPOLE, WHEEL_BANDWIDTH, **options)),
        "wheels_masses": with_wheels(run, wheels, wheel_controller(run, wheels, drag_scale, UNLOAD_MASSES, MAX_DIPOLE,
                                                                   WHEEL_BANDWIDTH, **options)),
    }


def pointing_angle(euler: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) of B0 from the orbit frame for 3-2-1 Euler angles (roll, pitch, yaw) (n, 3):
    cos θ = (tr R − 1)/2."""
    roll, pitch, yaw = euler[:, 0], euler[:, 1], euler[:, 2]
    cr, sr, cp, cy = np.cos(roll), np.sin(roll), np.cos(pitch), np.cos(yaw)
    sp, sy = np.sin(pitch), np.sin(yaw)
    trace = cp * cy + (sr * sp * sy + cr * cy) + cr * cp
    return np.arccos(np.clip(0.5 * (trace - 1.0), -1.0, 1.0))


METRICS = {
    "pointing_rms": ("deg", "RMS pointing error (rotation angle from the orbit frame), after the first orbit"),
    "pointing_max": ("deg", "largest pointing error after the first orbit"),
    "dipole_rms": ("A m2", "RMS magnetorquer dipole magnitude |m| over the run"),
    "magnetorquer_energy": ("J", "magnetorquer energy P_rod Σ_n ∫ (m_n/m_max)² dt over the run"),
    "wheel_momentum_peak": ("N m s", "largest |h_w| over the run"),
    "wheel_capacity_peak": ("1", "largest per-wheel momentum fraction max_n |h_n|/h_max over the run"),
    "unloading_events": ("1", "times the magnetorquers switched on (rising edges of |m| > 0)"),
    "travel_peak": ("m", "largest |travel| of the shifting masses"),
}


def run_metrics(times: np.ndarray, outputs: dict, wheels: ReactionWheels, settle: float,
                wheeled: bool = True) -> dict[str, float]:
    """The per-sample metrics (:data:`METRICS`) of one run from its output times (s) and recorded outputs
    (``closed_loop.output_arrays``: the wheel plant's columns, no dataset per run); unloading events only for a
    set with wheels (``wheeled``: without wheels the magnetorquers control the attitude all the time, NaN)."""
    after = times >= settle
    angle = np.degrees(pointing_angle(outputs["euler"]))[after]
    dipole = outputs["dipole"]
    magnitude = np.linalg.norm(dipole, axis=1)
    dt = float(times[1] - times[0])
    on = magnitude > 0.0
    momentum = outputs["wheel_momentum"]
    # trapezoidal ∫ (m_n/m_max)² dt over the output rows (the dipole is held between controller updates)
    square = np.sum((dipole / MAX_DIPOLE) ** 2, axis=1)
    return {
        "pointing_rms": float(np.sqrt(np.mean(angle**2))),
        "pointing_max": float(np.max(angle)),
        "dipole_rms": float(np.sqrt(np.mean(magnitude**2))),
        "magnetorquer_energy": float(ROD_POWER * np.trapezoid(square, dx=dt)),
        "wheel_momentum_peak": float(np.max(np.linalg.norm(momentum, axis=1))),
        "wheel_capacity_peak": float(np.max(np.abs(momentum)) / wheels.max_momentum),
        "unloading_events": float(np.count_nonzero(on[1:] & ~on[:-1]) + int(on[0])) if wheeled else np.nan,
        "travel_peak": float(np.max(np.abs(outputs["travel"]))),
    }


def momentum_thirds(momentum: np.ndarray) -> tuple[float, float]:
    """Peak per-wheel |h_n| (N·m·s) over the middle and the last third of a run's rows (n, 3)."""
    third = momentum.shape[0] // 3
    return float(np.max(np.abs(momentum[third:2 * third]))), float(np.max(np.abs(momentum[2 * third:])))


def unloading_bounded(momentum: np.ndarray, capacity: float) -> bool:
    """True when the wheel momentum of a long run stays bounded (:data:`GROWTH_BOUND`, :data:`SATURATION`)."""
    middle, last = momentum_thirds(momentum)
    return last < SATURATION * capacity and (last <= GROWTH_BOUND * middle or last < FLOOR * capacity)


def unloading_run(run, vehicle: str, drag_scale: float):
    """Wheels + momentum management by the masses with no magnetorquers (``max_dipole`` = 0) for the engine's
    sample ``run``: the configuration of the unloading limit."""
    wheels = CUBESAT_WHEELS if vehicle == "cubesat_3u" else SPHERE_WHEELS
    return with_wheels(run, wheels, wheel_controller(run, wheels, drag_scale, UNLOAD_MASSES, 0.0, WHEEL_BANDWIDTH,
                                                     mass_gain=MASS_GAIN))


def _point(item: tuple[str, float], samples: int, orbits: float) -> tuple[dict, np.ndarray]:
    """The four actuator sets of every sample of one (vehicle, altitude): per-sample metrics (configuration ×
    sample arrays) and the failed flags. A pure function of its arguments (a task of ``map_altitudes``)."""
    vehicle, altitude = item
    wheels = CUBESAT_WHEELS if vehicle == "cubesat_3u" else SPHERE_WHEELS
    values = {name: np.full((len(CONFIGURATIONS), samples), np.nan) for name in METRICS}
    failed = np.zeros((len(CONFIGURATIONS), samples), dtype=bool)
    scenario = parse_scenario(scenario_document(vehicle, altitude, samples, orbits),
                              source=f"savings {vehicle} {altitude:g} km")
    context = prepare(scenario)
    drag_scale = 0.5 * context.density_estimate * scenario.estimate.cd
    period = scenario.orbit.duration / orbits
    settle = SETTLE_ORBITS * period if orbits > SETTLE_ORBITS else 0.0
    for k in range(samples):
        run = build_sample(scenario, k, context)
        for c, (name, flown) in enumerate(configurations(run, vehicle, drag_scale).items()):
            result = flown.simulate()
            if result.status != 0:
                failed[c, k] = True
                continue
            outputs = output_arrays(flown.plant, result)
            for metric, value in run_metrics(result.times, outputs, wheels, settle, name.startswith("wheels")).items():
                values[metric][c, k] = value
    return values, failed


def _limit_point(item: tuple[str, float], samples: int, orbits: float) -> tuple[np.ndarray, ...]:
    """The long unloading-limit runs of one (vehicle, altitude): middle- and last-third peaks, bounded, failed."""
    vehicle, altitude = item
    capacity = (CUBESAT_WHEELS if vehicle == "cubesat_3u" else SPHERE_WHEELS).max_momentum
    middle, last = np.full(samples, np.nan), np.full(samples, np.nan)
    bounded, failed = np.zeros(samples, dtype=bool), np.zeros(samples, dtype=bool)
    document = scenario_document(vehicle, altitude, samples, orbits)
    document["outputs"]["interval_s"] = 60.0
    scenario = parse_scenario(document, source=f"unloading limit {vehicle} {altitude:g} km")
    context = prepare(scenario)
    drag_scale = 0.5 * context.density_estimate * scenario.estimate.cd
    for k in range(samples):
        flown = unloading_run(build_sample(scenario, k, context), vehicle, drag_scale)
        result = flown.simulate()
        if result.status != 0:
            failed[k] = True
            continue
        momentum = output_arrays(flown.plant, result)["wheel_momentum"]
        middle[k], last[k] = momentum_thirds(momentum)
        bounded[k] = unloading_bounded(momentum, capacity)
    return middle, last, bounded, failed


def compute(quick: bool = False, samples: int | None = None, altitudes=None, orbits: float | None = None,
            progress: bool = True) -> xr.Dataset:
    """Run every vehicle × altitude × sample × configuration; per-sample metrics and their statistics. The
    (vehicle, altitude) points are independent tasks of ``common.map_altitudes`` (a shared pool under
    ``shiftmass reproduce``, in order here otherwise); the bits do not depend on where they ran."""
    altitudes = tuple(altitudes if altitudes is not None else ((300.0,) if quick else ALTITUDES_KM))
    samples = samples if samples is not None else (2 if quick else SAMPLES)
    orbits = orbits if orbits is not None else (1.0 if quick else ORBITS)
    items = [(vehicle, float(altitude)) for vehicle in VEHICLES for altitude in altitudes]
    points = _with_progress(partial(_point, samples=samples, orbits=orbits), items, samples, progress, "savings")
    shape = (len(VEHICLES), len(altitudes), len(CONFIGURATIONS), samples)
    values = {name: np.stack([p[0][name] for p in points]).reshape(shape) for name in METRICS}
    failed = np.stack([p[1] for p in points]).reshape(shape)
    limit = _unloading_limit(items, altitudes, 1 if quick else LIMIT_SAMPLES, 3.0 if quick else LIMIT_ORBITS,
                             progress)
    data = _dataset(values, failed, altitudes, samples, orbits).merge(limit)
    data.attrs.update(limit.attrs)
    data.attrs["caption"] = _caption(altitudes, samples, orbits, limit.attrs["limit_orbits"], limit.attrs["limit_samples"])
    return data


def _with_progress(function, items, samples: int, progress: bool, label: str) -> list:
    """``map_altitudes(function, items)`` (through :func:`common.iter_altitudes`) with a bar advancing by
    ``samples`` as each point ends (in order)."""
    from shiftmass.simulation.campaign import _progress_bar

    results = []
    with _progress_bar(progress, samples * len(items), 0, label) as advance:
        for result in iter_altitudes(function, items):
            results.append(result)
            advance(samples)
    return results


def _unloading_limit(items, altitudes, samples: int, orbits: float, progress: bool = False) -> xr.Dataset:
    """Long runs of wheels + mass unloading without magnetorquers: peaks per third, bounded or not."""
    shape = (len(VEHICLES), len(altitudes), samples)
    middle, last, bounded, failed = (np.stack(arrays).reshape(shape) for arrays in zip(
        *_with_progress(partial(_limit_point, samples=samples, orbits=orbits), items, samples, progress,
                        "unloading limit")))
    dims = ("vehicle", "altitude", "limit_sample")
    return xr.Dataset({
        "limit_peak_middle": (dims, middle, {"units": "N m s", "long_name": "peak per-wheel |h_n| over the middle "
                                             "third of the long run (mass unloading, no magnetorquers)"}),
        "limit_peak_last": (dims, last, {"units": "N m s", "long_name": "peak per-wheel |h_n| over the last third"}),
        "limit_bounded": (dims, bounded, {"long_name": f"last-third peak < {100 * SATURATION:g} % of capacity and "
                                                       f"either ≤ {GROWTH_BOUND:g} × the middle-third peak or below "
                                                       f"{100 * FLOOR:g} % of capacity (failed: False)"}),
        "limit_failed": (dims, failed, {"long_name": "long run flagged by the engine (counted as not bounded)"}),
        "limit_runs": (dims[:-1], np.full(shape[:-1], samples), {"units": "1", "long_name": "long runs flown"}),
        "limit_bounded_fraction": (dims[:-1], bounded.sum(axis=-1) / samples,
                                   {"units": "1", "long_name": "fraction of the long runs whose wheel momentum "
                                                               "stays bounded with no magnetorquer use (failed runs "
                                                               "count as not bounded)"}),
    }, coords={"limit_sample": np.arange(samples)}, attrs={"limit_orbits": orbits, "limit_samples": samples})


def _dataset(values: dict, failed: np.ndarray, altitudes, samples: int, orbits: float) -> xr.Dataset:
    dims = ("vehicle", "altitude", "configuration", "sample")
    variables = {}
    for name, (units, long_name) in METRICS.items():
        data = values[name]
        variables[name] = (dims, data, {"units": units, "long_name": long_name})
        # failed samples count as exceeding every value (+inf)
        counted = np.where(failed, np.inf, data)
        with warnings.catch_warnings():  # a statistic with no value (unloading events of a set without wheels)
            warnings.simplefilter("ignore", RuntimeWarning)
            median, largest, mean = (np.nanmedian(counted, axis=-1), np.nanmax(counted, axis=-1),
                                     np.nanmean(counted, axis=-1))
        variables[f"{name}_median"] = (dims[:-1], median, {"units": units, "long_name": f"median of {name} (failed "
                                       "samples count as +inf)"})
        variables[f"{name}_max"] = (dims[:-1], largest,
                                    {"units": units, "long_name": f"largest {name} (+inf when a sample failed)"})
        variables[f"{name}_mean"] = (dims[:-1], mean,
                                     {"units": units, "long_name": f"mean {name} (+inf when a sample failed)"})
    variables["failed_sample"] = (dims, failed, {"long_name": "flagged by the engine (metrics NaN, counted)"})
    variables["failed"] = (dims[:-1], failed.sum(axis=-1), {"units": "1", "long_name": "samples flagged by the engine"})
    wheels = {"cubesat_3u": CUBESAT_WHEELS, "sphere_25cm": SPHERE_WHEELS}
    variables["wheel_capacity"] = (("vehicle",), [wheels[v].max_momentum for v in VEHICLES],
                                   {"units": "N m s", "long_name": "per-wheel momentum capacity J_w Ω_max"})
    data = xr.Dataset(variables, coords={
        "vehicle": list(VEHICLES), "altitude": ("altitude", np.array(altitudes, dtype=float), {"units": "km"}),
        "configuration": list(CONFIGURATIONS), "sample": np.arange(samples)})
    data.attrs.update({"title": "Actuator savings of shifting masses", "samples": samples, "orbits_per_run": orbits,
                       "profile": "realistic"})
    return data


def _caption(altitudes, samples: int, orbits: float, limit_orbits: float, limit_samples: int) -> str:
    return (
        f"What was run: the 3U CubeSat (magnetic LQR, three 150 g masses) and the 25 cm sphere (quaternion feedback, two "
        f"3 % masses, magnetorquers for torques normal to B) at {', '.join(f'{a:g}' for a in altitudes)} km, realistic profile "
        f"(docs/uncertainty.md), {plural(samples, 'sample')} × {plural(orbits, 'orbit')} per point from the aligned "
        "attitude, the four actuator sets flown on the same samples (common random numbers): magnetorquers only (masses "
        "locked), masses + magnetorquers, wheels + magnetorquer unloading (masses locked), wheels + unloading by the "
        f"masses' CoM bias (magnetorquers only above {100 * UNLOAD_ON:g} % of the wheel capacity).\n"
        f"Chosen (not from the paper): wheels {CUBESAT_WHEELS.max_momentum * 1e3:g} mN·m·s / "
        f"{CUBESAT_WHEELS.max_torque * 1e3:g} mN·m (CubeSat) and {SPHERE_WHEELS.max_momentum * 1e3:g} mN·m·s / "
        f"{SPHERE_WHEELS.max_torque * 1e3:g} mN·m (sphere), wheel loop ω_cl = {WHEEL_BANDWIDTH:g} rad/s, unloading "
        f"hysteresis {100 * UNLOAD_ON:g} %/{100 * UNLOAD_OFF:g} %, {MAX_DIPOLE:g} A·m² rods drawing {ROD_POWER:g} W "
        "each at full dipole (energy ∝ m²). Pointing statistics leave out the first orbit; medians over the samples "
        "with whiskers to the largest; failed samples are counted, never dropped.\n"
        f"Unloading limit: long runs ({plural(limit_orbits, 'orbit')}, {plural(limit_samples, 'sample')} per point) "
        "of wheels + mass unloading with no magnetorquers at all; bounded = the last third's peak momentum < "
        f"{100 * SATURATION:g} % of capacity and ≤ {GROWTH_BOUND:g} × the middle third's (or < {100 * FLOOR:g} % of "
        "capacity) (panel annotations).")


def _plot(data: xr.Dataset, path: Path) -> None:
    panels_spec = (("pointing_rms", "RMS pointing error (deg)", True),
                   ("magnetorquer_energy", "magnetorquer energy per run (J)", True),
                   ("wheel_capacity_peak", "peak wheel momentum (fraction of capacity)", False),
                   ("unloading_events", "magnetorquer unloading events per run", False))
    figure = Figure(figsize=(13.0, 8.0), layout="constrained")
    axes = figure.subplots(2, 4)
    markers = ("o", "s", "^", "D")
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    altitudes = data.altitude.values
    dodge = 3.0 * (np.arange(len(CONFIGURATIONS)) - 1.5)
    for row, vehicle in enumerate(data.vehicle.values):
        for column, (name, label, log) in enumerate(panels_spec):
            panel = axes[row, column]
            for c, configuration in enumerate(CONFIGURATIONS):
                if name in ("wheel_capacity_peak", "unloading_events") and not configuration.startswith("wheels"):
                    continue
                point = data.sel(vehicle=vehicle, configuration=configuration)
                median = point[f"{name}_median"].values
                top = point[f"{name}_max"].values
                shown = np.isfinite(median) & (median > 0.0 if log else True)
                panel.errorbar(altitudes[shown] + dodge[c], median[shown],
                               yerr=[np.zeros(shown.sum()), np.where(np.isfinite(top), top, median)[shown] - median[shown]],
                               marker=markers[c], color=colors[c], capsize=3, label=CONFIGURATION_LABELS[configuration])
                for x, count in zip(altitudes, point["failed"].values):
                    if count:
                        panel.annotate(f"{int(count)} failed", (x, np.nanmax(median, initial=0.0)), fontsize=7,
                                       ha="center")
            if name == "magnetorquer_energy":
                zero = [CONFIGURATION_LABELS[c] for c in CONFIGURATIONS
                        if np.all(data.sel(vehicle=vehicle, configuration=c)[f"{name}_max"].values == 0.0)]
                if zero:
                    panel.text(0.02, 0.02, "zero (not on log axis):\n" + "\n".join(zero), transform=panel.transAxes,
                               fontsize=7, va="bottom")
            if name == "wheel_capacity_peak" and "limit_bounded_fraction" in data:
                fractions = data.limit_bounded_fraction.sel(vehicle=vehicle).values
                panel.text(0.02, 0.98, f"bounded over {data.attrs['limit_orbits']:g} orbits with masses only:\n"
                           + ", ".join(f"{a:g} km {100 * f:.0f} %" for a, f in zip(altitudes, fractions)),
                           transform=panel.transAxes, fontsize=7, va="top")
            if log:
                panel.set_yscale("log")
            panel.set(xlabel="altitude (km)", ylabel=label, title=f"({'abcdefgh'[4 * row + column]}) {vehicle}")
            panel.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    figure.suptitle(f"Actuator savings of shifting masses: {plural(int(data.attrs['samples']), 'sample')} × "
                    f"{plural(float(data.attrs['orbits_per_run']), 'orbit')} per point, realistic profile; "
                    "markers: median, whiskers: largest sample")
    figure.savefig(path, dpi=150)


def table_markdown(data: xr.Dataset) -> str:
    """The docs table: medians (largest in parentheses) per vehicle, altitude and actuator set."""
    lines = ["| vehicle | altitude (km) | actuators | pointing RMS (deg) | dipole RMS (A·m²) | MTQ energy (J) | "
             "wheel peak (% capacity) | unloading events | failed |",
             "|---|---|---|---|---|---|---|---|---|"]
    for vehicle in data.vehicle.values:
        for altitude in data.altitude.values:
            for configuration in CONFIGURATIONS:
                point = data.sel(vehicle=vehicle, altitude=altitude, configuration=configuration)

                def cell(name, scale=1.0, fmt="{:.3g}"):
                    return f"{fmt.format(scale * float(point[name + '_median']))} " \
                           f"({fmt.format(scale * float(point[name + '_max']))})"

                wheeled = configuration.startswith("wheels")
                wheel = cell("wheel_capacity_peak", 100.0) if wheeled else "—"
                events = cell("unloading_events", fmt="{:g}") if wheeled else "— (attitude)"
                lines.append(f"| {vehicle} | {altitude:g} | {CONFIGURATION_LABELS[configuration]} | "
                             f"{cell('pointing_rms')} | {cell('dipole_rms')} | {cell('magnetorquer_energy')} | "
                             f"{wheel} | {events} | {int(point['failed'])} |")
    if "limit_bounded_fraction" in data:
        lines += ["", f"Unloading limit ({data.attrs['limit_orbits']:g} orbits, {int(data.attrs['limit_samples'])} "
                  "samples per point, wheels + mass unloading, no magnetorquers): fraction of the runs whose wheel "
                  "momentum stays bounded (runs); median peak per-wheel momentum of the last third (% of "
                  "capacity).", "",
                  "| vehicle | " + " | ".join(f"{a:g} km" for a in data.altitude.values) + " |",
                  "|---|" + "---|" * data.sizes["altitude"]]
        for vehicle in data.vehicle.values:
            point = data.sel(vehicle=vehicle)
            capacity = float(point.wheel_capacity)
            cells = [f"{100 * float(f):.0f} % of {int(n)} ({100 * float(np.nanmedian(peak)) / capacity:.3g} %)"
                     for f, n, peak in zip(point.limit_bounded_fraction.values, point.limit_runs.values,
                                           point.limit_peak_last.values)]
            lines.append(f"| {vehicle} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``savings.png`` and ``savings.nc`` into ``out_dir``."""
    return write_figure(out_dir, "savings", compute(quick), _plot)


if __name__ == "__main__":  # pragma: no cover - the docs table from a finished study
    import sys

    print(table_markdown(xr.open_dataset(sys.argv[1], engine="h5netcdf")), end="")
