"""Scenario files: the bad-input table (each case → one ScenarioError naming key path and value), defaults and
SI conversion, round trips (to_dict, TOML), hashes, overrides and sweeps, builders, and ``shiftmass check``."""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shiftmass.cli.main import main
from shiftmass.models.aero.panels import PanelBody
from shiftmass.models.aero.sphere import SphereBody
from shiftmass.models.environment.orbit import ascending_node_local_time
from shiftmass.models.mass import RigidHost, SphereHost
from shiftmass.simulation.scenario import (
    ScenarioError,
    build_activity,
    build_aero_body,
    build_mass_system,
    build_orbit,
    build_surface_interaction,
    describe,
    estimated_density,
    load_scenario,
    parse_override_value,
    parse_scenario,
    parse_sweep_values,
    scenario_hash,
    sweep_grid,
    with_overrides,
)
from shiftmass.simulation.scenario.sections import Normal

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.toml"))

SPHERE = {
    "scenario": {"name": "base"},
    "host": {"kind": "sphere", "radius_m": 0.1, "d_p_over_radius": 0.03},
    "masses": [
        {"name": "pitch", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0], "travel_over_radius": [-0.5, 0.5]},
        {"name": "yaw", "mass_fraction": 0.03, "axis": [0.0, 0.0, 1.0], "travel_over_radius": [-0.5, 0.5]},
    ],
    "orbit": {"altitude_km": 300.0},
    "aerodynamics": {"model": "fixed_cd"},
    "controller": {"kind": "quaternion_feedback"},
}

BOX = {
    "scenario": {"name": "cubesat"},
    "host": {"kind": "box", "mass_kg": 4.0, "inertia_kg_m2": [[0.007, 0, 0], [0, 0.04, 0], [0, 0, 0.04]],
             "com_offset_m": [0.0, 0.002, -0.001]},
    "masses": [{"name": "x", "mass_kg": 0.15, "axis": [1.0, 0.0, 0.0], "travel_m": [-0.035, 0.035]}],
    "orbit": {"altitude_km": 300.0},
    "controller": {"kind": "lqr"},
    "driver": {"max_speed_m_s": 0.01, "max_accel_m_s2": 0.001},
}

_MISSING = object()


def variant(base: dict, *changes) -> dict:
    """``base`` with (path, value) changes; a path is a list of keys/indices; value _MISSING deletes."""
    document = copy.deepcopy(base)
    for path, value in changes:
        node = document
        for step in path[:-1]:
            node = node.setdefault(step, {}) if isinstance(step, str) else node[step]
        if value is _MISSING:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return document


def change(*keys_and_value):
    *keys, value = keys_and_value
    return (list(keys), value)


