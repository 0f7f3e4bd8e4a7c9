"""Small scenario documents shared by the engine, dispersion and uncertainty-model tests."""

from __future__ import annotations

import copy

from shiftmass.simulation.scenario import parse_scenario

TWO_MASS_SPHERE = {
    "scenario": {"name": "sphere-qf-test"},
    "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
    "masses": [
        {"name": "pitch", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.5, 0.5]},
        {"name": "yaw", "mass_fraction": 0.03, "axis": [0.0, 0.0, 1.0], "travel_over_radius": [-0.5, 0.5]},
    ],
    "orbit": {"altitude_km": 300.0, "duration_s": 600.0},
    "environment": {"wind": "corotation"},
    "aerodynamics": {"model": "fixed_cd"},
    "estimate": {"density": 2e-11},
    "controller": {"kind": "quaternion_feedback", "rate_hz": 1.0},
    "driver": {"rate_hz": 1.0},
    "integrator": {"dt_s": 1.0},
    "outputs": {"interval_s": 60.0},
    "campaign": {"samples": 8, "seed": 11},
}
"""The paper's 10 cm sphere at 300 km with pitch and yaw masses under quaternion feedback (1 Hz, dt = 1 s)."""

PAPER_DISPERSIONS = {
    "cd": {"distribution": "normal", "mean": 2.2, "std": 0.22},
    "epoch_offset_days": {"distribution": "uniform", "low": -30.0, "high": 30.0},
    "orbit_phase_deg": {"distribution": "uniform", "low": 0.0, "high": 360.0},
    "f107": {"distribution": "normal", "mean": 140.0, "std": 30.0},
    "ap": {"distribution": "uniform", "low": 0.0, "high": 50.0},
    "initial_attitude": "uniform_so3",
    "initial_rate_deg_s": {"distribution": "uniform", "low": 0.0, "high": 0.5},
}
"""The dispersions that existed before the uncertainty model (its first eleven variate slots)."""


def document_with(base: dict, dispersions: dict | None = None, **sections) -> dict:
    """A deep copy of ``base`` with ``dispersions`` (if given) and each section's keys updated."""
    document = copy.deepcopy(base)
    if dispersions is not None:
        document["dispersions"] = dispersions
    for name, values in sections.items():
        if isinstance(values, dict):
            document.setdefault(name, {}).update(values)
        else:
            document[name] = values
    return document


def scenario_from(base: dict, dispersions: dict | None = None, **sections):
    """:func:`document_with` parsed into a scenario."""
    return parse_scenario(document_with(base, dispersions, **sections))
