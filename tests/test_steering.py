"""Torque-optimal steering (kernels/steering.py): the bounded least-squares travels against
scipy.optimize.lsq_linear on the same problem, the full achievable torque off-axis, and the hand-over of
everything else to the complementary actuator (ideal roll actuator, magnetorquers)."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from shiftmass.kernels.steering import COMPLEMENT_AXIS, COMPLEMENT_NONE, COMPLEMENT_PLANE, SHARE_FLOOR, steer, workspace
from shiftmass.simulation.scenario import ScenarioError, load_scenario, parse_scenario

EXACT = 0.25
"""Share floor φ with which the complement's share is exact up to 60° between F̂ and its subspace."""

TOTAL_MASS = 4.0


def _perpendicular(vector, force):
    return vector - (vector @ force) / (force @ force) * force


def _mass_torque(force, base, influence, travel):
    """Eq. (45): F̂ × (S₀ + G s) / M_tot."""
    return np.cross(force, base + influence @ travel) / TOTAL_MASS


def _steer(tau, force, influence, base, s_min, s_max, complement=COMPLEMENT_NONE, axis=(1.0, 0.0, 0.0),
           floor=SHARE_FLOOR):
    travel = np.zeros(influence.shape[1])
    rest = np.zeros(3)
    steer(np.asarray(tau, float), np.asarray(force, float), TOTAL_MASS, np.ascontiguousarray(influence),
          np.asarray(base, float), np.asarray(s_min, float), np.asarray(s_max, float), complement,
          np.asarray(axis, float), floor, travel, rest, workspace(influence.shape[1]))
    return travel, rest


def test_travels_match_scipy_bounded_least_squares_on_random_problems():
    """1,000 random F̂, τ_req, 1–3 masses on random axes with random travel limits (often saturating): the
    ⟂ F̂ torque error of the kernel's travels equals that of lsq_linear (BVLS) on the 3-D problem
    min |P⊥(τ − F̂ × S₀/M) − (F̂ × G/M) s|, s_min ≤ s ≤ s_max, within 1e-9 relative."""
    rng = np.random.default_rng(11)
    saturated = 0
    for _ in range(1000):
        n = int(rng.integers(1, 4))
        force = rng.normal(size=3) * 10.0 ** rng.uniform(-6, 0)
        axes = rng.normal(size=(n, 3))
        if rng.uniform() < 0.5:  # the paper's layouts: masses on body axes
            axes = np.eye(3)[rng.permutation(3)[:n]]
        axes /= np.linalg.norm(axes, axis=1)[:, None]
        influence = (rng.uniform(0.05, 0.5, n)[:, None] * axes).T
        base = rng.normal(scale=0.01, size=3)
        s_min = rng.uniform(-0.05, 0.01, n)
        s_max = s_min + rng.uniform(0.001, 0.08, n)
        tau = rng.normal(size=3) * np.linalg.norm(force) * 10.0 ** rng.uniform(-4, -1)
        travel, _ = _steer(tau, force, influence, base, s_min, s_max)
        assert np.all(travel >= s_min) and np.all(travel <= s_max)
        matrix = np.cross(force[None, :], influence.T).T / TOTAL_MASS  # columns F̂ × G_n / M
        target = _perpendicular(tau - np.cross(force, base) / TOTAL_MASS, force)
        scale = np.linalg.norm(target)  # lsq_linear on the problem scaled to O(1) (its tolerances are absolute)
        reference = lsq_linear(matrix / scale, target / scale, bounds=(s_min, s_max), method="bvls", tol=1e-15)
        error = np.linalg.norm(_perpendicular(tau - _mass_torque(force, base, influence, travel), force))
        best = np.linalg.norm(matrix @ reference.x - target)
        assert abs(error - best) <= 1e-9 * max(best, np.linalg.norm(target)), (error, best)
        saturated += bool(np.any(np.isclose(travel, s_min) | np.isclose(travel, s_max)))
    assert saturated > 300  # the limits really were active in a good share of the problems


