"""Yaw PID (Eqs. 38–42): crossover and −3 dB bandwidth designs checked with python-control, and the
back-calculation anti-windup recovering from a travel-saturating disturbance without integrator overshoot
(the PID kernel in a loop with the exactly discretised linear model)."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import control
import numpy as np
import pytest
from scipy.linalg import expm

from shiftmass.models.control.pid_yaw import (
    PidYaw,
    YawModel,
    closed_loop_bandwidth,
    design_pid,
    design_pid_for_bandwidth,
)
from shiftmass.models.mass import SphereHost
from shiftmass.simulation.engine import build_sample
from shiftmass.simulation.scenario import ScenarioError, load_scenario, parse_scenario, with_overrides

RADIUS = 0.1
PHASE_MARGIN = math.radians(30.0)
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "pid_yaw_sphere.toml"


@pytest.fixture(scope="module")
def model():
    """The paper's 10 cm sphere at 300 km (ρ̂ = 2e-11 kg/m³), one 3 % mass on j at home (0, 0)."""
    host = SphereHost(500.0, RADIUS, 0.1, 0.03 * RADIUS * 1.1 / 0.1)
    drag = 0.5 * 2e-11 * 2.2 * math.pi * RADIUS**2 * 7730.0**2
    return YawModel.from_paper(host.inertia[2, 2], host.mass, 0.03 * host.mass, 0.0, 0.0, drag, host.d_c)


def _loop(model, gains):
    kp, ki, kd = gains
    return control.tf([kd, kp, ki], [1, 0]) * control.tf([model.gain], [model.inertia, 0, model.stiffness])


@pytest.mark.parametrize("factor", [3.0, 4.0, 8.0])
def test_crossover_design_meets_crossover_and_phase_margin(model, factor):
    crossover = factor * model.natural_frequency
    loop = _loop(model, design_pid(model, crossover, PHASE_MARGIN))
    _, phase_margin, _, found = control.margin(loop)
    assert found == pytest.approx(crossover, rel=0.01)
    assert phase_margin == pytest.approx(30.0, rel=0.01)


def test_paper_crossover_is_not_the_closed_loop_bandwidth(model):
    """Crossover 4 ω_n with 30° margin: the closed-loop −3 dB bandwidth (python-control) is ≈ 6 ω_n, and
    the package's own bandwidth search agrees with python-control."""
    crossover = 4.0 * model.natural_frequency
    gains = design_pid(model, crossover, PHASE_MARGIN)
    reference = control.bandwidth(control.feedback(_loop(model, gains), 1))
    assert 5.8 < reference / model.natural_frequency < 6.4
    assert closed_loop_bandwidth(model, gains, crossover) == pytest.approx(reference, rel=1e-6)


@pytest.mark.parametrize("factor", [4.0, 6.0, 10.0])
def test_bandwidth_design_meets_its_minus_3db_target(model, factor):
    target = factor * model.natural_frequency
    gains = design_pid_for_bandwidth(model, target, PHASE_MARGIN)
    loop = _loop(model, gains)
    assert control.bandwidth(control.feedback(loop, 1)) == pytest.approx(target, rel=0.02)
    _, phase_margin, _, _ = control.margin(loop)
    assert phase_margin == pytest.approx(30.0, rel=0.01)
    assert np.all(np.real(control.poles(control.feedback(loop, 1))) < 0)


def _run(model, gains, limit, disturbance, tracking_time=None, period=1.0, duration=6000.0):
    """ψ(t) and the travel command: PID kernel at ``period`` in a loop with the linear model
    I' ψ̈ = −k ψ + b y + τ_d (Eq. 38 plus a disturbance torque), discretised exactly for the held travel."""
    a = np.array([[0.0, 1.0], [-model.stiffness / model.inertia, 0.0]])
    b = np.array([[0.0], [1.0 / model.inertia]])
    step = expm(np.block([[a, b], [np.zeros((1, 3))]]) * period)
    pid = PidYaw(*gains, period, -limit, limit, tracking_time)
    p, state, command = pid.parameters(), pid.state(), np.zeros(4)
    x = np.zeros(2)
    history = []
    for k in range(int(duration / period)):
        t = k * period
        pid.kernel(t, np.array([x[0], x[1], 0.0, 0.0]), np.zeros(9), p, state, command)
        history.append((t, x[0], command[0]))
        x = step[:2, :2] @ x + step[:2, 2] * (model.gain * command[0] + disturbance(t))
    return np.array(history)


