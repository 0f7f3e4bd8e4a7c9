"""Sentman kernels: local coefficients, re-emission laws, sphere closed form, panel force/torque kernel."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from shiftmass.kernels import sentman
from shiftmass.models.aero.panels import PanelBody, box, cubesat_3u

gammas = st.floats(-1.0, 1.0)
fronts = st.floats(0.0, 1.0)
speed_ratios = st.floats(0.1, 50.0)
vrs = st.floats(0.0, 2.0)
unit_vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 0.1).map(lambda v: np.asarray(v) / np.linalg.norm(v))
FAST = settings(max_examples=60, deadline=None)


def _panel(body, flow_dir, about=np.zeros(3), s=7.0, vr=0.1, q=1.0):
    force, torque = np.empty(3), np.empty(3)
    sentman.panel_force_torque(np.asarray(flow_dir, float), body.normals, body.areas, body.centroids,
                               np.asarray(about, float), q, np.array([s]), np.array([vr]), np.array([1.0]),
                               force, torque)
    return force, torque


# --- local coefficients (Eqs. 23-27) -------------------------------------------------------------------

def test_normal_incidence_matches_hand_evaluation():
    s, vr = 3.0, 0.2
    c_d, c_l = sentman.local_drag_lift(0.0, s, vr)
    expected = (math.exp(-9.0) / (3.0 * math.sqrt(math.pi)) + (1.0 + 1.0 / 18.0) * (1.0 + math.erf(3.0))
                + 0.5 * vr * (math.sqrt(math.pi) * (1.0 + math.erf(3.0)) + math.exp(-9.0) / 3.0))
    assert c_d == pytest.approx(expected, rel=1e-14)
    assert c_l == 0.0


@FAST
@given(fronts, speed_ratios, vrs)
def test_front_side_drag_is_positive(gamma, s, vr):
    assert sentman.drag_and_lift_per_sine(gamma, s, vr)[0] >= 0.0


@FAST
@given(gammas, speed_ratios, vrs)
def test_lift_is_nonnegative_and_normal_load_pushes_inward(gamma, s, vr):
    c_d, c_l_per_sine = sentman.drag_and_lift_per_sine(gamma, s, vr)
    # ≥ 0 up to rounding: behind the plate at high s the lift is a difference of nearly equal O(1) terms
    # (hypothesis found −5.8e-20 at γ = −0.127, s = 44.75, v_r = 1)
    assert c_l_per_sine >= -1e-15
    # normal component of dF/(qA) = (C_l/l) gamma - C_d) gamma - C_l/l: pressure never pulls
    assert (c_l_per_sine * gamma - c_d) * gamma - c_l_per_sine <= 1e-12


@pytest.mark.parametrize("gamma", [-0.7, -0.1, 0.0, 0.3, 1.0])
def test_hyperthermal_local_limit(gamma):
    vr = 0.4
    c_d, c_l_per_sine = sentman.drag_and_lift_per_sine(gamma, 1e7, vr)
    front = max(gamma, 0.0)
    assert c_d == pytest.approx(2 * front + front**2 * math.sqrt(math.pi) * vr, abs=1e-6)
    assert c_l_per_sine == pytest.approx(front * math.sqrt(math.pi) * vr, abs=1e-6)


# --- re-emission laws (Eq. 28 and the reflected-temperature form) ---------------------------------------

def test_reemission_laws_limits():
    v, r_g, t_w = 7700.0, 8.314462618 / 0.016, 300.0
    for law in (sentman.KOPPENWALLNER, sentman.REFLECTED_TEMPERATURE):
        assert sentman.reemission_speed_ratio(v, r_g, t_w, 1.0, law) == pytest.approx(math.sqrt(2 * r_g * t_w) / v)
    assert sentman.reemission_speed_ratio(v, r_g, t_w, 0.0, sentman.KOPPENWALLNER) == pytest.approx(math.sqrt(0.5))
    assert sentman.reemission_speed_ratio(v, r_g, t_w, 0.0, sentman.REFLECTED_TEMPERATURE) == pytest.approx(
        math.sqrt(2.0 / 3.0))
    sigma = np.linspace(0.0, 1.0, 11)
    kop = sentman.reemission_speed_ratio_ufunc(v, r_g, t_w, sigma, sentman.KOPPENWALLNER)
    assert np.all(np.diff(kop) < 0.0)  # hotter incident energy than the wall: accommodation cools


# --- sphere closed form ----------------------------------------------------------------------------------

def test_sphere_hyperthermal_limits():
    # sigma = 1, T_w -> 0: no re-emission speed, C_D -> 2
    vr_cold = sentman.reemission_speed_ratio(7700.0, 519.6, 1e-12, 1.0, sentman.KOPPENWALLNER)
    assert sentman.sphere_drag_coefficient(1e6, vr_cold) == pytest.approx(2.0, abs=1e-6)
    # sigma = 0, Koppenwallner: vr = sqrt(1/2), C_D -> 2 + (2 sqrt(pi)/3)/sqrt(2)
    vr_specular_energy = sentman.reemission_speed_ratio(7700.0, 519.6, 300.0, 0.0, sentman.KOPPENWALLNER)
    limit = 2.0 + (2.0 * math.sqrt(math.pi) / 3.0) / math.sqrt(2.0)
    assert limit == pytest.approx(2.8355, abs=1e-4)
    assert sentman.sphere_drag_coefficient(1e6, vr_specular_energy) == pytest.approx(limit, abs=1e-6)


@FAST
@given(st.floats(0.2, 40.0), st.floats(1.01, 2.0), vrs)
def test_sphere_cd_decreases_with_speed_ratio_and_grows_with_reemission(s, factor, vr):
    assert sentman.sphere_drag_coefficient(s * factor, vr) < sentman.sphere_drag_coefficient(s, vr)
    slope = sentman.sphere_drag_coefficient(s, vr + 0.1) - sentman.sphere_drag_coefficient(s, vr)
    assert slope == pytest.approx(0.2 * math.sqrt(math.pi) / 3.0, rel=1e-9)


def test_sphere_ufunc_broadcasts():
    s = np.linspace(1.0, 10.0, 4)[:, None]
    vr = np.array([0.0, 0.1, 0.5])
    out = sentman.sphere_drag_coefficient_ufunc(s, vr)
    assert out.shape == (4, 3)
    assert out[2, 1] == sentman.sphere_drag_coefficient(s[2, 0], vr[1])


# --- panel kernel ---------------------------------------------------------------------------------------

@FAST
@given(unit_vectors, unit_vectors, st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_panel_force_rotates_with_body_and_flow(flow_dir, axis, angle, dx, dy):
    body = box((0.34, 0.2, 0.1), centre=(dx, dy, 0.0))
    rotation = Rotation.from_rotvec(angle * axis).as_matrix()
    turned = PanelBody(areas=body.areas, normals=body.normals @ rotation.T, centroids=body.centroids @ rotation.T)
    force, torque = _panel(body, flow_dir)
    force_r, torque_r = _panel(turned, rotation @ flow_dir)
    np.testing.assert_allclose(force_r, rotation @ force, atol=1e-14)
    np.testing.assert_allclose(torque_r, rotation @ torque, atol=1e-14)


@FAST
@given(unit_vectors, st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
       st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3))
def test_panel_torque_transforms_between_points(flow_dir, o, p):
    body = cubesat_3u(centre=(0.02, -0.01, 0.03))
    o, p = np.asarray(o), np.asarray(p)
    force_o, torque_o = _panel(body, flow_dir, about=o)
    force_p, torque_p = _panel(body, flow_dir, about=p)
    np.testing.assert_array_equal(force_o, force_p)
    np.testing.assert_allclose(torque_p, torque_o + np.cross(o - p, force_o), atol=1e-14)


@FAST
@given(unit_vectors, st.floats(0.5, 30.0), vrs)
def test_box_torque_about_its_centre_vanishes_for_any_flow(flow_dir, s, vr):
    # The flow-wise load of a face is the incident momentum flux (gamma Z + P/sqrt(pi)), whose odd part in
    # gamma is exactly 2 gamma; the re-emission load is normal. Opposite faces of a box then give
    # torques that sum to (volume-weighted i_F) x i_F = 0.
    body = box((0.34, 0.1, 0.2), centre=(0.1, 0.2, -0.3))
    force, torque = _panel(body, flow_dir, about=np.array([0.1, 0.2, -0.3]), s=s, vr=vr)
    assert np.linalg.norm(torque) <= 1e-15 * np.linalg.norm(force) + 1e-18


def test_opposite_faces_share_one_exponential_and_error_function_to_the_bit():
    """The box's opposite faces take their coefficients from one exp and one erf (P even, erf odd): the pair
    kernel equals two separate evaluations bit for bit (2,000 random γ, s, v_r/v), and the panel sum of a box
    (faces in ± pairs) equals the same box with its faces reordered so that no face is followed by its opposite
    (every face evaluated on its own), up to the rounding of the reordered sums, over 500 random flows and a
    3-term mixture."""
    rng = np.random.default_rng(5)
    for _ in range(2000):
        gamma, s, vr = rng.uniform(-1.0, 1.0), rng.uniform(0.1, 40.0), rng.uniform(0.0, 2.0)
        pair = sentman.drag_and_lift_pair(gamma, s, vr)
        assert pair == (*sentman.drag_and_lift_per_sine(gamma, s, vr), *sentman.drag_and_lift_per_sine(-gamma, s, vr))
    body = box((0.34, 0.1, 0.2), centre=(0.01, -0.02, 0.005))
    assert np.array_equal(body.normals[1], -body.normals[0])  # laid out in ± pairs
    unpaired = [0, 2, 4, 1, 3, 5]  # +x, +y, +z, -x, -y, -z: no face followed by its opposite
    speed, vr_ratio, weight = np.array([6.0, 3.5, 9.0]), np.array([0.1, 0.2, 0.05]), np.array([0.7, 0.2, 0.1])
    for _ in range(500):
        flow = rng.normal(size=3)
        flow /= np.linalg.norm(flow)
        loads = []
        for order in (np.arange(6), unpaired):
            force, torque = np.empty(3), np.empty(3)
            sentman.panel_force_torque(flow, np.ascontiguousarray(body.normals[order]), body.areas[order],
                                       np.ascontiguousarray(body.centroids[order]), np.zeros(3), 2.0e-3, speed,
                                       vr_ratio, weight, force, torque)
            loads.append((force, torque))
        # the face order changes the order of the sums (rounding) but not the loads
        np.testing.assert_allclose(loads[0][0], loads[1][0], rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(loads[0][1], loads[1][1], rtol=1e-13, atol=1e-19)
