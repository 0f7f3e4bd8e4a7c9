"""The uncertainty model's new dispersions: fixed variate slots after the original eleven (existing draws
bit-identical, common random numbers across the release), each quantity moving only itself, and each
reaching the plant (checked at t = 0 against a direct evaluation) while the controller keeps its estimate."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from shiftmass.models.environment.activity import SolarActivity
from shiftmass.models.environment.track import evaluate_environment
from shiftmass.kernels.rotations import quat_to_dcm
from shiftmass.simulation.dispersions import DRAW_SLOTS, draw_sample, uniform_direction, uniform_quaternion
from shiftmass.simulation.engine import build_sample, simulate_sample, stretched_inertia
from shiftmass.simulation.plants import aerodynamic_force_eci
from shiftmass.simulation.scenario import ScenarioError, build_mass_system, build_orbit, parse_scenario
from shiftmass.simulation.scenario.sections import LogNormal, Normal, Uniform
from shiftmass.simulation.tracks import body_quaternion
from scenario_support import PAPER_DISPERSIONS as ORIGINAL, TWO_MASS_SPHERE, document_with, scenario_from

BASE = document_with(TWO_MASS_SPHERE, scenario={"name": "uncertainty"}, orbit={"duration_s": 120.0},
                     environment={"wind": "hwm14"})



NEW = {
    "density_scale": {"distribution": "lognormal", "median": 1.0, "sigma": 0.15},
    "alternative_atmosphere_fraction": 0.5,
    "f107a": {"distribution": "uniform", "low": 80.0, "high": 200.0},
    "wind_scale": {"distribution": "uniform", "low": 0.5, "high": 1.5},
    "com_offset_m": {"distribution": "normal", "mean": 0.0, "std": 1e-3},
    "inertia_error": {"distribution": "normal", "mean": 0.0, "std": 0.05},
    "axis_misalignment_deg": {"distribution": "uniform", "low": 0.0, "high": 2.0},
    "residual_dipole_am2": {"distribution": "normal", "mean": 0.0, "std": 1e-3},
}

# the SampleDraw fields each dispersion key may move
FIELDS = {"density_scale": {"density_scale"}, "alternative_atmosphere_fraction": {"atmosphere"},
          "f107a": {"f107a"}, "wind_scale": {"wind_scale"}, "com_offset_m": {"com_offset_m"},
          "inertia_error": {"inertia_error"}, "axis_misalignment_deg": {"axis_misalignment"},
          "residual_dipole_am2": {"residual_dipole_am2"}, "f107_ratio": {"f107"}}


def scenario_with(dispersions=None, **sections):
    return scenario_from(BASE, dispersions or {}, **sections)


def test_existing_draws_are_bit_identical_to_the_eleven_slot_layout():
    """The original quantities are the same functions of the same first eleven variates as before the
    release (recomputed here from an 11-variate generator), whatever the new dispersions."""
    for dispersions in (ORIGINAL, {**ORIGINAL, **NEW}):
        scenario = scenario_with(dispersions)
        for index in range(6):
            u = np.random.default_rng(np.random.SeedSequence(11, spawn_key=(index,))).random(11)
            draw = draw_sample(scenario, index)
            assert draw.cd == Normal(2.2, 0.22, 0.0, math.inf).quantile(u[0])
            assert draw.epoch_offset_s == Uniform(-30.0 * 86400.0, 30.0 * 86400.0).quantile(u[1])
            assert draw.argument_of_latitude_rad == Uniform(0.0, 2.0 * math.pi).quantile(u[2])
            assert draw.ap == Uniform(0.0, 50.0).quantile(u[4])
            assert draw.q_OB == uniform_quaternion(*u[5:8])
            magnitude = Uniform(0.0, math.radians(0.5)).quantile(u[8])
            assert draw.initial_rate_rad_s == tuple(magnitude * c for c in uniform_direction(u[9], u[10]))
            if "f107a" not in dispersions:
                assert draw.f107 == Normal(140.0, 30.0, 0.0, 500.0).quantile(u[3])
    assert DRAW_SLOTS == 40


@pytest.mark.parametrize("key", sorted(FIELDS))
def test_each_new_dispersion_moves_only_its_quantity(key):
    value = NEW.get(key, {"distribution": "normal", "mean": 1.0, "std": 0.1})
    others = {k: v for k, v in {**ORIGINAL, **NEW}.items() if k != key}
    if key == "f107_ratio":
        others.pop("f107")
    before = scenario_with(others)
    after = scenario_with({**others, key: value})
    moved = set()
    for index in range(12):
        a, b = draw_sample(before, index), draw_sample(after, index)
        for field in dataclasses.fields(a):
            if getattr(a, field.name) != getattr(b, field.name):
                moved.add(field.name)
    assert moved == FIELDS[key]


def test_f107_drawn_jointly_with_f107a_and_storms_as_an_ap_tail():
    scenario = scenario_with({"f107a": {"distribution": "uniform", "low": 70.0, "high": 200.0},
                              "f107_ratio": {"distribution": "normal", "mean": 1.0, "std": 0.1},
                              "ap": {"distribution": "lognormal", "median": 7.0, "sigma": 0.9}})
    draws = [draw_sample(scenario, i) for i in range(2000)]
    f107a = np.array([d.f107a for d in draws])
    ratio = np.array([d.f107 for d in draws]) / f107a
    assert np.corrcoef(f107a, ratio * f107a)[0, 1] > 0.9  # jointly drawn: the daily flux follows the mean
    assert ratio.std() == pytest.approx(0.1, rel=0.1)
    ap = np.array([d.ap for d in draws])
    assert np.median(ap) == pytest.approx(7.0, rel=0.1)
    assert (ap > 50.0).mean() == pytest.approx(1.0 - 0.5 * math.erfc(-math.log(50.0 / 7.0) / 0.9 / math.sqrt(2)),
                                               abs=0.01)  # the storm tail of the log-normal
    with pytest.raises(ScenarioError, match="f107_ratio"):
        scenario_with({"f107": 150.0, "f107_ratio": 1.1})


def test_lognormal_quantiles_match_scipy():
    from scipy import stats

    u = np.linspace(0.001, 0.999, 200)
    np.testing.assert_allclose([LogNormal(7.0, 0.9).quantile(p) for p in u], stats.lognorm(0.9, scale=7.0).ppf(u),
                               rtol=1e-10)


def _t0_torque(scenario, draw, *, atmosphere="nrlmsise00", density_scale=1.0, wind_scale=1.0, centre=None):
    """Aerodynamic torque about the host CoM at t = 0 from a direct environment evaluation."""
    orbit = build_orbit(scenario, draw.epoch_offset_s, draw.argument_of_latitude_rad)
    activity = SolarActivity(draw.f107, draw.f107a, draw.ap)
    samples = evaluate_environment(orbit, np.array([0.0]), activity, "hwm14", atmosphere)
    air = samples.air_velocity_eci + (wind_scale - 1.0) * samples.wind_eci
    samples = dataclasses.replace(samples, density=samples.density * density_scale, air_velocity_eci=air)
    force = aerodynamic_force_eci(samples, math.pi * 0.1**2, draw.cd)[0]
    r_ib = np.zeros((3, 3))
    quat_to_dcm(body_quaternion(draw.q_OB, samples.r_eci[0], samples.v_eci[0]), r_ib)
    centre = scenario.host.centre if centre is None else centre
    return np.cross(centre, r_ib.T @ force)


@pytest.mark.parametrize("key, expect", [
    ("density_scale", lambda s, d: _t0_torque(s, d, density_scale=d.density_scale)),
    ("alternative_atmosphere_fraction", lambda s, d: _t0_torque(s, d, atmosphere=d.atmosphere)),
    ("f107a", lambda s, d: _t0_torque(s, d)),
    ("wind_scale", lambda s, d: _t0_torque(s, d, wind_scale=d.wind_scale)),
    ("com_offset_m", lambda s, d: _t0_torque(s, d, centre=s.host.centre - np.array(d.com_offset_m))),
])
def test_environment_and_com_dispersions_reach_the_plant_at_t0(key, expect):
    scenario = scenario_with({key: NEW[key]})
    nominal = scenario_with({})
    for index in (1, 2, 5):
        draw = draw_sample(scenario, index)
        if key == "alternative_atmosphere_fraction" and draw.atmosphere == "nrlmsise00":
            continue
        data = simulate_sample(scenario, index)
        expected = expect(scenario, draw)
        np.testing.assert_allclose(data.aero_torque.values[0], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
        reference = simulate_sample(nominal, index).aero_torque.values[0]
        assert not np.allclose(data.aero_torque.values[0], reference, rtol=1e-6, atol=0)
        # the controller keeps what it assumes: its parameters are those of the nominal sample
        ours, theirs = build_sample(scenario, index).controller, build_sample(nominal, index).controller
        for a, b in zip(ours.parameters()[:11], theirs.parameters()[:11]):
            np.testing.assert_array_equal(a, b)


def test_mass_model_dispersions_reach_the_plant_and_move_only_themselves():
    nominal = build_mass_system(scenario_with({}))
    for key in ("com_offset_m", "inertia_error", "axis_misalignment_deg", "residual_dipole_am2"):
        scenario = scenario_with({key: NEW[key]})
        draw = draw_sample(scenario, 3)
        run = build_sample(scenario, 3)
        truth = run.plant.system
        offset = np.array(draw.com_offset_m)
        # the stretched body (closed form checked on boxes below)
        expected = stretched_inertia(nominal.host.inertia, draw.inertia_error)
        np.testing.assert_allclose(truth.host.inertia, expected, rtol=1e-14, atol=1e-14 * expected.max())
        if key == "inertia_error":
            assert not np.allclose(truth.host.inertia, nominal.host.inertia, rtol=1e-3)
        np.testing.assert_allclose(truth.host.reference_point, nominal.host.reference_point - offset, atol=1e-15)
        for n, (mass, reference) in enumerate(zip(truth.masses, nominal.masses)):
            np.testing.assert_allclose(mass.home, reference.home - offset, atol=1e-15)
            tilt = draw.axis_misalignment[n][0] if draw.axis_misalignment else 0.0
            assert math.acos(min(1.0, float(mass.axis @ reference.axis))) == pytest.approx(tilt, abs=1e-7)
        np.testing.assert_allclose(run.plant.disturbances.residual_dipole, draw.residual_dipole_am2)
        assert any(np.any(np.asarray(getattr(draw, f)) != 0) for f in FIELDS[key])
        # the controller designs with the nominal system (inertia, sphere centre, allocation, ...)
        for a, b in zip(run.controller.parameters()[:11], build_sample(scenario_with({}), 3).controller.parameters()[:11]):
            np.testing.assert_array_equal(a, b)


def test_misaligned_rail_on_the_one_dof_plant():
    """The yaw plant uses the in-plane rail direction: Eq. (35) with x = x0 + s a_x."""
    document = copy.deepcopy(BASE)
    document["masses"] = [{"name": "y", "mass_fraction": 0.03, "axis": [0.0, 1.0, 0.0],
                           "travel_over_radius": [-0.5, 0.5]}]
    document["controller"] = {"kind": "pid_yaw", "rate_hz": 1.0}
    document["dispersions"] = {"axis_misalignment_deg": 5.0}
    run = build_sample(parse_scenario(document), 0)
    axis = run.plant.system.masses[0].axis
    assert math.degrees(math.acos(axis[1])) == pytest.approx(5.0, rel=1e-9)
    assert run.simulate().status == 0


def test_inertia_error_stretches_a_box_into_the_box_of_stretched_sides():
    """The truth inertia of a uniform box with an inertia error equals the closed-form inertia of the box whose
    sides are √(1 + e_i) longer, and draws that would break the triangle inequality by scaling I stay physical."""
    def box(mass, sides):
        x, y, z = np.square(sides)
        return mass / 12.0 * np.diag([y + z, x + z, x + y])

    rng = np.random.default_rng(4)
    for _ in range(200):
        sides, e = rng.uniform(0.01, 0.4, 3), rng.uniform(-0.5, 0.5, 3)
        np.testing.assert_allclose(stretched_inertia(box(2.0, sides), e), box(2.0, sides * np.sqrt(1.0 + e)),
                                   rtol=1e-13, atol=1e-16)
    thin = box(1.0, [0.3, 0.2, 1e-4])  # a plate: I_zz ≈ I_xx + I_yy
    e = np.array([-0.05, -0.05, 0.05])
    old = np.diag(1.0 + e) @ thin
    assert old[2, 2] > old[0, 0] + old[1, 1]  # scaling I itself describes no body
    moments = np.linalg.eigvalsh(stretched_inertia(thin, e))
    assert moments[2] <= moments[0] + moments[1] * (1.0 + 1e-12)
