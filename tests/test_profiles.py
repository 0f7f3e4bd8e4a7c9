"""Uncertainty profiles: a scenario starts from "paper" or "realistic", its own keys win, profile keys that do
not apply are left out, the resolved scenario round-trips, and the generated files follow the table."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from shiftmass.simulation.profiles import PROFILES, profile_toml, table_markdown
from shiftmass.simulation.scenario import ScenarioError, parse_scenario, scenario_hash, with_overrides
from shiftmass.simulation.scenario.sections import LogNormal, Normal

REPO = Path(__file__).resolve().parents[1]
BASE = {
    "scenario": {"name": "profiled", "profile": "realistic"},
    "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
    "masses": [{"name": "y", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.9, 0.9]}],
    "orbit": {"altitude_km": 300.0},
    "controller": {"kind": "pid_yaw"},
}


def document(**changes):
    result = copy.deepcopy(BASE)
    for section, values in changes.items():
        result.setdefault(section, {}).update(values)
    return result


def test_generated_profile_files_and_table_follow_the_profiles():
    for name in PROFILES:
        assert (REPO / "examples" / "profiles" / f"{name}.toml").read_text(encoding="utf-8") == profile_toml(name)
    assert table_markdown() in (REPO / "docs" / "uncertainty.md").read_text(encoding="utf-8")


def test_paper_profile_is_table_1():
    scenario = parse_scenario(document(scenario={"profile": "paper"}))
    assert scenario.dispersions.cd == Normal(2.2, 0.22, 0.0, float("inf"))
    assert scenario.aerodynamics.model == "fixed_cd" and scenario.estimate.cd == 2.2
    assert scenario.sensors.perfect and not scenario.disturbances.gravity_gradient
    assert scenario.dispersions.density_scale is None and scenario.dispersions.com_offset is None


def test_realistic_profile_sets_every_quantity_and_the_files_keys_win():
    scenario = parse_scenario(document())
    d = scenario.dispersions
    assert isinstance(d.density_scale, LogNormal) and isinstance(d.ap, LogNormal)
    for name in ("f107a", "f107_ratio", "wind_scale", "com_offset", "inertia_error", "axis_misalignment",
                 "residual_dipole", "epoch_offset", "orbit_phase", "cd"):
        assert getattr(d, name) is not None and not hasattr(getattr(d, name), "value"), name
    assert d.alternative_atmosphere_fraction == 0.5
    assert scenario.disturbances.gravity_gradient and scenario.disturbances.solar_pressure
    assert not scenario.sensors.perfect and scenario.sensors.driver_lag == 0.5
    own = parse_scenario(document(dispersions={"cd": 2.5}, sensors={"attitude_noise_arcsec": 0.0}))
    assert own.dispersions.cd.value == 2.5 and own.sensors.attitude_noise == 0.0
    assert own.dispersions.wind_scale == d.wind_scale  # the rest of the table still comes from the profile


def test_profile_keys_that_do_not_apply_are_left_out():
    scenario = parse_scenario(document(aerodynamics={"model": "sentman"}))
    assert scenario.dispersions.cd is None and scenario.dispersions.accommodation == Normal(0.9, 0.05, 0.0, 1.0)
    assert "cd" not in scenario.to_dict()["aerodynamics"]


def test_resolved_profiled_scenario_round_trips_and_overrides_keep_the_profile():
    scenario = parse_scenario(document())
    again = parse_scenario(scenario.to_dict())
    assert again == scenario and scenario_hash(again) == scenario_hash(scenario)
    moved = with_overrides(scenario, {"orbit.altitude_km": 400.0})
    assert moved.dispersions == scenario.dispersions and moved.orbit.altitude == 400e3
    paper = with_overrides(scenario, {"scenario.profile": "paper"})
    assert paper.sensors.perfect and paper.dispersions.wind_scale is None


def test_unknown_profile_is_reported_with_its_key():
    with pytest.raises(ScenarioError, match=r"scenario\.profile"):
        parse_scenario(document(scenario={"profile": "optimistic"}))
