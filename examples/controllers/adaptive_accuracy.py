"""Accuracy of the adaptive law's ρ C_D estimate and its pointing against quaternion feedback with the
mean-density estimate, under the realistic profile (docs/controllers.md, "What it achieves").

For each altitude and sample of ``examples/adaptive_sphere.toml`` (same draws for both controllers): the
estimate at the start and its last-orbit mean over the truth's last-orbit mean, what the law can identify
(I_controller/I_truth, transverse mean: the estimate converges to r × that, tests/test_adaptive.py), and the
RMS attitude error
(roll, pitch, yaw, °) over the last orbit. ``--without`` switches sources of error or disturbance of the profile
off (comma-separated) to see what each does to the estimate: gravity_gradient, solar_pressure, residual_dipole
(the disturbances), sensors (every sensor and driver error zero), com_offset (the host CoM known exactly), wind
(co-rotation only) and density_error (the truth density scale 1), or a single ``[sensors]`` key (e.g.
rate_noise_deg_s) set to zero. ``--per-orbit`` prints, per sample, the
estimate's mean over each orbit over the truth's and over the identifiable factor, and the fraction of the
time some mass is at its travel limit. Every sample is printed, none dropped. Run from the repository root:

    .venv/bin/python examples/controllers/adaptive_accuracy.py [--altitudes 250,350,450] [--samples 4]
        [--orbits 6] [--without residual_dipole] [--without sensors,com_offset,wind --per-orbit]
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np

from shiftmass.simulation.engine import build_sample, prepare, simulate_sample
from shiftmass.simulation.scenario import load_scenario, parse_scenario
from shiftmass.simulation.scenario.schema import SECTIONS

EXAMPLE = Path(__file__).resolve().parents[1] / "adaptive_sphere.toml"
FEEDBACK = {"kind": "quaternion_feedback", "rate_hz": 1.0, "bandwidth_factor": 2.0, "damping": 0.7,
            "roll_actuator": "magnetorquers", "magnetorquer_dipole_am2": 0.2}
"""Quaternion feedback with the same gains, masses and magnetorquers (the mean-density estimate)."""


SENSOR_KEYS = tuple(key.name for key in SECTIONS["sensors"].keys)
"""Every key of ``[sensors]`` (errors and the driver lag): ``--without sensors`` sets them all to zero."""
WITHOUT = ("gravity_gradient", "solar_pressure", "residual_dipole", "sensors", "com_offset", "wind", "density_error")


def documents(altitude_km: float, orbits: float, without: str | None) -> tuple[dict, dict]:
    """The adaptive scenario at ``altitude_km`` and its quaternion-feedback twin, with the comma-separated
    sources of ``without`` switched off (:data:`WITHOUT`)."""
    given = copy.deepcopy(dict(load_scenario(EXAMPLE).given))
    given["orbit"].update(altitude_km=altitude_km, duration_orbits=orbits)
    for source in ([] if without is None else [name.strip() for name in without.split(",")]):
        if source in ("gravity_gradient", "solar_pressure"):
            given.setdefault("disturbances", {})[source] = False
        elif source == "residual_dipole":
            given.setdefault("dispersions", {})["residual_dipole_am2"] = 0.0
        elif source == "sensors":
            given["sensors"] = {key: 0.0 for key in SENSOR_KEYS}
        elif source == "com_offset":
            given.setdefault("dispersions", {})["com_offset_m"] = 0.0
        elif source == "wind":
            given.setdefault("environment", {})["wind"] = "corotation"
        elif source == "density_error":
            given.setdefault("dispersions", {})["density_scale"] = 1.0
        elif source in SENSOR_KEYS:  # one [sensors] key zero, the others as the profile has them
            given.setdefault("sensors", {})[source] = 0.0
        else:
            raise SystemExit(f"--without {source}: expected one or more of {', '.join(WITHOUT)} or a [sensors] key "
                             f"({', '.join(SENSOR_KEYS)}), comma-separated")
    feedback = copy.deepcopy(given)
    feedback["controller"] = dict(FEEDBACK)
    return given, feedback


def last_orbit_rms(data, period: float) -> np.ndarray:
    """RMS of roll, pitch, yaw (°) over the last orbit of a sample's dataset."""
    last = data.time.values >= data.time.values[-1] - period
    return np.degrees(np.sqrt(np.mean(data.euler.values[last] ** 2, axis=0)))


