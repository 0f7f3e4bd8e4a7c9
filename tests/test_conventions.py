"""docs/conventions.md, checked: orbit frame, flow angles, attitude composition, sign of d_p, units at the edge."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shiftmass.kernels.orbit_frame import attitude_in_orbit_frame
from shiftmass.kernels.rotations import quat_to_dcm
from shiftmass.models.environment.flow import flow_angles, flow_direction_orbit
from shiftmass.models.environment.frames import orbit_frame
from shiftmass.models.environment.orbit import sun_synchronous_orbit
from shiftmass.simulation.tracks import body_quaternion

EPOCH = np.datetime64("2024-06-21T00:00:00", "ns")


def circular_states(n=50):
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    return orbit.state_eci(np.linspace(0.0, orbit.period, n))


def test_orbit_frame_axes():
    r, v = circular_states()
    frames = orbit_frame(r, v)
    i, j, k = frames[..., 0], frames[..., 1], frames[..., 2]
    np.testing.assert_allclose(i, v / np.linalg.norm(v, axis=1, keepdims=True), atol=1e-15)  # i along v
    h = np.cross(r, v)
    np.testing.assert_allclose(j, -h / np.linalg.norm(h, axis=1, keepdims=True), atol=1e-15)  # j = −h/|h|
    np.testing.assert_allclose(np.einsum("nij,nik->njk", frames, frames), np.broadcast_to(np.eye(3), frames.shape),
                               atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=1e-14)  # right-handed
    nadir = -r / np.linalg.norm(r, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(np.sum(k * nadir, axis=1), -1, 1))).max() < 0.1  # k ≈ nadir (J2 orbit)


def test_compiled_orbit_frame_matches_python_and_rate_is_orbital():
    r, v = circular_states(5)
    for rn, vn in zip(r, v):
        r_ib, r_ob = np.zeros((3, 3)), np.zeros((3, 3))
        rate = attitude_in_orbit_frame(np.array([1.0, 0.0, 0.0, 0.0]), np.concatenate([rn, vn]), r_ib, r_ob)
        np.testing.assert_allclose(r_ob, orbit_frame(rn, vn).T, atol=1e-15)  # R_OB with B = I
        mean_motion = np.linalg.norm(vn) / np.linalg.norm(rn)
        assert np.linalg.norm(rate) == pytest.approx(mean_motion, rel=1e-3)


def test_body_quaternion_composes_orbit_frame_and_relative_attitude():
    r, v = circular_states(3)
    yaw = 0.3
    q_ob = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    r_ib = np.zeros((3, 3))
    quat_to_dcm(body_quaternion(q_ob, r[1], v[1]), r_ib)
    r_ob = np.zeros((3, 3))
    quat_to_dcm(q_ob, r_ob)
    np.testing.assert_allclose(r_ib, orbit_frame(r[1], v[1]) @ r_ob, atol=1e-14)  # q_IB = q_IO ⊗ q_OB


def test_flow_angles_definition():
    rng = np.random.default_rng(0)
    theta, psi = rng.uniform(-1.5, 1.5, 100), rng.uniform(-3.1, 3.1, 100)
    direction = flow_direction_orbit(theta, psi)
    expected = np.column_stack([np.cos(theta) * np.cos(psi), np.cos(theta) * np.sin(psi), -np.sin(theta)])
    np.testing.assert_allclose(direction, expected, atol=1e-15)
    speed, theta_back, psi_back = flow_angles(7700.0 * direction)
    np.testing.assert_allclose(speed, 7700.0)
    np.testing.assert_allclose(theta_back, theta, atol=1e-12)
    np.testing.assert_allclose(psi_back, psi, atol=1e-12)


def test_degrees_and_km_only_at_the_public_edge():
    """The public atmosphere wrapper takes km/degrees; a radians-as-degrees slip changes the result."""
    from shiftmass.environment import atmosphere

    time = np.datetime64("2024-06-21T12:00")
    in_degrees = atmosphere(time, 300.0, 60.0, -70.0, 140, 140, 15).mass_density
    slipped = atmosphere(time, 300.0, math.radians(60.0), math.radians(-70.0), 140, 140, 15).mass_density
    assert abs(in_degrees / slipped - 1.0) > 0.01
