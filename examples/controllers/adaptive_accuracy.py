"""Accuracy of the adaptive law's ρ C_D estimate and its pointing against quaternion feedback with the
mean-density estimate, under the realistic profile (docs/controllers.md, "What it achieves").

For each altitude and sample of ``examples/adaptive_sphere.toml`` (same draws for both controllers): the
estimate at the start and its last-orbit mean over the truth's last-orbit mean, what the law can identify
(I_controller/I_truth, transverse mean: the estimate converges to r × that, tests/test_adaptive.py), and the
RMS attitude error
(roll, pitch, yaw, °) over the last orbit. ``--without`` switches one disturbance of the profile off to see
what it does to the estimate (gravity_gradient, solar_pressure, residual_dipole). Every sample is printed,
none dropped. Run from the repository root:

    .venv/bin/python examples/controllers/adaptive_accuracy.py [--altitudes 250,350,450] [--samples 4]
        [--orbits 6] [--without residual_dipole]
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np

from shiftmass.simulation.engine import build_sample, prepare, simulate_sample
from shiftmass.simulation.scenario import load_scenario, parse_scenario

EXAMPLE = Path(__file__).resolve().parents[1] / "adaptive_sphere.toml"
FEEDBACK = {"kind": "quaternion_feedback", "rate_hz": 1.0, "bandwidth_factor": 2.0, "damping": 0.7,
            "roll_actuator": "magnetorquers", "magnetorquer_dipole_am2": 0.2}
"""Quaternion feedback with the same gains, masses and magnetorquers (the mean-density estimate)."""


def documents(altitude_km: float, orbits: float, without: str | None) -> tuple[dict, dict]:
    """The adaptive scenario at ``altitude_km`` and its quaternion-feedback twin."""
    given = copy.deepcopy(dict(load_scenario(EXAMPLE).given))
    given["orbit"].update(altitude_km=altitude_km, duration_orbits=orbits)
    if without in ("gravity_gradient", "solar_pressure"):
        given.setdefault("disturbances", {})[without] = False
    elif without == "residual_dipole":
        given.setdefault("dispersions", {})["residual_dipole_am2"] = 0.0
    elif without is not None:
        raise SystemExit(f"--without {without}: expected gravity_gradient, solar_pressure or residual_dipole")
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
                         identifiable, last_orbit_rms(data, period), last_orbit_rms(reference, period)))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--altitudes", default="250,300,350,400,450", help="km, comma-separated")
    parser.add_argument("--samples", type=int, default=4)
    parser.add_argument("--orbits", type=float, default=6.0)
    parser.add_argument("--without", default=None)
    args = parser.parse_args()
    altitudes = [float(a) for a in args.altitudes.split(",")]
    print("| altitude | sample | start | ρ̂ Ĉ_D / ρ C_D | identifiable | adaptive RMS (°) "
          "| quaternion feedback, mean density (°) |")
    print("|---|---|---|---|---|---|---|")
    for altitude, index, status, status_qf, start, ratio, identifiable, rms, rms_qf in measure(altitudes, args.samples,
                                                                                args.orbits, args.without):
        flag = "" if status == status_qf == 0 else f" (status {status}/{status_qf})"
        print(f"| {altitude:.0f} km | {index} | {start:.2f} | {ratio:.2f}{flag} | {identifiable:.2f} | "
              f"{', '.join(f'{v:.2f}' for v in rms)} | {', '.join(f'{v:.2f}' for v in rms_qf)} |")


if __name__ == "__main__":
    main()
