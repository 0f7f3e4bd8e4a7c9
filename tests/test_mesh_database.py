"""Mesh aerodynamic database: interpolation error vs direct evaluation, exact accommodation / mixture
handling through the vr-linearity, netCDF round trip."""

from __future__ import annotations

import numpy as np
import pytest

from shiftmass.models.aero import mesh_database as mdb
from shiftmass.models.aero.mesh_examples import six_u_with_panels

S_O, VR_O = 7.9, 0.234  # atomic oxygen at ~950 K, 7.7 km/s, sigma = 0.9, T_w = 300 K


@pytest.fixture(scope="module")
def example():
    mesh = six_u_with_panels()
    return mesh, mdb.build(mesh, step_deg=5.0)


def _random_directions(n, seed):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1)[:, None]


def _errors(mesh, db, directions, shadowing=None, s=S_O, vr=VR_O):
    n_g = len(mesh.materials)
    force_err, torque_err, torques = [], [], []
    for d in directions:
        f_db, t_db = db.loads(d, 1.0, [s], [1.0], [[vr]])
        f, t = mesh.force_torque_groups(d, 1.0, [s], np.full((n_g, 1), vr), [1.0], shadowing=shadowing)
        force_err.append(np.linalg.norm(f_db - f) / np.linalg.norm(f))
        torque_err.append(np.linalg.norm(t_db - t))
        torques.append(np.linalg.norm(t))
    return np.array(force_err), np.array(torque_err) / max(torques)


def test_smooth_loads_interpolate_to_1e3_on_a_5_deg_grid():
    # without shadowing the loads are smooth (C-infinity) in the flow direction: the bicubic error is
    # O(h^4); measured max 1.9e-4 (force) and 1.6e-4 (torque) at 300 random angles
    mesh = six_u_with_panels()
    object.__setattr__(mesh, "convex", True)  # tabulate the unshadowed loads
    db = mdb.build(mesh, step_deg=5.0)
    force, torque = _errors(mesh, db, _random_directions(200, 1), shadowing=False)
    assert force.max() <= 1e-3 and torque.max() <= 1e-3


def test_shadowed_database_error_vs_direct_evaluation(example):
    mesh, db = example
    force, torque = _errors(mesh, db, _random_directions(200, 2))
    print(f"5 deg grid, shadowed: force rel. error median {np.median(force):.2e}, 95% {np.quantile(force, 0.95):.2e}, "
          f"max {force.max():.2e}; torque / max torque median {np.median(torque):.2e}, "
          f"95% {np.quantile(torque, 0.95):.2e}, max {torque.max():.2e}")
    # Stated error (5 deg grid, 256 px): median <= 1e-3 on force and torque. It is NOT <= 1e-3 at every
    # angle: the shadowed loads are only C^0 where a shadow edge sweeps onto a facet parallel to one of its
    # edges (one panel hiding the other seen side-on, the far panel vanishing behind the bus near
    # b = +-90 deg), where the spline error is first order in the step (measured max 1.8e-2 at 5 deg,
    # 3.8e-3 at 2.5 deg), and the direct evaluation itself carries the pixel noise of the lit areas
    # (~ shadow-edge length x pixel, ~3e-3 of a panel's area at 256 px).
    assert np.median(force) <= 1e-3 and np.median(torque) <= 1e-3
    assert np.quantile(force, 0.9) <= 2e-3 and np.quantile(torque, 0.9) <= 2e-3
    assert force.max() <= 3e-2 and torque.max() <= 3e-2


def test_accommodation_wall_temperature_and_mixtures_are_exact_through_vr(example):
    mesh, db = example
    n_g = len(mesh.materials)
    # three species with their own speed ratios, re-emission ratios and mass fractions, off the s nodes
    s = np.array([7.9, 10.6, 3.9])
    w = np.array([0.85, 0.13, 0.02])
    vr = np.array([[0.15, 0.17, 0.31]])
    for d in _random_directions(20, 3):
        f_db, t_db = db.loads(d, 2e-3, s, w, vr, about=(0.05, 0.0, -0.01))
        f, t = mesh.force_torque_groups(d, 2e-3, s, np.repeat(vr, n_g, axis=0), w, about=(0.05, 0.0, -0.01))
        f_one, _ = db.loads(d, 2e-3, s[:1], [1.0], vr[:, :1])
        scale = np.linalg.norm(f)
        # interpolation error as in the pure-O case (dominated by the angles), not a mixture-model error
        assert np.linalg.norm(f_db - f) <= 2e-2 * scale
        assert not np.allclose(f_db, f_one, rtol=1e-3)  # the mixture matters
        # linearity in vr is exact: the difference of two accommodations carries no angle-interpolation
        # of the incident part
        f_db2, _ = db.loads(d, 2e-3, s, w, vr + 0.1)
        f2, _ = mesh.force_torque_groups(d, 2e-3, s, np.repeat(vr + 0.1, n_g, axis=0), w)
        assert np.linalg.norm((f_db2 - f_db) - (f2 - f)) <= 2e-2 * np.linalg.norm(f2 - f)


