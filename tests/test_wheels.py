"""Reaction wheels (kernels/plugins/reaction_wheels.py) and momentum management by the shifting masses
(kernels/plugins/wheel_control.py): conservation of the total angular momentum, the torque and speed limits,
and the unloading by the masses over 30 orbits."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from shiftmass.analyses import savings
from shiftmass.kernels.multibody import slider_angular_momentum
from shiftmass.kernels.rotations import quat_rotate_xyz
from shiftmass.models.control.wheels import RPM, ReactionWheels
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.dispersions import draw_sample
from shiftmass.simulation.engine import build_sample, prepare
from shiftmass.simulation.scenario import parse_scenario
from shiftmass.simulation.tracks import spline_track
from shiftmass.simulation.wheels import wheel_controller, with_locked_masses, with_wheels


def _total_momentum(plant, y) -> np.ndarray:
    """H = H_sys (host + masses about the system CoM, Eqs. 4–7) + R_IB h_w, inertial components."""
    I0, M0, m, axis, home, In = plant.system.kernel_arrays()
    out = np.zeros(3)
    slider_angular_momentum(y, I0, M0, m, axis, home, In, np.zeros((3, len(m), 3)), out)
    n = len(m)
    h = y[7 + 2 * n:]
    return out + np.array(quat_rotate_xyz((y[0], y[1], y[2], y[3]), h[0], h[1], h[2]))


def _free_sphere(dt: float, wheels: ReactionWheels, rate=(0.01, -0.02, 0.015), orbits: float = 0.1):
    """The savings study's 25 cm sphere (two masses) with no aerodynamic force and no disturbance, its wheels
    holding the orbit frame from a tumble while the masses steer on the wheel momentum."""
    document = savings.sphere_document(orbits)
    document["integrator"]["dt_s"] = dt
    document["outputs"]["interval_s"] = 1.0
    scenario = parse_scenario(document, source="test_wheels")
    draw = dataclasses.replace(draw_sample(scenario, 0), initial_rate_rad_s=rate)
    run = build_sample(scenario, 0, draw=draw)
    grid = np.linspace(run.truth.t0, run.truth.end, 64)
    run = dataclasses.replace(run, truth=spline_track(grid, np.zeros((grid.size, 3))))
    controller = wheel_controller(run, wheels, 1e-11, "masses", 0.0, 0.05, mass_gain=0.05)
    return with_wheels(run, wheels, controller)


BIG_WHEELS = ReactionWheels(inertia=1e-3, max_speed=6000.0 * RPM, max_torque=5e-4)


def test_total_angular_momentum_is_conserved_to_integration_precision():
    """No external torque: H = H_sys + R_IB h_w is constant while the wheels detumble the body (torque-limited)
    and the masses move; the drift falls as dt⁴ (RK4) and is ≤ 2e-8 of |H| at dt = 0.25 s."""
    drifts = []
    for dt in (1.0, 0.5, 0.25):
        flown = _free_sphere(dt, BIG_WHEELS)
        result = flown.simulate()
        assert result.status == 0
        data = result_dataset(flown.plant, result)
        assert np.abs(data.travel.values).max() > 1e-3  # the masses really move
        assert np.abs(data.wheel_torque.values).max() == pytest.approx(BIG_WHEELS.max_torque)  # torque-limited
        assert np.abs(data.wheel_momentum.values).max() > 0.5 * np.linalg.norm(
            _total_momentum(flown.plant, flown.initial_state))  # the wheels took up the body's momentum
        start, end = _total_momentum(flown.plant, flown.initial_state), _total_momentum(flown.plant, result.final_state)
        drifts.append(np.linalg.norm(end - start) / np.linalg.norm(start))
    # measured: 1.9e-6, 1.2e-7, 7.4e-9 — the RK4 truncation error (16× per halving of dt), nothing secular
    assert drifts[-1] <= 2e-8
    assert 12.0 < drifts[0] / drifts[1] < 20.0 and 12.0 < drifts[1] / drifts[2] < 20.0


def test_torque_and_speed_limits_are_respected():
    """Small wheels asked for far more than they can give: the applied torque never exceeds τ_max and the
    momentum stops at h_max (overshoot ≤ one step of τ_max dt); both limits are reached."""
    small = ReactionWheels(inertia=1e-3 / (3000.0 * RPM), max_speed=3000.0 * RPM, max_torque=1e-4)
    flown = _free_sphere(1.0, small, rate=(0.03, -0.05, 0.04), orbits=0.1)
    result = flown.simulate()
    assert result.status == 0
    data = result_dataset(flown.plant, result)
    torque, momentum = np.abs(data.wheel_torque.values), np.abs(data.wheel_momentum.values)
    assert torque.max() <= small.max_torque
    assert torque.max() == pytest.approx(small.max_torque)
    assert momentum.max() <= small.max_momentum + small.max_torque * 1.0
    assert momentum.max() >= small.max_momentum  # the speed limit engaged
    at_limit = momentum >= small.max_momentum
    # at the speed limit the wheel is not driven further: the applied torque there does not push outwards
    pushing = np.sign(data.wheel_torque.values) == np.sign(data.wheel_momentum.values)
    assert not np.any(at_limit & pushing & (torque > 0.0))
    assert np.max(small.speed(momentum)) <= small.max_speed * (1.0 + small.max_torque / small.max_momentum)


def _cubesat_unloading(altitude_km: float, lock: bool):
    document = savings.scenario_document("cubesat_3u", altitude_km, 1, 30.0)
    document["outputs"]["interval_s"] = 60.0
    scenario = parse_scenario(document, source="test_wheels")
    context = prepare(scenario)
    run = build_sample(scenario, 0, context)
    if lock:
        run = with_locked_masses(run)
    flown = savings.unloading_run(run, "cubesat_3u", 0.5 * context.density_estimate * scenario.estimate.cd)
    result = flown.simulate()
    assert result.status == 0
    return result_dataset(flown.plant, result)


@pytest.mark.slow
def test_unloading_by_the_masses_keeps_the_wheel_momentum_bounded_over_30_orbits_at_300_km():
    """CubeSat, realistic profile (sample 0), 300 km, 30 orbits, magnetorquers absent (dipole identically
    zero): with the masses managing the momentum it stays bounded, far below the capacity; with the masses
    locked the same disturbances fill the wheels. At 450 km the masses' aerodynamic authority (∝ density)
    no longer suffices (docs/savings.md: the CubeSat cannot do without magnetorquers above ~350 km)."""
    capacity = savings.CUBESAT_WHEELS.max_momentum
    managed = _cubesat_unloading(300.0, lock=False)
    assert np.all(managed.dipole.values == 0.0)
    momentum = managed.wheel_momentum.values
    assert savings.unloading_bounded(momentum, capacity)
    assert np.abs(momentum).max() < 0.2 * capacity
    middle, last = savings.momentum_thirds(momentum)
    assert last <= savings.GROWTH_BOUND * middle
    locked = _cubesat_unloading(300.0, lock=True)
    assert np.all(locked.travel.values == 0.0)  # locked masses stay exactly at home
    assert np.abs(locked.wheel_momentum.values).max() >= capacity  # saturated without unloading
    assert not savings.unloading_bounded(locked.wheel_momentum.values, capacity)
    high = _cubesat_unloading(450.0, lock=False)
    assert not savings.unloading_bounded(high.wheel_momentum.values, capacity)


def test_wheels_example_runs():
    """examples/wheels/wheels_unloading.py (short): the masses keep less momentum in the wheels than locked."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "wheels" / "wheels_unloading.py"
    spec = importlib.util.spec_from_file_location("wheels_unloading", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    peaks = module.main(orbits=3.0)
    assert peaks["masses unload the wheels"] < peaks["masses locked"]