# (case id, document, key path in the message, the offending value as written / a fragment of the reason)
BAD_INPUTS = [
    ("unknown-section", variant(SPHERE, change("hots", {"kind": "box"})), "hots", 'did you mean "host"'),
    ("missing-section-orbit", variant(SPHERE, change("orbit", _MISSING)), "orbit", "missing required section"),
    ("missing-section-masses", variant(SPHERE, change("masses", _MISSING)), "masses", "missing required section"),
    ("section-not-a-table", variant(SPHERE, change("host", "sphere")), "host", '"sphere"'),
    ("masses-not-an-array", variant(SPHERE, change("masses", {"name": "a"})), "masses", '{"name": "a"}'),
    ("masses-empty", variant(SPHERE, change("masses", [])), "masses", "[]"),
    ("missing-name", variant(SPHERE, change("scenario", "name", _MISSING)), "scenario.name", "missing"),
    ("empty-name", variant(SPHERE, change("scenario", "name", " ")), "scenario.name", '" "'),
    ("name-not-string", variant(SPHERE, change("scenario", "name", 7)), "scenario.name", "7"),
    ("host-kind", variant(SPHERE, change("host", "kind", "cylinder")), "host.kind", '"cylinder"'),
    ("host-kind-missing", variant(SPHERE, change("host", "kind", _MISSING)), "host.kind", "missing"),
    ("radius-negative", variant(SPHERE, change("host", "radius_m", -0.1)), "host.radius_m", "-0.1"),
    ("radius-string", variant(SPHERE, change("host", "radius_m", "0.1")), "host.radius_m", '"0.1"'),
    ("radius-infinite", variant(SPHERE, change("host", "radius_m", math.inf)), "host.radius_m", "inf"),
    ("radius-typo", variant(SPHERE, change("host", "raduis_m", 0.1)), "host.raduis_m", 'did you mean "radius_m"'),
    ("kappa-zero", variant(SPHERE, change("host", "kappa", 0)), "host.kappa", "= 0:"),
    ("d-p-and-d-mp", variant(SPHERE, change("host", "d_mp_m", 0.033)), "host.d_mp_m", "0.033"),
    ("d-p-neither", variant(SPHERE, change("host", "d_p_over_radius", _MISSING)), "host", "exactly one of"),
    ("d-p-outside-sphere", variant(SPHERE, change("host", "d_p_over_radius", 0.2)), "host.d_p_over_radius", "0.2"),
    ("d-mp-outside-sphere", variant(SPHERE, change("host", "d_p_over_radius", _MISSING),
                                    change("host", "d_mp_m", -0.15)), "host.d_mp_m", "-0.15"),
    ("box-key-on-sphere", variant(SPHERE, change("host", "size_m", [0.1, 0.1, 0.3])), "host.size_m",
     "[0.1, 0.1, 0.3]"),
    ("box-inertia", variant(BOX, change("host", "inertia_kg_m2", [[1, 0, 0], [0, 1, 0], [0, 0, 3]])),
     "host.inertia_kg_m2", "triangle inequality"),
    ("box-com-outside", variant(BOX, change("host", "com_offset_m", [0.0, 0.06, 0.0])), "host.com_offset_m",
     "[0.0, 0.06, 0.0]"),
    ("box-size-negative", variant(BOX, change("host", "size_m", [0.34, -0.1, 0.1])), "host.size_m",
     "[0.34, -0.1, 0.1]"),
    ("box-driver-limit-missing", variant(BOX, change("driver", "max_speed_m_s", _MISSING)),
     "driver.max_speed_m_s", "missing"),
    ("mass-fraction-range", variant(SPHERE, change("masses", 0, "mass_fraction", 1.5)),
     "masses[0].mass_fraction", "1.5"),
    ("mass-kg-and-fraction", variant(SPHERE, change("masses", 1, "mass_kg", 0.07)), "masses[1].mass_kg", "0.07"),
    ("mass-axis-not-unit", variant(SPHERE, change("masses", 0, "axis", [0, 2, 0])), "masses[0].axis", "[0, 2, 0]"),
    ("mass-axis-2d", variant(SPHERE, change("masses", 0, "axis", [0, 1])), "masses[0].axis", "[0, 1]"),
    ("mass-unknown-key", variant(SPHERE, change("masses", 1, "travel", [-0.01, 0.01])), "masses[1].travel",
     'did you mean "travel_m"'),
    ("travel-outside-sphere", variant(SPHERE, change("masses", 1, "travel_over_radius", [-1.2, 1.2])),
     "masses[1].travel_over_radius", "[-1.2, 1.2]"),
    ("travel-excludes-home", variant(SPHERE, change("masses", 0, "travel_over_radius", [0.1, 0.2])),
     "masses[0].travel_over_radius", "[0.1, 0.2]"),
    ("travel-both-units", variant(SPHERE, change("masses", 0, "travel_m", [-0.05, 0.05])),
     "masses[0].travel_over_radius", "conflicts with masses[0].travel_m = [-0.05, 0.05]"),
    ("home-outside-sphere", variant(SPHERE, change("masses", 0, "home_m", [0.0, 0.2, 0.0])), "masses[0].home_m",
     "[0.0, 0.2, 0.0]"),
    ("travel-outside-box", variant(BOX, change("masses", 0, "travel_m", [-0.2, 0.2])), "masses[0].travel_m",
     "[-0.2, 0.2]"),
    ("travel-over-radius-on-box", variant(BOX, change("masses", 0, "travel_m", _MISSING),
                                          change("masses", 0, "travel_over_radius", [-0.1, 0.1])),
     "masses[0].travel_over_radius", "[-0.1, 0.1]"),
    ("duplicate-mass-name", variant(SPHERE, change("masses", 1, "name", "pitch")), "masses[1].name", '"pitch"'),
    ("altitude-no-sso", variant(SPHERE, change("orbit", "altitude_km", 6500.0)), "orbit.altitude_km", "6500.0"),
    ("altitude-too-low", variant(SPHERE, change("orbit", "altitude_km", 100)), "orbit.altitude_km", "100"),
    ("altitude-missing", variant(SPHERE, change("orbit", "altitude_km", _MISSING)), "orbit.altitude_km", "missing"),
    ("ltan-24", variant(SPHERE, change("orbit", "ltan_h", 24.0)), "orbit.ltan_h", "24.0"),
    ("epoch-text", variant(SPHERE, change("orbit", "epoch", "yesterday")), "orbit.epoch", '"yesterday"'),
    ("duration-both-units", variant(SPHERE, change("orbit", "duration_orbits", 2.0),
                                    change("orbit", "duration_s", 3600.0)), "orbit.duration_s", "3600.0"),
    ("duration-too-short", variant(SPHERE, change("orbit", "duration_s", 30.0)), "orbit.duration_s", "30.0"),
    ("activity-preset", variant(SPHERE, change("environment", "activity", "extreme")), "environment.activity",
     '"extreme"'),
    ("activity-table-missing-ap", variant(SPHERE, change("environment", "activity", {"f107": 150, "f107a": 150})),
     "environment.activity.ap", "missing"),
    ("activity-table-negative", variant(SPHERE, change("environment", "activity",
                                                       {"f107": -1, "f107a": 150, "ap": 4})),
     "environment.activity.f107", "-1"),
    ("wind-model", variant(SPHERE, change("environment", "wind", "hwm07")), "environment.wind", '"hwm07"'),
    ("track-step", variant(SPHERE, change("environment", "track_step_s", 20.0)), "environment.track_step_s", "20.0"),
    ("atmosphere-model", variant(SPHERE, change("environment", "atmosphere", "jb2008")), "environment.atmosphere",
     '"jb2008"'),
    ("accommodation-range", variant(SPHERE, change("aerodynamics", "model", "sentman"),
                                    change("aerodynamics", "accommodation", 1.2)), "aerodynamics.accommodation", "1.2"),
    ("cd-with-sentman", variant(SPHERE, change("aerodynamics", "model", "sentman"),
                                change("aerodynamics", "cd", 2.3)), "aerodynamics.cd", "2.3"),
    ("reemission-law", variant(SPHERE, change("aerodynamics", "model", "sentman"),
                               change("aerodynamics", "law", "maxwell")), "aerodynamics.law", '"maxwell"'),
    ("estimate-density", variant(SPHERE, change("estimate", "density", -1e-11)), "estimate.density", "-1e-11"),
    ("estimate-flow", variant(SPHERE, change("estimate", "flow", "relative")), "estimate.flow", '"relative"'),
    ("controller-missing", variant(SPHERE, change("controller", _MISSING)), "controller", "missing required"),
    ("controller-kind", variant(SPHERE, change("controller", "kind", "mpc")), "controller.kind", '"mpc"'),
    ("phase-margin-90", variant(SPHERE, change("controller", "kind", "pid_yaw"),
                                change("controller", "phase_margin_deg", 90)), "controller.phase_margin_deg", "90"),
    ("lqr-on-sphere", variant(SPHERE, change("controller", "kind", "lqr")), "controller.kind", 'needs host.kind = "box"'),
    ("qf-ideal-roll-on-box", variant(BOX, change("controller", "kind", "quaternion_feedback")),
     "controller.roll_actuator", "ideal roll torquer exists on the sphere plant only"),
    ("pid-on-box", variant(BOX, change("controller", "kind", "pid_yaw")), "controller.kind",
     '1-DOF yaw model of a spherical host'),
    ("pid-with-two-masses", variant(SPHERE, change("controller", "kind", "pid_yaw")), "controller.kind",
     "exactly one mass with axis [0, 1, 0]"),
    ("schedule-without-hysteresis", variant(BOX, change("controller", "schedule_rate_off_deg_s", 0.01)),
     "controller.schedule_rate_off_deg_s", "hysteresis"),
    ("damping-on-pid", variant(SPHERE, change("controller", "kind", "pid_yaw"), change("controller", "damping", 0.7)),
     "controller.damping", "0.7"),
    ("roll-torque-without-actuator", variant(SPHERE, change("controller", "roll_actuator", "none"),
                                             change("controller", "max_roll_torque_nm", 1e-3)),
     "controller.max_roll_torque_nm", "0.001"),
    ("controller-period-vs-dt", variant(SPHERE, change("controller", "rate_hz", 3.0)), "integrator.dt_s",
     "controller period"),
    ("dt-negative", variant(SPHERE, change("integrator", "dt_s", -0.1)), "integrator.dt_s", "-0.1"),
    ("driver-slower-than-controller", variant(SPHERE, change("driver", "rate_hz", 0.5),
                                              change("integrator", "dt_s", 0.5)), "driver.rate_hz", "0.5"),
    ("driver-above-nyquist", variant(SPHERE, change("driver", "natural_frequency_hz", 6.0)),
     "driver.natural_frequency_hz", "6.0"),
    ("outputs-not-multiple", variant(SPHERE, change("outputs", "interval_s", 60.05)), "outputs.interval_s", "60.05"),
    ("samples-zero", variant(SPHERE, change("campaign", "samples", 0)), "campaign.samples", "= 0:"),
    ("samples-float", variant(SPHERE, change("campaign", "samples", 10.5)), "campaign.samples", "10.5"),
    ("samples-bool", variant(SPHERE, change("campaign", "samples", True)), "campaign.samples", "true"),
    ("seed-negative", variant(SPHERE, change("campaign", "seed", -1)), "campaign.seed", "-1"),
    ("storage-format", variant(SPHERE, change("campaign", "format", "hdf5")), "campaign.format", '"hdf5"'),
    ("distribution-name", variant(SPHERE, change("dispersions", "cd", {"distribution": "gaussian", "mean": 2.2,
                                                                       "std": 0.2})),
     "dispersions.cd.distribution", '"gaussian"'),
    ("distribution-std-zero", variant(SPHERE, change("dispersions", "cd", {"distribution": "normal", "mean": 2.2,
                                                                           "std": 0})),
     "dispersions.cd.std", "= 0:"),
    ("distribution-unknown-parameter", variant(SPHERE, change("dispersions", "cd", {"distribution": "normal",
                                                                                    "mean": 2.2, "std": 0.2,
                                                                                    "sd": 0.2})),
     "dispersions.cd.sd", "0.2"),
    ("cd-dispersion-with-sentman", variant(SPHERE, change("aerodynamics", "model", "sentman"),
                                           change("dispersions", "cd", 2.3)), "dispersions.cd", "2.3"),
    ("accommodation-uniform-above-1", variant(SPHERE, change("aerodynamics", "model", "sentman"),
                                              change("dispersions", "accommodation",
                                                     {"distribution": "uniform", "low": 0.8, "high": 1.1})),
     "dispersions.accommodation.high", "1.1"),
    ("accommodation-normal-mean", variant(SPHERE, change("aerodynamics", "model", "sentman"),
                                          change("dispersions", "accommodation",
                                                 {"distribution": "normal", "mean": 1.2, "std": 0.05})),
     "dispersions.accommodation.mean", "1.2"),
    ("uniform-empty", variant(SPHERE, change("dispersions", "epoch_offset_days",
                                             {"distribution": "uniform", "low": 3, "high": 3})),
     "dispersions.epoch_offset_days.high", "3"),
    ("f107-negative", variant(SPHERE, change("dispersions", "f107", -5.0)), "dispersions.f107", "-5.0"),
    ("initial-attitude", variant(SPHERE, change("dispersions", "initial_attitude", "random")),
     "dispersions.initial_attitude", '"random"'),
    ("initial-rate-string", variant(SPHERE, change("dispersions", "initial_rate_deg_s", "0.5")),
     "dispersions.initial_rate_deg_s", '"0.5"'),
    ("dispersion-unknown", variant(SPHERE, change("dispersions", "orbit_phase", 10.0)), "dispersions.orbit_phase",
     'did you mean "orbit_phase_deg"'),
]


