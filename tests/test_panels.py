"""Convex panel bodies: flat-plate closed forms, cube symmetry, 3U CubeSat, validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import erf

from shiftmass.models.aero.gas import FlowTerms
from shiftmass.models.aero.panels import PanelBody, box, cubesat_3u, flat_plate

SQRT_PI = math.sqrt(math.pi)


def _terms(s, vr):
    return FlowTerms(np.array([s]), np.array([vr]), np.array([1.0]))


def test_one_sided_plate_facing_the_flow():
    s, vr, area, q = 6.0, 0.1, 0.3, 2e-3
    plate = flat_plate(area, normal=(1.0, 0.0, 0.0))
    force, _ = plate.force_torque((1.0, 0.0, 0.0), q, _terms(s, vr))
    # normal incidence: incident pressure + re-emission recoil, Eqs. (23)-(27) with gamma = 1
    z = 1.0 + erf(s)
    expected = math.exp(-s * s) / (SQRT_PI * s) + (1.0 + 0.5 / s**2) * z + 0.5 * vr * (SQRT_PI * z + math.exp(-s * s) / s)
    np.testing.assert_allclose(force, [-q * area * expected, 0.0, 0.0], rtol=1e-14, atol=0.0)


@pytest.mark.parametrize("attack_deg", [90.0, 60.0, 30.0, 10.0, 1.0])
@pytest.mark.parametrize("s, vr", [(1.5, 0.3), (7.0, 0.08), (15.0, 0.7)])
def test_two_sided_plate_matches_schaaf_chambre_closed_form(attack_deg, s, vr):
    # Two-sided plate at angle of attack alpha, diffuse re-emission (Schaaf & Chambre / Sentman):
    #   C_D = 2 exp(-s^2 sin^2 a)/(sqrt(pi) s) + 2 sin a (1 + 1/(2 s^2)) erf(s sin a) + sqrt(pi) sin^2 a vr
    #   C_L = cos a [erf(s sin a)/s^2 + sqrt(pi) sin a vr]
    a = math.radians(attack_deg)
    sin_a, cos_a = math.sin(a), math.cos(a)
    plate = flat_plate(1.0, normal=(sin_a, 0.0, cos_a), two_sided=True)
    force, _ = plate.force_torque((1.0, 0.0, 0.0), 1.0, _terms(s, vr))
    c_d = (2 * math.exp(-(s * sin_a) ** 2) / (SQRT_PI * s) + 2 * sin_a * (1 + 0.5 / s**2) * erf(s * sin_a)
           + SQRT_PI * sin_a**2 * vr)
    c_l = cos_a * (erf(s * sin_a) / s**2 + SQRT_PI * sin_a * vr)
    np.testing.assert_allclose(force, [-c_d, 0.0, -c_l], rtol=1e-12, atol=1e-15)  # lift pushes along -z


def test_cube_with_axial_flow():
    cube = box((0.2, 0.2, 0.2))
    terms = _terms(7.0, 0.08)
    force, torque = cube.force_torque((1.0, 0.0, 0.0), 1.0, terms)
    np.testing.assert_allclose(torque, 0.0, atol=1e-18)
    assert abs(force[1]) < 1e-18 and abs(force[2]) < 1e-18 and force[0] < 0.0
    side_forces = [PanelBody(areas=cube.areas[[i]], normals=cube.normals[[i]], centroids=cube.centroids[[i]])
                   .force_torque((1.0, 0.0, 0.0), 1.0, terms)[0] for i in range(2, 6)]
    # grazing faces (gamma = 0) carry lift C_l = G Z + vr P / 2 = 1/(2 s^2) + vr/(2 s) inwards ...
    grazing_lift = 0.04 * (0.5 / 7.0**2 + 0.5 * 0.08 / 7.0)
    for plus, minus, axis in (side_forces[0:2] + [1], side_forces[2:4] + [2]):  # +y/-y and +z/-z faces
        assert plus[axis] == pytest.approx(-grazing_lift, rel=1e-14)
        np.testing.assert_allclose(plus[1:], -minus[1:], rtol=1e-15)  # ... equal and opposite
        np.testing.assert_allclose(plus[0], minus[0], rtol=1e-15)  # and equal shear drag


def test_cubesat_3u_geometry_and_drag_ordering():
    cubesat = cubesat_3u()
    assert sorted(np.round(cubesat.areas, 6)) == [0.01, 0.01, 0.034, 0.034, 0.034, 0.034]
    np.testing.assert_allclose(cubesat.areas @ cubesat.normals, 0.0, atol=1e-15)  # closed
    terms = _terms(7.0, 0.08)
    end_on = cubesat.force_torque((1.0, 0.0, 0.0), 1.0, terms)[0]
    broadside = cubesat.force_torque((0.0, 1.0, 0.0), 1.0, terms)[0]
    # drag per frontal area is ~2-2.7 and shear on the long sides adds to the end-on drag
    assert 2.0 < -end_on[0] / 0.01 and 2.0 < -broadside[1] / 0.034 < 2.7
    assert -end_on[0] / 0.01 > -broadside[1] / 0.034


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1),
       st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3))
def test_closed_body_force_depends_only_on_flow_direction(direction, shift):
    flow_dir = np.asarray(direction) / np.linalg.norm(direction)
    terms = _terms(5.0, 0.1)
    here = cubesat_3u()
    there = cubesat_3u(centre=shift)
    force_here, torque_here = here.force_torque(flow_dir, 1.0, terms)
    force_there, torque_there = there.force_torque(flow_dir, 1.0, terms, about=shift)
    np.testing.assert_allclose(force_there, force_here, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(torque_there, torque_here, atol=1e-15)


@pytest.mark.parametrize("kwargs, match", [
    ({"areas": [0.0, 1.0]}, r"areas\[0\] = 0\.0 m\^2 is degenerate"),
    ({"areas": [1.0, -2.0]}, r"areas\[1\] = -2\.0 m\^2 is degenerate"),
    ({"normals": [[1.0, 0.0, 0.0], [0.0, 0.0, -1.1]]}, r"normals\[1\] .* norm 1\.1.* unit"),
    ({"centroids": [[0.0, 0.0, 0.0]]}, r"shapes \(n,\), \(n, 3\), \(n, 3\)"),
])
def test_degenerate_panels_are_rejected(kwargs, match):
    faces = {"areas": [1.0, 1.0], "normals": [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
             "centroids": [[0.5, 0.0, 0.0], [0.0, 0.0, -0.5]]}
    faces.update(kwargs)
    with pytest.raises(ValueError, match=match):
        PanelBody(**faces)


def test_non_convex_set_is_rejected():
    # L-shaped prism: two unit cubes side by side along x plus one on top of the first
    faces = [((1.0, 0.0, 0.0), (2.0, 0.5, 0.5), 1.0), ((1.0, 0.0, 0.0), (1.0, 0.5, 1.5), 1.0),  # +x faces
             ((-1.0, 0.0, 0.0), (0.0, 0.5, 1.0), 2.0), ((0.0, 0.0, -1.0), (1.0, 0.5, 0.0), 2.0),
             ((0.0, 0.0, 1.0), (0.5, 0.5, 2.0), 1.0), ((0.0, 0.0, 1.0), (1.5, 0.5, 1.0), 1.0)]
    normals, centroids, areas = (np.array([f[k] for f in faces]) for k in range(3))
    with pytest.raises(ValueError, match=r"not convex: centroid of face \d+ lies .* outside the plane of face \d+"):
        PanelBody(areas=areas, normals=normals, centroids=centroids)
    inward = box((1.0, 1.0, 1.0))
    flipped = inward.normals.copy()
    flipped[0] *= -1.0
    with pytest.raises(ValueError, match="not convex"):
        PanelBody(areas=inward.areas, normals=flipped, centroids=inward.centroids)
