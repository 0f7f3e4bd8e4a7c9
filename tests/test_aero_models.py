"""Truth and estimated aerodynamic models, and the small-angle forms of Eqs. (33)-(34)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shiftmass import aero
from shiftmass.environment import atmosphere
from shiftmass.models.aero import small_angle
from shiftmass.models.aero.gas import SurfaceInteraction
from shiftmass.models.aero.models import EstimatedAero, TruthAero
from shiftmass.models.aero.panels import cubesat_3u
from shiftmass.models.aero.sphere import SphereBody
from shiftmass.models.environment.atmosphere import AtmosphereState

STATE = atmosphere("2010-06-21T10:30", 350.0, 30.0, 10.0, 140.0, 140.0, 15.0)
V_REL = np.array([7650.0, 120.0, -40.0])


def test_truth_sphere_is_sentman_mixture_drag_through_the_centre():
    host = SphereBody.host(radius=0.1, com_offset=0.003)
    truth = TruthAero(host, SurfaceInteraction(accommodation=0.9))
    force, torque = truth.force_torque(V_REL, STATE)
    speed = np.linalg.norm(V_REL)
    c_d = aero.sphere_cd(speed, STATE.temperature, STATE.number_density, 0.9)
    drag = 0.5 * STATE.mass_density * speed**2 * math.pi * 0.01 * c_d
    np.testing.assert_allclose(force, -drag * V_REL / speed, rtol=1e-13)
    np.testing.assert_allclose(torque, np.cross([-0.003, 0.0, 0.0], force), rtol=1e-13)  # Eq. (32)
    about = np.array([0.001, 0.02, -0.01])
    np.testing.assert_allclose(truth.force_torque(V_REL, STATE, about=about)[1],
                               torque + np.cross(-about, force), rtol=1e-12, atol=1e-22)


def test_truth_panels_scale_with_density_and_speed_squared():
    truth = TruthAero(cubesat_3u(centre=(-0.01, 0.0, 0.0)), SurfaceInteraction(accommodation=0.9))
    force, torque = truth.force_torque(V_REL, STATE)
    dense = dataclasses.replace(STATE, mass_density=2.0 * STATE.mass_density)
    np.testing.assert_allclose(truth.force_torque(V_REL, dense)[0], 2.0 * force, rtol=1e-14)
    assert force[0] < 0.0 and np.linalg.norm(torque) > 0.0
    # end-on drag per frontal area of the 3U box ~ C_D of a long body (> sphere's, shear on the sides)
    c_d_end_on = -force[0] / (0.5 * STATE.mass_density * 7650.0**2 * 0.01)
    assert 2.5 < c_d_end_on < 4.5


def test_estimate_uses_nominal_cd_mean_density_and_inertial_velocity():
    host = SphereBody.host(radius=0.1, com_offset=0.003)
    estimate = EstimatedAero.for_sphere(host, mean_density=3e-12)
    v_inertial = np.array([7660.0, 0.0, 0.0])
    force, torque = estimate.force_torque(v_inertial)
    drag = 0.5 * 3e-12 * 7660.0**2 * math.pi * 0.01 * 2.2
    np.testing.assert_allclose(force, [-drag, 0.0, 0.0], rtol=1e-15)
    np.testing.assert_allclose(torque, 0.0, atol=1e-30)
    assert estimate.com_offset == 0.003
    with pytest.raises(dataclasses.FrozenInstanceError):
        estimate.mean_density = 1e-11


def _full_forms(drag, d_c, angles):
    roll, pitch, yaw, flow_pitch, flow_yaw = angles
    r_ob = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()  # R_z(psi) R_y(theta) R_x(phi)
    r_of = Rotation.from_euler("ZY", [flow_yaw, flow_pitch]).as_matrix()
    i_flow = (r_ob.T @ r_of)[:, 0]  # R_BF [1, 0, 0]
    force = -drag * i_flow  # Eq. (29)
    return force, np.cross([-d_c, 0.0, 0.0], force)  # Eq. (32)


def test_small_angle_forms_converge_quadratically():
    drag, d_c = 3e-6, 0.003
    direction = np.array([0.6, -0.9, 0.5, 0.8, -0.7])
    amplitudes = np.logspace(-1, -3, 9)
    force_errors, torque_errors = [], []
    for amplitude in amplitudes:
        angles = amplitude * direction
        full_force, full_torque = _full_forms(drag, d_c, angles)
        _, theta_rel, psi_rel = small_angle.relative_flow_angles(*angles)
        force_errors.append(np.linalg.norm(small_angle.force(drag, theta_rel, psi_rel) - full_force) / drag)
        torque_errors.append(np.linalg.norm(small_angle.torque(drag, d_c, theta_rel, psi_rel) - full_torque)
                             / (drag * d_c))
    for errors in (force_errors, torque_errors):
        slope = np.polyfit(np.log(amplitudes), np.log(errors), 1)[0]
        assert slope == pytest.approx(2.0, abs=0.05)
        assert np.max(np.asarray(errors) / amplitudes**2) < 3.0  # second-order terms of O(1) size


def test_small_angle_torque_is_restoring_for_positive_d_p():
    estimate = EstimatedAero.for_sphere(SphereBody.host(0.1, 0.003), mean_density=3e-12)
    # body yawed and pitched by +0.01 rad against a flow along the orbit velocity
    _, theta_rel, psi_rel = small_angle.relative_flow_angles(0.0, 0.01, 0.01, 0.0, 0.0)
    force, torque = estimate.small_angle_force_torque(7660.0, theta_rel, psi_rel)
    assert torque[1] < 0.0 and torque[2] < 0.0 and torque[0] == 0.0
    assert force[0] == pytest.approx(-estimate.drag(7660.0))


@pytest.mark.parametrize("build, match", [
    (lambda: EstimatedAero(mean_density=-1e-12, reference_area=0.03, centre_of_pressure=(0, 0, 0)),
     r"mean_density = -1e-12: must be > 0 kg/m\^3"),
    (lambda: EstimatedAero(mean_density=1e-12, reference_area=0.0, centre_of_pressure=(0, 0, 0)),
     r"reference_area = 0\.0: must be > 0 m\^2"),
    (lambda: EstimatedAero(mean_density=1e-12, reference_area=0.03, centre_of_pressure=(0, 0)),
     r"centre_of_pressure = \(0, 0\)"),
    (lambda: SurfaceInteraction(accommodation=1.5), r"accommodation = 1\.5: allowed range is \[0, 1\]"),
    (lambda: SurfaceInteraction(accommodation=0.9, wall_temperature=-3.0), r"wall_temperature = -3\.0: must be > 0 K"),
    (lambda: SurfaceInteraction(accommodation=0.9, mixture="median"), r"mixture = 'median'"),
    (lambda: SphereBody(radius=0.0), r"radius = 0\.0: must be > 0 m"),
    (lambda: TruthAero(body="sphere", interaction=SurfaceInteraction(0.9)), r"body = 'sphere'"),
])
def test_model_construction_rejects_bad_input(build, match):
    with pytest.raises(ValueError, match=match):
        build()


def test_truth_rejects_bad_state():
    truth = TruthAero(SphereBody(0.1), SurfaceInteraction(accommodation=0.9))
    with pytest.raises(ValueError, match=r"\|v_rel_body\| = 0\.0: must be > 0 m/s"):
        truth.force_torque([0.0, 0.0, 0.0], STATE)
    negative = AtmosphereState(mass_density=np.float64(-1e-12), temperature=STATE.temperature,
                               number_density=STATE.number_density)
    with pytest.raises(ValueError, match=r"mass_density = -1e-12: must be >= 0 kg/m\^3"):
        truth.force_torque(V_REL, negative)
    cold = dataclasses.replace(STATE, temperature=np.float64(-10.0))
    with pytest.raises(ValueError, match=r"temperature = -10\.0: must be > 0 K"):
        truth.force_torque(V_REL, cold)