def test_bad_input_table_is_large_and_distinct():
    assert len(BAD_INPUTS) >= 30
    assert len({case[0] for case in BAD_INPUTS}) == len(BAD_INPUTS)


@pytest.mark.parametrize("case, document, path, fragment", BAD_INPUTS, ids=[case[0] for case in BAD_INPUTS])
def test_bad_input_names_key_path_and_value(case, document, path, fragment):
    with pytest.raises(ScenarioError) as error:
        parse_scenario(document, source="bad.toml")
    message = str(error.value)
    assert isinstance(error.value, ValueError)
    assert message.startswith("bad.toml: ")
    assert len(error.value.issues) == 1, message
    assert f"{path} = " in message or f"{path}: " in message, message
    assert fragment in message, message


def test_all_problems_of_a_file_are_reported_together():
    document = variant(SPHERE, change("host", "radius_m", -1.0), change("orbit", "ltan_h", 25.0),
                       change("campaign", "seed", -3))
    with pytest.raises(ScenarioError) as error:
        parse_scenario(document)
    assert [issue.path for issue in error.value.issues] == ["host.radius_m", "orbit.ltan_h", "campaign.seed"]
    assert "3 problems" in str(error.value)


def test_allowed_range_is_in_the_message():
    with pytest.raises(ScenarioError, match=r"orbit\.ltan_h = 24\.0: out of range; allowed \[0, 24\)"):
        parse_scenario(variant(SPHERE, change("orbit", "ltan_h", 24.0)))
    with pytest.raises(ScenarioError, match=r"allowed travel along this axis from this home: \[-0\.9995"):
        parse_scenario(variant(SPHERE, change("masses", 1, "travel_over_radius", [-1.2, 1.2])))
    with pytest.raises(ScenarioError, match=r"choose one of \['hwm14', 'corotation'\]"):
        parse_scenario(variant(SPHERE, change("environment", "wind", "hwm07")))