def test_locked_masses_stay_where_they_are_held_and_the_complement_takes_the_whole_request():
    """Masses held (s_min = s_max: the actuator-savings study's "without masses" sets) have one feasible point;
    the kernel returns it at once (``bounded_least_squares``' locked case) and it agrees with the closed form —
    travels at the held values, the masses' torque F̂ × (S₀ + G s)/M, and the rest τ_req minus it — on 200 random
    problems, with the masses held at home or away from it."""
    rng = np.random.default_rng(5)
    for trial in range(200):
        n = int(rng.integers(1, 4))
        force = rng.normal(size=3) * 10.0 ** rng.uniform(-6, 0)
        axes = rng.normal(size=(n, 3))
        axes /= np.linalg.norm(axes, axis=1)[:, None]
        influence = (rng.uniform(0.05, 0.5, n)[:, None] * axes).T
        base = rng.normal(scale=0.01, size=3)
        held = np.zeros(n) if trial % 2 else rng.uniform(-0.03, 0.03, n)
        tau = rng.normal(size=3) * np.linalg.norm(force) * 1e-2
        travel, rest = _steer(tau, force, influence, base, held, held, COMPLEMENT_PLANE, rng.normal(size=3))
        assert np.array_equal(travel, held)
        scale = np.linalg.norm(tau) + np.linalg.norm(_mass_torque(force, base, influence, held))
        np.testing.assert_allclose(rest, tau - _mass_torque(force, base, influence, held), rtol=0, atol=1e-14 * scale)


@pytest.mark.parametrize("beta_deg", [30.0, 45.0, 60.0])
def test_two_masses_deliver_the_full_achievable_torque_off_axis(beta_deg):
    """F̂ at β from roll in the roll–pitch plane, masses along pitch and yaw: the delivered torque is the
    whole ⟂ F̂ part of the request, where the pseudo-inverse of [m u] (Eq. 46 mapped onto two axes)
    delivers only cos²β of it along the direction it loses."""
    beta = math.radians(beta_deg)
    force = -1e-5 * np.array([math.cos(beta), math.sin(beta), 0.0])
    influence = 0.15 * np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    # a request ⟂ F̂ whose Eq. (46) first moment has a roll component: yaw torque
    tau = np.array([0.0, 0.0, 1e-8])
    travel, _ = _steer(tau, force, influence, np.zeros(3), [-1.0, -1.0], [1.0, 1.0])
    delivered = _mass_torque(force, np.zeros(3), influence, travel)
    np.testing.assert_allclose(delivered, tau, rtol=0, atol=1e-12 * np.linalg.norm(tau))
    wanted = TOTAL_MASS * np.cross(tau, force) / (force @ force)  # Eq. (46)
    old = np.linalg.pinv(influence) @ wanted
    fraction = _mass_torque(force, np.zeros(3), influence, old) @ tau / (tau @ tau)
    assert fraction == pytest.approx(math.cos(beta) ** 2, rel=1e-9)


def test_roll_actuator_takes_what_the_masses_leave_including_their_own_roll_torque():
    """Nothing saturates: the roll actuator's share is about roll only and, with the masses' torque, adds up
    to τ_req within 1e-12 — for F̂ off the roll axis and masses away from home (their roll torque
    (F̂_y S_z − F̂_z S_y)/M_tot is handed over, not dropped)."""
    rng = np.random.default_rng(3)
    influence = 0.15 * np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    for _ in range(200):
        direction = np.array([1.0, *rng.normal(scale=0.5, size=2)])  # within ~55° of roll
        force = -1e-5 * direction / np.linalg.norm(direction)
        if math.degrees(math.acos(abs(force[0]) / np.linalg.norm(force))) > 60.0:
            continue
        base = np.array([0.0, *rng.normal(scale=1e-3, size=2)])
        tau = rng.normal(scale=1e-9, size=3)
        travel, rest = _steer(tau, force, influence, base, [-1.0, -1.0], [1.0, 1.0], COMPLEMENT_AXIS, floor=EXACT)
        masses = _mass_torque(force, base, influence, travel)
        np.testing.assert_allclose(rest[1:], 0.0, atol=1e-12 * np.linalg.norm(tau))
        np.testing.assert_allclose(masses + [rest[0], 0.0, 0.0], tau, rtol=0, atol=1e-12 * np.linalg.norm(tau))
        assert abs(masses[0]) > 1e-3 * np.linalg.norm(tau)  # the masses do make roll torque here