def test_speed_ratio_axis_interpolates_smoothly(example):
    mesh, db = example
    n_g = len(mesh.materials)
    d = np.array([0.93, 0.2, -0.3])
    d /= np.linalg.norm(d)
    f_on, _ = db.loads(d, 1.0, [S_O], [1.0], [[VR_O]])
    f_node, _ = mesh.force_torque_groups(d, 1.0, [S_O], np.full((n_g, 1), VR_O), [1.0])
    on_error = np.linalg.norm(f_on - f_node)
    for s in (2.1, 4.4, 6.3, 11.7, 17.0):
        f_db, _ = db.loads(d, 1.0, [s], [1.0], [[VR_O]])
        f, _ = mesh.force_torque_groups(d, 1.0, [s], np.full((n_g, 1), VR_O), [1.0])
        assert np.linalg.norm(f_db - f) <= 1e-3 * np.linalg.norm(f) + 2 * on_error
    with pytest.raises(ValueError, match="outside the database range"):
        db.loads(d, 1.0, [40.0], [1.0], [[VR_O]])


def test_netcdf_round_trip_keeps_values_and_mesh_hash(example, tmp_path):
    mesh, db = example
    path = tmp_path / "db.nc"
    db.save(path)
    again = mdb.MeshDatabase.load(path)
    np.testing.assert_array_equal(again.values, db.values)
    assert again.settings["mesh_sha256"] == mesh.hash
    assert again.settings["mesh_facets"] == 1036
    d = np.array([0.3, -0.4, 0.5])
    np.testing.assert_allclose(again.loads(d, 1.0, [S_O], [1.0], [[VR_O]])[0],
                               db.loads(d, 1.0, [S_O], [1.0], [[VR_O]])[0], rtol=1e-14)


def test_track_weighted_evaluation_equals_the_per_time_contraction(example):
    # database_loads_track (the closed loop's: the stencil contracted with the four cubic coefficients of the
    # weights' spline, kept per (interval, stencil), one cubic per stencil value for a new time) against
    # database_loads with the weights evaluated from the same spline: equal up to the reordered sums, whatever
    # the sequence of calls (same time and stencil, new time, new stencil, interval jumps back and forth)
    from shiftmass.kernels import mesh_database as kernel
    from shiftmass.kernels.interpolation import cubic_evaluate
    from shiftmass.simulation.tracks import spline_track

    _, db = example
    t = np.arange(0.0, 601.0, 30.0)
    s = 7.9 + 1.5 * np.sin(t / 170.0)  # a varying gas: speed ratios, mixture and re-emission
    weights = np.array([db.term_weights([si, si * 1.3], [0.7 + 0.1 * np.cos(ti / 90.0), 0.3 - 0.1 * np.cos(ti / 90.0)],
                                        [[0.2 + 0.02 * np.sin(ti / 60.0), 0.25]]) for si, ti in zip(s, t)])
    track = spline_track(t, weights)
    rng = np.random.default_rng(11)
    times = np.concatenate([np.repeat(rng.uniform(0.0, t[-1], 40), 3), [0.0, t[-1], 15.0, 15.0, 585.0, 15.0]])
    directions = _random_directions(times.size, 12)
    directions[1::3] = directions[::3] * (1 + 1e-6)  # a second call in the same stencil at the same time
    directions[1::3] /= np.linalg.norm(directions[1::3], axis=1)[:, None]
    work, key = np.zeros((5, 16, 6)), np.full(4, np.nan)
    values = np.empty(weights.shape[1])
    got, expected = [], []
    for time, d in zip(times, directions):
        got.append(kernel.database_loads_track(d[0], d[1], d[2], db.coefficients, db.step, track.coefficients,
                                               track.t0, track.step, time, work, key))
        cubic_evaluate(track.coefficients, track.t0, track.step, track.exp_mask, time, values)
        expected.append(kernel.database_loads(d[0], d[1], d[2], db.coefficients, db.step, values))
    got, expected = np.array(got), np.array(expected)
    scale = np.abs(expected).max(axis=0)
    assert np.all(scale > 0.0)
    error = (np.abs(got - expected) / scale).max()
    print(f"track-weighted vs per-time contraction: max {error:.2g} of each channel's max")
    assert error <= 1e-12
    # a fresh key gives the same bits as a reused one
    fresh = kernel.database_loads_track(*directions[-1], db.coefficients, db.step, track.coefficients, track.t0,
                                        track.step, times[-1], np.zeros((5, 16, 6)), np.full(4, np.nan))
    assert fresh == tuple(got[-1])