# --------------------------------------------------------------------------------------- valid scenarios
def test_defaults_and_si_conversion():
    scenario = parse_scenario(variant(SPHERE, change("orbit", "argument_of_latitude_deg", 90.0),
                                      change("controller", "kind", "pid_yaw"), change("masses", SPHERE["masses"][:1])))
    resolved = scenario.to_dict()
    assert resolved["host"]["density_kg_m3"] == 500.0 and resolved["host"]["kappa"] == 0.1
    assert resolved["driver"] == {"kind": "pid", "rate_hz": 10.0, "max_speed_m_s": 0.1, "max_accel_m_s2": 0.01,
                                  "natural_frequency_hz": 0.1, "damping": 1.0}
    assert resolved["integrator"]["dt_s"] == pytest.approx(0.1)
    assert resolved["controller"] == {"kind": "pid_yaw", "rate_hz": 1.0, "crossover_factor": 4.0,
                                      "phase_margin_deg": 30.0, "anti_windup": "back_calculation"}
    assert resolved["environment"] == {"atmosphere": "nrlmsise00", "activity": "moderate", "wind": "hwm14",
                                       "track_step_s": 10.0}
    assert scenario.orbit.altitude == 300e3
    assert scenario.orbit.argument_of_latitude == pytest.approx(math.pi / 2)
    assert scenario.orbit.duration == pytest.approx(4 * scenario.orbit.period)
    assert 5400.0 < scenario.orbit.period < 5500.0
    assert scenario.controller.phase_margin == pytest.approx(math.radians(30.0))
    assert scenario.driver.natural_frequency == pytest.approx(2 * math.pi * 0.1)
    assert scenario.environment.activity.f107 == 140.0
    assert scenario.host.d_p == pytest.approx(0.003)
    assert scenario.masses[0].mass == pytest.approx(0.03 * scenario.host.mass)
    assert (scenario.masses[0].s_min, scenario.masses[0].s_max) == pytest.approx((-0.05, 0.05))
    assert scenario.dispersions.cd is None and scenario.dispersions.initial_attitude == "aligned"


