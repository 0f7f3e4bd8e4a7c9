"""Sphere aerodynamics: quadrature vs closed form, limits, CoP ratio, force/torque, stability, mixtures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shiftmass import aero
from shiftmass.environment import atmosphere
from shiftmass.kernels import sentman
from shiftmass.models.aero import gas, sphere
from shiftmass.models.environment.activity import ACTIVITY_PRESETS
from shiftmass.models.environment.constants import MU_EARTH, R_EARTH

unit_vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 0.1).map(lambda v: np.asarray(v) / np.linalg.norm(v))
SQRT_PI = math.sqrt(math.pi)


def test_quadrature_matches_closed_form():
    errors = [abs(sphere.drag_coefficient_quadrature(s, vr) - sentman.sphere_drag_coefficient(s, vr))
              for s in (0.5, 0.8, 1.0, 1.5, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0)
              for vr in (0.0, 0.05, 0.1, 0.3, math.sqrt(0.5), 1.0)]
    assert max(errors) < 1e-8


def test_public_closed_form_limits():
    assert aero.sentman_sphere_cd(1e6, 0.0) == pytest.approx(2.0, abs=1e-6)
    assert aero.sentman_sphere_cd(1e6, math.sqrt(0.5)) == pytest.approx(2.8355, abs=1e-4)
    np.testing.assert_allclose(aero.sentman_sphere_cd([1.0, 10.0], [[0.0], [0.1]]),
                               [[sentman.sphere_drag_coefficient(1.0, 0.0), sentman.sphere_drag_coefficient(10.0, 0.0)],
                                [sentman.sphere_drag_coefficient(1.0, 0.1), sentman.sphere_drag_coefficient(10.0, 0.1)]])


def test_centre_of_pressure_ratio():
    # hyperthermal limit (closed form of Eq. 30): (4/3 + sqrt(pi) vr/2) / (2 + 2 sqrt(pi) vr/3)
    for vr in (0.0, 0.1, 0.7):
        expected = (4.0 / 3.0 + SQRT_PI * vr / 2.0) / (2.0 + 2.0 * SQRT_PI * vr / 3.0)
        assert sphere.centre_of_pressure_ratio(1e5, vr) == pytest.approx(expected, rel=1e-9)
    # orbital conditions (atomic oxygen, s ~ 7, sigma_a = 0.9, T_w = 300 K): the paper quotes ~0.66
    vr = sentman.reemission_speed_ratio(7700.0, 8.314462618 / 0.016, 300.0, 0.9, sentman.KOPPENWALLNER)
    assert sphere.centre_of_pressure_ratio(7.0, vr) == pytest.approx(0.67, abs=0.01)


@settings(max_examples=10, deadline=None)
@given(unit_vectors, st.floats(1.0, 20.0), st.floats(0.0, 0.8))
def test_surface_integral_of_element_forces(flow_dir, s, vr):
    # Independent path: integrate the local element loads (drag, lift and their points of action) over a
    # Gauss-Legendre grid of the sphere in body axes, for an arbitrary flow direction.
    radius, centre = 0.1, np.array([-0.004, 0.0, 0.0])
    normals, areas, points = sphere.surface_elements(radius, centre, 160, 320)
    force, torque_centre = np.empty(3), np.empty(3)
    sentman.panel_force_torque(flow_dir, normals, areas, points, centre, 1.0, np.array([s]), np.array([vr]),
                               np.array([1.0]), force, torque_centre)
    drag = math.pi * radius**2 * sentman.sphere_drag_coefficient(s, vr)
    np.testing.assert_allclose(force, -drag * flow_dir, atol=1e-12 * drag)  # drag as closed form, no lift
    assert np.linalg.norm(torque_centre) < 1e-12 * drag * radius  # no torque about the centre
    terms = gas.FlowTerms(np.array([s]), np.array([vr]), np.array([1.0]))
    model_force, model_torque = sphere.SphereBody(radius, tuple(centre)).force_torque(flow_dir, 1.0, terms)
    np.testing.assert_allclose(model_force, force, atol=1e-12 * drag)
    np.testing.assert_allclose(model_torque, np.cross(centre, force), atol=1e-12 * drag * radius)  # Eq. (32)


@settings(max_examples=30, deadline=None)
@given(unit_vectors, st.floats(-0.05, 0.05))
def test_sphere_torque_about_centre_is_zero_and_eq32_about_com(flow_dir, d_c):
    host = sphere.SphereBody.host(0.1, d_c)
    terms = gas.FlowTerms(np.array([7.0]), np.array([0.08]), np.array([1.0]))
    force, torque_com = host.force_torque(flow_dir, 2e-4, terms)
    _, torque_centre = host.force_torque(flow_dir, 2e-4, terms, about=host.centre)
    assert np.all(torque_centre == 0.0)
    np.testing.assert_allclose(torque_com, np.cross([-d_c, 0.0, 0.0], force), rtol=1e-15, atol=0.0)


@pytest.mark.parametrize("d_c, restoring", [(0.003, True), (-0.003, False)])
def test_stability_sign_follows_d_p(d_c, restoring):
    # CoM ahead of the centre (d_c = d_p > 0): a small yaw or pitch of the body away from the flow is
    # pushed back (Eq. 34); with the CoM behind the centre it is pushed further.
    host = sphere.SphereBody.host(0.1, d_c)
    terms = gas.FlowTerms(np.array([7.0]), np.array([0.08]), np.array([1.0]))
    angle = 0.01
    yawed = np.array([math.cos(angle), -math.sin(angle), 0.0])  # flow in body axes after body yaw +angle
    pitched = np.array([math.cos(angle), 0.0, math.sin(angle)])  # after body pitch +angle
    assert (host.force_torque(yawed, 1e-3, terms)[1][2] < 0.0) == restoring
    assert (host.force_torque(pitched, 1e-3, terms)[1][1] < 0.0) == restoring


def _orbital_points(alt_km, activity):
    lat, lon = np.meshgrid(np.linspace(-80.0, 80.0, 5), np.linspace(-180.0, 135.0, 8), indexing="ij")
    state = atmosphere("2010-03-20T12:00", alt_km, lat, lon, activity.f107, activity.f107a, activity.ap)
    speed = math.sqrt(MU_EARTH / (R_EARTH + alt_km * 1e3))
    return speed, state


def test_typical_mixture_cd_range():
    values = []
    for activity in ACTIVITY_PRESETS.values():
        for alt_km in (200.0, 350.0, 500.0):
            speed, state = _orbital_points(alt_km, activity)
            for sigma in (0.8, 1.0):
                values.append(aero.sphere_cd(speed, state.temperature, state.number_density, sigma))
    values = np.concatenate([v.ravel() for v in values])
    assert 2.0 < values.min() and values.max() < 2.7


def test_mixture_rules_and_single_species():
    speed, state = _orbital_points(400.0, ACTIVITY_PRESETS["moderate"])
    weighted = aero.sphere_cd(speed, state.temperature, state.number_density, 0.9)
    mean = aero.sphere_cd(speed, state.temperature, state.number_density, 0.9, mixture="mean_molar_mass")
    assert np.all(np.abs(mean / weighted - 1.0) < 5e-3) and np.any(mean != weighted)
    pure_oxygen = np.zeros(9)
    pure_oxygen[gas.SPECIES.index("O")] = 1e14
    s = speed / math.sqrt(2 * 8.314462618 * 1000.0 / 0.0159994)
    vr = sentman.reemission_speed_ratio(speed, 8.314462618 / 0.0159994, 300.0, 0.9, sentman.KOPPENWALLNER)
    assert aero.sphere_cd(speed, 1000.0, pure_oxygen, 0.9) == pytest.approx(sentman.sphere_drag_coefficient(s, vr),
                                                                           rel=1e-6)
    cold_wall = aero.sphere_cd(speed, 1000.0, pure_oxygen, 0.9, wall_temperature=100.0)
    moe = aero.sphere_cd(speed, 1000.0, pure_oxygen, 0.9, law="reflected_temperature")
    assert cold_wall < aero.sphere_cd(speed, 1000.0, pure_oxygen, 0.9) < moe


@pytest.mark.parametrize("kwargs, match", [
    ({"accommodation": 1.2}, r"accommodation = 1\.2: allowed range is \[0, 1\]"),
    ({"accommodation": -0.1}, r"accommodation = -0\.1: allowed range is \[0, 1\]"),
    ({"wall_temperature": 0.0}, r"wall_temperature = 0\.0: must be > 0 K"),
    ({"speed": -7000.0}, r"speed = -7000\.0: must be > 0 m/s"),
    ({"temperature": -5.0}, r"temperature = -5\.0: must be > 0 K"),
    ({"number_densities": [1e14, -1.0] + [0.0] * 7}, r"number_densities\[\d\] = -1\.0: must be >= 0 m\^-3"),
    ({"number_densities": [1e14] * 8}, r"number_densities has shape \(8,\)"),
    ({"law": "specular"}, r"law = 'specular' .*koppenwallner"),
])
def test_sphere_cd_rejects_bad_input(kwargs, match):
    arguments = {"speed": 7700.0, "temperature": 900.0, "number_densities": [1e14] * 9, "accommodation": 0.9}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=match):
        aero.sphere_cd(**arguments)


def test_closed_form_rejects_bad_input():
    with pytest.raises(ValueError, match=r"speed_ratio = 0\.0"):
        aero.sentman_sphere_cd(0.0, 0.1)
    with pytest.raises(ValueError, match=r"vr_over_vinf = -0\.1"):
        aero.sentman_sphere_cd(5.0, -0.1)