def test_anti_windup_recovers_from_a_saturating_disturbance_without_integrator_overshoot(model):
    """A disturbance torque of 1.3× the masses' authority |b| s_max for 800 s, then 0.5×: the travel sits at
    its limit for minutes and the attitude error grows far beyond the linear response. After the release
    the back-calculated PID returns without overshoot beyond 1.2× what the linear (unlimited-travel) loop
    overshoots for the same disturbance; the integrator without anti-windup overshoots by > 5× that."""
    gains = design_pid(model, 4.0 * model.natural_frequency, PHASE_MARGIN)
    limit = 0.5 * RADIUS
    authority = abs(model.gain) * limit
    release = 800.0

    def disturbance(t):
        return (1.3 if t < release else 0.5) * authority

    linear = _run(model, gains, 1e3, disturbance, duration=8000.0)
    runs = {"back_calculation": _run(model, gains, limit, disturbance, duration=8000.0),
            "none": _run(model, gains, limit, disturbance, tracking_time=math.inf, duration=8000.0)}
    after = linear[:, 0] >= release

    def overshoot(history):
        """Largest error after the release on the other side of the saturated excursion (rad)."""
        sign = np.sign(history[np.argmax(np.abs(history[:, 1])), 1])
        return max(0.0, float((-sign * history[after, 1]).max()))

    predicted = overshoot(linear)
    assert predicted > math.radians(0.5)  # the linear loop itself overshoots (30° phase margin)
    for history in runs.values():
        saturated = np.isclose(np.abs(history[:, 2]), limit, rtol=0, atol=1e-12)
        assert saturated.sum() > 300  # minutes at the limit
        assert np.abs(history[:, 1]).max() > 3.0 * np.abs(linear[:, 1]).max()
    assert overshoot(runs["back_calculation"]) <= 1.2 * predicted
    assert overshoot(runs["none"]) > 5.0 * predicted
    assert abs(runs["back_calculation"][-1, 1]) < math.radians(0.05)  # and it settles


def test_scenario_keys_select_the_design():
    """crossover_factor (default 4), the deprecated alias bandwidth_factor, closed_loop_bandwidth_factor
    and anti_windup reach the engine's controller; two targets at once are refused."""
    base = with_overrides(load_scenario(EXAMPLE), {"environment.wind": "corotation", "orbit.duration_orbits": 0.1})
    assert base.controller.crossover_factor == 4.0 and base.controller.anti_windup == "back_calculation"

    def gains(scenario):
        controller = build_sample(scenario, 0).controller
        return np.array([controller.kp, controller.ki, controller.kd]), controller.tracking()

    nominal, tracking = gains(base)
    assert tracking > 0.0
    faster, _ = gains(with_overrides(base, {"controller.crossover_factor": 5.0}))
    alias = with_overrides(base, {"controller.bandwidth_factor": 5.0})
    assert alias.controller.crossover_factor == 5.0
    np.testing.assert_array_equal(gains(alias)[0], faster)
    bandwidth = with_overrides(base, {"controller.closed_loop_bandwidth_factor": 6.0})
    assert not np.allclose(gains(bandwidth)[0], nominal)
    assert gains(with_overrides(base, {"controller.anti_windup": "none"}))[1] == 0.0
    both = copy.deepcopy(dict(base.given))
    both["controller"].update(crossover_factor=4.0, closed_loop_bandwidth_factor=6.0)
    with pytest.raises(ScenarioError, match="closed_loop_bandwidth_factor"):
        parse_scenario(both)