def test_quaternion_feedback_defaults_and_sentman_truth():
    scenario = parse_scenario(variant(SPHERE, change("aerodynamics", "model", "sentman")))
    assert scenario.controller.kind == "quaternion_feedback"
    assert (scenario.controller.bandwidth_factor, scenario.controller.damping) == (2.0, 0.7)
    assert scenario.controller.roll_actuator == "ideal" and scenario.controller.max_roll_torque == 1.0
    interaction = scenario.aerodynamics.interaction
    assert interaction.accommodation == 0.9 and interaction.wall_temperature == 300.0
    assert scenario.aerodynamics.cd is None


def test_epoch_offsets_and_toml_datetimes_resolve_to_utc():
    document = tomllib.loads("epoch = 2024-06-21T02:30:00+02:00")
    scenario = parse_scenario(variant(SPHERE, change("orbit", "epoch", document["epoch"])))
    assert scenario.to_dict()["orbit"]["epoch"] == "2024-06-21T00:30:00"
    assert scenario.orbit.epoch == np.datetime64("2024-06-21T00:30:00", "ns")


def test_axis_is_normalised():
    scenario = parse_scenario(variant(SPHERE, change("masses", 0, "axis", [0.0, 0.7071068, 0.7071068])))
    assert np.linalg.norm(scenario.masses[0].axis) == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize("path", EXAMPLES, ids=[path.stem for path in EXAMPLES])
def test_examples_round_trip(path):
    scenario = load_scenario(path)
    again = parse_scenario(scenario.to_dict())
    from_toml = parse_scenario(tomllib.loads(scenario.to_toml()))
    assert again == scenario and from_toml == scenario
    assert scenario_hash(again) == scenario_hash(from_toml) == scenario_hash(scenario)
    assert len(scenario_hash(scenario)) == 64
    assert scenario.name == path.stem
    hash(scenario)