def test_magnetorquers_take_a_share_they_can_deliver():
    """Magnetorquers deliver only torque ⟂ B: unsaturated, their request is ⟂ B, the dipole
    m = B × τ_c/|B|² reproduces it, and masses + magnetorquers give τ_req within 1e-12."""
    rng = np.random.default_rng(5)
    influence = 0.15 * np.eye(3)
    for _ in range(200):
        force = rng.normal(size=3) * 1e-5
        field = rng.normal(size=3) * 3e-5
        if abs(force @ field) > 0.8 * np.linalg.norm(force) * np.linalg.norm(field):
            continue  # within 37° of each other: the floored share (exact beyond 30°) is tested below
        tau = rng.normal(scale=1e-9, size=3)
        travel, rest = _steer(tau, force, influence, np.zeros(3), -np.ones(3), np.ones(3), COMPLEMENT_PLANE,
                              field, EXACT)
        dipole = np.cross(field, rest) / (field @ field)
        magnetic = np.cross(dipole, field)
        masses = _mass_torque(force, np.zeros(3), influence, travel)
        np.testing.assert_allclose(masses + magnetic, tau, rtol=0, atol=1e-12 * np.linalg.norm(tau))
        # the magnetorquers' share is the smallest that makes the rest ⟂ F̂: along P_⟂B F̂
        along = _perpendicular(force, field)
        np.testing.assert_allclose(np.cross(rest, along), 0.0, atol=1e-12 * np.linalg.norm(rest) * np.linalg.norm(along))


def test_controllers_share_is_exact_on_the_roll_axis_and_never_exceeds_the_request_along_the_force():
    """φ = 1 (the controllers): with F̂ along roll the roll actuator takes exactly the roll request and the
    masses the rest (sum = τ_req within 1e-12, the masses' roll torque of a CoM off the axis included); for
    any F̂ the share is P_C of the request along F̂ and the masses' roll torque still goes to the roll
    actuator (rest = τ_req − τ_m, checked component by component with Eq. 45)."""
    rng = np.random.default_rng(8)
    influence = 0.15 * np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    base = np.array([0.0, 2e-3, -1e-3])  # masses' home off the roll axis: F̂ × S₀ has a roll part off-axis
    for _ in range(100):
        tau = rng.normal(scale=1e-9, size=3)
        force = np.array([-1e-5, 0.0, 0.0])
        travel, rest = _steer(tau, force, influence, base, [-1.0, -1.0], [1.0, 1.0], COMPLEMENT_AXIS)
        masses = _mass_torque(force, base, influence, travel)
        np.testing.assert_allclose(masses + [rest[0], 0.0, 0.0], tau, rtol=0, atol=1e-12 * np.linalg.norm(tau))
        force = -1e-5 * np.array([1.0, *rng.normal(scale=0.7, size=2)])
        travel, rest = _steer(tau, force, influence, base, [-1.0, -1.0], [1.0, 1.0], COMPLEMENT_AXIS)
        masses = _mass_torque(force, base, influence, travel)
        np.testing.assert_allclose(rest, tau - masses, rtol=0, atol=1e-15 * np.linalg.norm(tau))
        share = (force @ tau) * force[0] / (force @ force)  # P_x of the request along F̂
        np.testing.assert_allclose(_perpendicular(tau - [share, 0.0, 0.0], force), masses, rtol=0,
                                   atol=1e-12 * np.linalg.norm(tau))


def test_without_complement_the_masses_take_the_perpendicular_request_and_saturate_gracefully():
    force = np.array([-1e-5, 0.0, 0.0])
    influence = 0.15 * np.eye(3)[:, 1:]
    tau = np.array([3e-9, 2e-9, -1e-9])
    travel, rest = _steer(tau, force, influence, np.zeros(3), [-1.0, -1.0], [1.0, 1.0])
    np.testing.assert_allclose(rest, [3e-9, 0.0, 0.0], atol=1e-21)  # only the part along F̂ is left
    # a request far beyond the travel: both masses at their ends, in the right direction
    travel, rest = _steer(1e3 * tau, force, influence, np.zeros(3), [-0.01, -0.01], [0.01, 0.01])
    delivered = _mass_torque(force, np.zeros(3), influence, travel)
    np.testing.assert_allclose(np.abs(travel), 0.01)
    assert delivered[1:] @ tau[1:] > 0.0


def test_more_masses_than_the_exact_steering_handles_is_a_scenario_error():
    example = load_scenario(Path(__file__).resolve().parents[1] / "examples" / "qf_detumble_sphere.toml")
    given = copy.deepcopy(dict(example.given))
    given["masses"] = [dict(given["masses"][0], name=f"m{k}") for k in range(7)]
    with pytest.raises(ScenarioError, match="at most 6"):
        parse_scenario(given)