def measure(altitudes, samples: int, orbits: float, without: str | None = None):
    """Rows (altitude km, sample, statuses, start ratio, last-orbit ratio, identifiable factor, adaptive RMS (3),
    feedback RMS (3))."""
    rows = []
    for altitude in altitudes:
        adaptive_doc, feedback_doc = documents(altitude, orbits, without)
        adaptive, feedback = parse_scenario(adaptive_doc), parse_scenario(feedback_doc)
        period = adaptive.orbit.period
        context = prepare(adaptive)
        for index in range(samples):
            data = simulate_sample(adaptive, index, context)
            run = build_sample(adaptive, index, context)
            identifiable = run.controller.identifiable(run.plant.system)
            reference = simulate_sample(feedback, index)
            last = data.time.values >= data.time.values[-1] - period
            estimate, truth = data.rho_cd_estimate.values, data.rho_cd_truth.values
            rows.append((altitude, index, data.attrs["status"], reference.attrs["status"],
                         estimate[0] / truth[last].mean(), estimate[last].mean() / truth[last].mean(),
                         identifiable, last_orbit_rms(data, period), last_orbit_rms(reference, period),
                         per_orbit(data, period), at_travel_limit(data, run.plant.system)))
    return rows


def per_orbit(data, period: float) -> np.ndarray:
    """The estimate's mean over each orbit over the truth's mean over the same orbit (the last one up to the
    last output row)."""
    time, estimate, truth = data.time.values, data.rho_cd_estimate.values, data.rho_cd_truth.values
    orbits = int(np.ceil(time[-1] / period - 1e-3))
    ratios = []
    for orbit in range(orbits):
        inside = (time >= orbit * period) & ((time < (orbit + 1) * period) | (orbit == orbits - 1))
        ratios.append(estimate[inside].mean() / truth[inside].mean())
    return np.array(ratios)


def at_travel_limit(data, system, margin: float = 0.01) -> float:
    """Fraction of the output rows in which some mass is within ``margin`` of its travel range of a limit."""
    travel = data.travel.values
    low = np.array([mass.s_min for mass in system.masses])
    high = np.array([mass.s_max for mass in system.masses])
    span = margin * (high - low)
    return float(np.mean(np.any((travel <= low + span) | (travel >= high - span), axis=1)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--altitudes", default="250,300,350,400,450", help="km, comma-separated")
    parser.add_argument("--samples", type=int, default=4)
    parser.add_argument("--orbits", type=float, default=6.0)
    parser.add_argument("--without", default=None, help="comma-separated: " + ", ".join(WITHOUT)
                        + ", or one [sensors] key: " + ", ".join(SENSOR_KEYS))
    parser.add_argument("--per-orbit", action="store_true", help="per-orbit estimate and time at a travel limit")
    args = parser.parse_args()
    altitudes = [float(a) for a in args.altitudes.split(",")]
    print("| altitude | sample | start | ρ̂ Ĉ_D / ρ C_D | identifiable | adaptive RMS (°) "
          "| quaternion feedback, mean density (°) |")
    print("|---|---|---|---|---|---|---|")
    rows = measure(altitudes, args.samples, args.orbits, args.without)
    for altitude, index, status, status_qf, start, ratio, identifiable, rms, rms_qf, _, _ in rows:
        flag = "" if status == status_qf == 0 else f" (status {status}/{status_qf})"
        print(f"| {altitude:.0f} km | {index} | {start:.2f} | {ratio:.2f}{flag} | {identifiable:.2f} | "
              f"{', '.join(f'{v:.2f}' for v in rms)} | {', '.join(f'{v:.2f}' for v in rms_qf)} |")
    if args.per_orbit:
        print("\n| altitude | sample | per-orbit ρ̂ Ĉ_D / ρ C_D | over identifiable | time at a travel limit |")
        print("|---|---|---|---|---|")
        for altitude, index, *_, identifiable, _, _, ratios, limit in rows:
            print(f"| {altitude:.0f} km | {index} | {', '.join(f'{v:.2f}' for v in ratios)} | "
                  f"{', '.join(f'{v / identifiable:.2f}' for v in ratios)} | {100 * limit:.1f} % |")


if __name__ == "__main__":
    main()