def test_hash_changes_with_any_resolved_value_and_ignores_key_order():
    base = parse_scenario(SPHERE)
    reordered = parse_scenario(dict(reversed(list(copy.deepcopy(SPHERE).items()))))
    assert scenario_hash(reordered) == scenario_hash(base)
    assert scenario_hash(with_overrides(base, {"campaign.seed": 1})) != scenario_hash(base)
    implicit_default = parse_scenario(variant(SPHERE, change("host", "kappa", 0.1)))
    assert scenario_hash(implicit_default) == scenario_hash(base)


def test_paper_examples_follow_the_paper():
    detumble = load_scenario(EXAMPLES[[p.stem for p in EXAMPLES].index("qf_detumble_sphere")])
    assert detumble.host.radius == 0.25 and len(detumble.masses) == 2
    assert detumble.controller.bandwidth_factor == 2.0 and detumble.controller.damping == 0.7
    assert detumble.driver.max_speed == 0.25 and detumble.driver.max_accel == pytest.approx(0.025)
    assert detumble.dispersions.initial_attitude == "uniform_so3"
    assert detumble.dispersions.initial_rate.high == pytest.approx(math.radians(0.5))
    yaw = load_scenario(EXAMPLES[[p.stem for p in EXAMPLES].index("pid_yaw_sphere")])
    assert yaw.controller.kind == "pid_yaw" and yaw.controller.crossover_factor == 4.0
    assert yaw.orbit.ltan_h == 10.5 and yaw.campaign.samples == 100
    assert yaw.dispersions.cd == Normal(2.2, 0.22, 0.0, math.inf)
    quick = load_scenario(EXAMPLES[[p.stem for p in EXAMPLES].index("quick_sphere")])
    assert quick.environment.wind == "corotation" and quick.orbit.duration == pytest.approx(quick.orbit.period)


# -------------------------------------------------------------------------------------- overrides, sweeps
def test_overrides_reach_derived_defaults_and_replace_one_of_partners():
    base = parse_scenario(SPHERE)
    bigger = with_overrides(base, {"host.radius_m": 0.25, "masses[0].mass_kg": 0.2})
    assert bigger.driver.max_speed == 0.25 and bigger.driver.max_accel == pytest.approx(0.025)
    assert bigger.masses[0].mass == 0.2 and "mass_fraction" not in bigger.to_dict()["masses"][0]
    assert bigger.masses[1].s_max == pytest.approx(0.125)
    seconds = with_overrides(base, {"orbit.duration_s": 7200.0})
    assert seconds.orbit.duration == 7200.0 and "duration_orbits" not in seconds.to_dict()["orbit"]
    faster = with_overrides(base, {"driver.rate_hz": 20.0})
    assert faster.integrator.dt == pytest.approx(0.05)
    assert base.driver.max_speed == 0.1  # the original is untouched


def test_overrides_of_inline_table_keys():
    base = parse_scenario(variant(SPHERE, change("dispersions", "cd", {"distribution": "normal", "mean": 2.2,
                                                                       "std": 0.22})))
    wider = with_overrides(base, {"dispersions.cd.std": 0.44, "environment.activity": {"f107": 70.0,
                                                                                       "f107a": 75.0, "ap": 4.0}})
    assert wider.dispersions.cd.std == 0.44
    assert with_overrides(wider, {"environment.activity.ap": 9.0}).environment.activity.ap == 9.0


@pytest.mark.parametrize("overrides, path, fragment", [
    ({"host.radius_m": -1.0}, "host.radius_m", "-1.0"),
    ({"masses[5].mass_kg": 0.1}, "masses[5]", "no such entry"),
    ({"radius": 0.1}, "radius", "not a key path"),
    ({"host..radius_m": 0.1}, "host..radius_m", "not a key path"),
    ({"masses[0]": {}}, "masses[0]", "not a key path"),
    ({"host.size_m[0]": 0.2}, "host.size_m[0]", "not a key path"),
    ({"host.kind.x": 1}, "host.kind", '"sphere"'),
    ({"orbit.altitud_km": 400.0}, "orbit.altitud_km", 'did you mean "altitude_km"'),
])
def test_bad_overrides_name_the_path(overrides, path, fragment):
    with pytest.raises(ScenarioError) as error:
        with_overrides(parse_scenario(SPHERE), overrides)
    assert path in str(error.value) and fragment in str(error.value)


def test_sweep_grid_is_the_cartesian_product_in_order():
    points = sweep_grid(parse_scenario(SPHERE), {"host.radius_m": [0.1, 0.25],
                                                 "masses[0].mass_fraction": [0.01, 0.03, 0.05]})
    assert [overrides for overrides, _ in points] == [
        {"host.radius_m": r, "masses[0].mass_fraction": f} for r in (0.1, 0.25) for f in (0.01, 0.03, 0.05)]
    assert [s.host.radius for _, s in points] == [0.1] * 3 + [0.25] * 3
    assert [s.masses[0].mass / s.host.mass for _, s in points] == pytest.approx([0.01, 0.03, 0.05] * 2)
    assert len({scenario_hash(s) for _, s in points}) == 6
    assert {s.campaign.seed for _, s in points} == {0}
    with pytest.raises(ScenarioError, match="host.radius_m"):
        sweep_grid(parse_scenario(SPHERE), {"host.radius_m": []})


@pytest.mark.parametrize("text, value", [
    ("0.1", 0.1), ("4", 4), ("-3e-2", -0.03), ("true", True), ('"hwm14"', "hwm14"), ("low", "low"),
    ("nrlmsis2.1", "nrlmsis2.1"), ("[0.0, 1.0, 0.0]", [0.0, 1.0, 0.0]),
    ('{distribution = "normal", mean = 2.2, std = 0.22}', {"distribution": "normal", "mean": 2.2, "std": 0.22}),
])
def test_parse_override_value(text, value):
    assert parse_override_value(text) == value


def test_parse_override_value_rejects_broken_syntax():
    with pytest.raises(ValueError, match="not a TOML value"):
        parse_override_value("[0.1, 0.2")


def test_parse_sweep_values_splits_at_top_level_commas():
    assert parse_sweep_values("0.1,0.25") == [0.1, 0.25]
    assert parse_sweep_values("[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]") == [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    assert parse_sweep_values('low,"a,b",{distribution = "uniform", low = 0, high = 1}') == [
        "low", "a,b", {"distribution": "uniform", "low": 0, "high": 1}]


_VALID_OVERRIDES = st.fixed_dictionaries({}, optional={
    "host.radius_m": st.floats(0.05, 0.5),
    "host.d_p_over_radius": st.floats(-0.09, 0.09),
    "host.kappa": st.floats(0.1, 0.5),
    "masses[0].mass_fraction": st.floats(1e-3, 0.2),
    "masses[1].travel_over_radius": st.tuples(st.floats(-0.7, 0.0), st.floats(0.0, 0.7)).map(list),
    "orbit.altitude_km": st.floats(150.0, 1000.0),
    "orbit.ltan_h": st.floats(0.0, 23.99),
    "orbit.duration_orbits": st.floats(0.1, 20.0),
    "environment.activity": st.sampled_from(["low", "moderate", "high"]) | st.fixed_dictionaries(
        {"f107": st.floats(60.0, 300.0), "f107a": st.floats(60.0, 300.0), "ap": st.floats(0.0, 100.0)}),
    "environment.wind": st.sampled_from(["hwm14", "corotation"]),
    "controller.rate_hz": st.sampled_from([0.5, 1.0, 2.0, 5.0]),
    "campaign.seed": st.integers(0, 2**63 - 1),
    "campaign.samples": st.integers(1, 10**6),
    "dispersions.cd": st.floats(0.5, 4.0) | st.builds(
        lambda m, s: {"distribution": "normal", "mean": m, "std": s}, st.floats(1.0, 3.0), st.floats(1e-3, 1.0)),
    "dispersions.initial_attitude": st.sampled_from(["aligned", "uniform_so3"]),
})


@settings(max_examples=60, deadline=None)
@given(_VALID_OVERRIDES)
def test_valid_overrides_round_trip_through_to_dict_and_toml(overrides):
    scenario = with_overrides(parse_scenario(SPHERE), overrides)
    for value_path, value in overrides.items():
        section, _, key = value_path.partition(".")
        table = scenario.to_dict()[section.split("[")[0]]
        if "[" in section:
            table = table[int(section.split("[")[1].rstrip("]"))]
        assert table[key] == (value if not isinstance(value, int) or key in ("seed", "samples") else float(value))
    again = parse_scenario(scenario.to_dict())
    from_toml = parse_scenario(tomllib.loads(scenario.to_toml()))
    assert again == scenario == from_toml
    assert scenario_hash(again) == scenario_hash(scenario) == scenario_hash(from_toml)


# ---------------------------------------------------------------------------------------------- builders
def test_build_mass_system_sphere():
    scenario = parse_scenario(SPHERE)
    system = build_mass_system(scenario)
    assert isinstance(system.host, SphereHost)
    assert system.host.d_mp == pytest.approx(0.003 * 1.1 / 0.1)
    assert system.host.d_c == pytest.approx(0.003)
    assert [m.name for m in system.masses] == ["pitch", "yaw"]
    assert system.masses[1].axis.tolist() == [0.0, 0.0, 1.0]
    assert system.total_mass == pytest.approx(1.06 * system.host.mass)


def test_build_mass_system_and_aero_body_box():
    scenario = parse_scenario(BOX)
    system = build_mass_system(scenario)
    assert isinstance(system.host, RigidHost)
    assert system.host.reference_point.tolist() == [0.0, -0.002, 0.001]
    body = build_aero_body(scenario)
    assert isinstance(body, PanelBody)
    assert body.centroids.mean(axis=0) == pytest.approx([0.0, -0.002, 0.001])
    assert sorted(body.areas) == pytest.approx(sorted([0.01, 0.01, 0.034, 0.034, 0.034, 0.034]))


def test_build_aero_body_sphere_and_surface_interaction():
    scenario = parse_scenario(variant(SPHERE, change("aerodynamics", "model", "sentman")))
    body = build_aero_body(scenario)
    assert isinstance(body, SphereBody) and body.centre == pytest.approx((-0.003, 0.0, 0.0))
    assert build_surface_interaction(scenario).accommodation == 0.9
    assert build_surface_interaction(scenario, 0.85).accommodation == 0.85
    with pytest.raises(ValueError, match="aerodynamics.model"):
        build_surface_interaction(parse_scenario(SPHERE))


def test_build_orbit_and_activity():
    scenario = parse_scenario(variant(SPHERE, change("orbit", "ltan_h", 6.0)))
    orbit = build_orbit(scenario)
    assert orbit.semi_major_axis - 6378137.0 == pytest.approx(300e3)
    assert orbit.epoch == scenario.orbit.epoch
    assert float(ascending_node_local_time(orbit, 0.0)[0]) == pytest.approx(6.0, abs=1e-6)
    shifted = build_orbit(scenario, epoch_offset_s=86400.0 * 10, argument_of_latitude=1.0)
    assert shifted.epoch == scenario.orbit.epoch + np.timedelta64(10, "D")
    assert shifted.argument_of_latitude_at_epoch == 1.0
    assert float(ascending_node_local_time(shifted, 0.0)[0]) == pytest.approx(6.0, abs=1e-6)
    activity = build_activity(scenario, f107=200.0)
    assert (activity.f107, activity.f107a, activity.ap) == (200.0, 140.0, 15.0)


def test_estimated_density():
    fixed = parse_scenario(variant(SPHERE, change("estimate", "density", 2.5e-11)))
    assert estimated_density(fixed) == 2.5e-11
    mean = estimated_density(parse_scenario(SPHERE))
    assert 5e-12 < mean < 1e-10  # moderate activity at 300 km


def test_describe_mentions_the_design():
    text = describe(load_scenario(EXAMPLES[[p.stem for p in EXAMPLES].index("qf_detumble_sphere")]))
    assert "qf_detumble_sphere" in text and "pitch" in text and "R = 0.25 m" in text
    assert "dispersed: cd, initial_rate, initial_attitude" in text


# ------------------------------------------------------------------------------------------ shiftmass check
@pytest.mark.parametrize("path", EXAMPLES, ids=[path.stem for path in EXAMPLES])
def test_check_command_accepts_examples(path, capsys):
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert path.stem in out and "hash" in out


def test_check_command_prints_resolved_toml(capsys):
    path = EXAMPLES[0]
    assert main(["check", str(path), "--resolved"]) == 0
    assert parse_scenario(tomllib.loads(capsys.readouterr().out)) == load_scenario(path)


@pytest.mark.parametrize("text, fragments", [
    ('[scenario]\nname = "x"\n[host]\nkind = "sphere"\nradius_m = -0.1\nd_p_over_radius = 0.03\n'
     '[[masses]]\nname = "a"\nmass_kg = 0.1\naxis = [0, 1, 0]\ntravel_m = [-0.01, 0.01]\n'
     '[orbit]\naltitude_km = 300\n[controller]\nkind = "pid_yaw"\n', ["host.radius_m = -0.1", "(0, ∞)"]),
    ('[scenario]\nname = "x"\n[orbit]\naltitude_km = 300\nltan_h = 24\n',
     ["orbit.ltan_h = 24", "host: missing required section", "controller: missing", "4 problems"]),
    ('[scenario\nname = "x"\n', ["<file>", "not valid TOML"]),
])
def test_check_command_rejects_bad_files(tmp_path, capsys, text, fragments):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["check", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(f"shiftmass check: error: {path}")
    for fragment in fragments:
        assert fragment in captured.err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_check_command_missing_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "absent.toml")]) == 2
    assert "absent.toml" in capsys.readouterr().err
