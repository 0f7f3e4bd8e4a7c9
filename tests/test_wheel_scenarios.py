"""Reaction wheels from scenario files ([wheels], controller.kind = "wheels"): the same objects and bits as the
Python API of the savings study, the integral action of the wheel loop against closed forms and python-control,
its anti-windup, the example through the CLI, and bad inputs (one message naming the key, exit 2)."""

from __future__ import annotations

import copy
import dataclasses
import math
import shutil

import numpy as np
import pytest

from shiftmass.analyses import savings
from shiftmass.cli.main import main
from shiftmass.simulation.campaign import load_campaign
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.engine import build_sample, prepare
from shiftmass.simulation.scenario import ScenarioError, describe, load_scenario, parse_scenario
from shiftmass.simulation.tracks import spline_track
from shiftmass.simulation.wheels import WheelPlant

from campaign_support import REPO
from scenario_support import TWO_MASS_SPHERE, document_with

EXAMPLE = REPO / "examples" / "wheels_sphere_masses_unloading.toml"

SPHERE_WHEEL_KEYS = {"capacity_nms": 0.01, "max_speed_rpm": 6000.0, "max_torque_nm": 1e-3}
"""savings.SPHERE_WHEELS in the file's units."""


def test_scenario_run_is_bit_identical_to_the_savings_python_api():
    """The savings study's "wheels + mass unloading" set built through the Python API (with_wheels,
    wheel_controller) and the same configuration written as a scenario file fly the same bits."""
    document = savings.scenario_document("sphere_25cm", 300.0, 1, 0.25)
    scenario = parse_scenario(document, source="api")
    context = prepare(scenario)
    drag_scale = 0.5 * context.density_estimate * scenario.estimate.cd
    api = savings.configurations(build_sample(scenario, 0, context), "sphere_25cm", drag_scale)["wheels_masses"]
    from_file = copy.deepcopy(document)
    from_file["wheels"] = dict(SPHERE_WHEEL_KEYS)
    from_file["controller"] = {
        "kind": "wheels", "rate_hz": 1.0, "bandwidth_rad_s": savings.WHEEL_BANDWIDTH, "damping": 0.7,
        "integral": False, "unloading": "masses", "max_dipole_am2": savings.MAX_DIPOLE,
        "mass_gain_per_s": savings.MASS_GAIN, "magnetic_gain_per_s": savings.MAGNETIC_GAIN,
        "unload_on_fraction": savings.UNLOAD_ON, "unload_off_fraction": savings.UNLOAD_OFF}
    wheel_scenario = parse_scenario(from_file, source="file")
    run = build_sample(wheel_scenario, 0)
    assert isinstance(run.plant, WheelPlant) and run.plant.wheels == savings.SPHERE_WHEELS
    assert type(run.controller) is type(api.controller)
    mine, theirs = run.controller.parameters(), api.controller.parameters()
    assert len(mine) == len(theirs)
    for a, b in zip(mine, theirs):  # the same design, every parameter to the bit
        assert np.asarray(a).tobytes() == np.asarray(b).tobytes()
    assert np.array_equal(run.initial_state, api.initial_state)
    expected, actual = api.simulate(), run.simulate()
    assert expected.status == actual.status == 0
    assert expected.rows.tobytes() == actual.rows.tobytes()
    data = result_dataset(run.plant, actual)
    assert np.abs(data.wheel_momentum.values).max() > 0.0  # the wheels really worked


def test_wheels_section_with_quaternion_feedback_leaves_the_wheels_idle_and_the_run_unchanged():
    """[wheels] under quaternion feedback: the wheel plant with zero wheel commands; h_w and τ_w stay exactly 0
    and every column of the base plant is the same bits as without the section."""
    document = savings.scenario_document("sphere_25cm", 300.0, 1, 0.1)
    plain = build_sample(parse_scenario(document), 0).simulate()
    document["wheels"] = dict(SPHERE_WHEEL_KEYS)
    scenario = parse_scenario(document)
    assert "wheels     3 × 10 mN·m·s (6000 rpm), 1 mN·m" in describe(scenario)
    wheeled = build_sample(scenario, 0).simulate()
    width = plain.rows.shape[1]
    assert plain.rows.tobytes() == wheeled.rows[:, :width].tobytes()
    assert np.all(wheeled.rows[:, width:width + 6] == 0.0)


# ----------------------------------------------------------------------------------- integral action
WHEELS_BIG = {"capacity_nms": 1.0, "max_speed_rpm": 6000.0, "max_torque_nm": 1e-3}
OMEGA_CL, DAMPING = 0.05, 0.7


def _pitch_step_run(torque, wheels=WHEELS_BIG, duration=3000.0, grid_step=60.0, **controller):
    """The 10 cm sphere, masses locked at home, no aerodynamics but a truth force F_z k_O (fixed in the orbit
    frame) through the sphere centre: a pitch torque d_p F_z on the body aligned with the orbit frame (the
    sphere centre is d_p behind the CoM). ``torque(t)`` (N·m) sets F_z(t). The estimate's density is negligible
    (no aerodynamic feed-forward); unloading by magnetorquers never switches on (huge wheels)."""
    settings = {"kind": "wheels", "rate_hz": 1.0, "bandwidth_rad_s": OMEGA_CL, "damping": DAMPING,
                "unloading": "magnetorquers", "max_dipole_am2": 0.1, "unload_on_fraction": 0.99,
                "unload_off_fraction": 0.5, **controller}
    document = document_with(TWO_MASS_SPHERE, controller=settings, wheels=dict(wheels),
                             estimate={"density": 1e-30}, orbit={"altitude_km": 300.0, "duration_s": duration},
                             outputs={"interval_s": 10.0})
    scenario = parse_scenario(document, source="test_wheel_scenarios")
    run = build_sample(scenario, 0)
    samples = run.truth_samples
    d_p = scenario.host.d_p
    grid = np.arange(samples.t_s[0], samples.t_s[-1] + 0.5 * grid_step, grid_step)
    r = np.column_stack([np.interp(grid, samples.t_s, samples.r_eci[:, c]) for c in range(3)])
    v = np.column_stack([np.interp(grid, samples.t_s, samples.v_eci[:, c]) for c in range(3)])
    i_axis = v / np.linalg.norm(v, axis=1)[:, None]
    h = np.cross(r, v)
    j_axis = -h / np.linalg.norm(h, axis=1)[:, None]
    k_axis = np.cross(i_axis, j_axis)  # the orbit frame's k (docs/conventions.md)
    force = (np.array([torque(t) for t in grid]) / d_p)[:, None] * k_axis
    run = dataclasses.replace(run, truth=spline_track(grid, force))
    inertia = run.controller.system.inertia_about_com(np.zeros(2))[1, 1]
    return run, inertia, run.controller


def _pitch(run):
    result = run.simulate()
    assert result.status == 0
    data = result_dataset(run.plant, result)
    assert np.all(data.travel.values == 0.0) and result.controller_state[0] == 0.0  # masses home, no unloading
    return data.time.values, data.euler.values, result


TORQUE = 2e-8
"""Pitch disturbance (N·m): a steady PD error of ~1e-4 rad, where the loop is linear to ~1e-8."""


def test_steady_attitude_error_is_tau_over_i_kp_without_integral_and_zero_with_it():
    """Constant pitch torque τ from t = 0: PD leaves q_e = τ/(I k_p) (θ = 2 asin), to 1e-6 relative; the
    integral term removes it (|θ| < 1e-5 of the PD error after ≈ 12 integral times T_i = 10/ω_cl)."""
    run, inertia, controller = _pitch_step_run(lambda t: TORQUE, integral=False)
    assert controller.ki == 0.0
    _, euler, _ = _pitch(run)
    expected = 2.0 * math.asin(TORQUE / (inertia * controller.kp))
    assert euler[-1, 1] == pytest.approx(expected, rel=1e-6)
    # roll and yaw stay out of it (to the orbit frame's slow rotation off the pitch axis, not in ω_req)
    assert np.abs(euler[-30:, [0, 2]]).max() < 1e-2 * expected
    run, _, controller = _pitch_step_run(lambda t: TORQUE, integral=True, integral_time_factor=10.0)
    assert controller.ki == pytest.approx(controller.kp * OMEGA_CL / 10.0, rel=1e-15)
    times, euler, _ = _pitch(run)
    assert np.abs(euler[times > 0.8 * times[-1], 1]).max() < 1e-5 * expected
    assert np.abs(euler[:, 1]).max() > 0.3 * expected  # the disturbance did act


def _discrete_closed_loop(kp, kd, ki, period):
    """python-control: the pitch double integrator θ̈ = u + w under ZOH at ``period`` with the discrete PID of
    the wheel loop (q = θ/2, ∫ ← ∫ + T q before the command, u = −k_p q − k_d θ̇ − k_i ∫), input w."""
    import control as ct

    plant = ct.c2d(ct.ss([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], np.eye(2), np.zeros((2, 1))), period, "zoh")
    pid = ct.ss([[1.0]], [[period / 2.0, 0.0]], [[-ki]], [[-(kp / 2.0 + ki * period / 2.0), -kd]], period)
    return ct.feedback(plant, pid, sign=1)


@pytest.mark.parametrize("integral", [False, True])
def test_linearised_step_response_matches_python_control(integral):
    """The simulated pitch response to the torque step (quaternion kinematics, RK4, wheel plant) equals the
    response of python-control's linear discrete model of the same loop to 1e-5 of its peak."""
    import control as ct

    run, inertia, controller = _pitch_step_run(lambda t: TORQUE, duration=600.0, integral=integral,
                                               integral_time_factor=4.0)
    times, euler, _ = _pitch(run)
    loop = _discrete_closed_loop(controller.kp, controller.kd, controller.ki, controller.period)
    response = ct.forced_response(loop, T=np.arange(0.0, times[-1] + 0.5, 1.0),
                                  U=np.full((1, int(times[-1]) + 1), TORQUE / inertia))
    theta = response.outputs[0][np.round(times).astype(int)]
    peak = np.abs(theta).max()
    assert np.abs(euler[:, 1] - theta).max() <= 1e-5 * peak
    if integral:  # the discrete model's own steady state: zero error
        assert abs(theta[-1]) < 0.05 * peak


def test_integral_design_rule_is_stable_above_one_over_two_xi_per_python_control():
    """Continuous linearised loop θ̈ + k_d θ̇ + (k_p/2) θ + (k_i/2) ∫θ = w with k_i = k_p ω_cl / N: stable
    (python-control poles) for N just above 1/(2ξ), unstable just below; without integral the poles are the
    Eq. (44) pair −ξω_cl ± i ω_cl √(1 − ξ²). The scenario refuses N ≤ 1/(2ξ)."""
    import control as ct

    from shiftmass.models.control.quaternion_feedback import gains_from_bandwidth
    from shiftmass.models.control.wheels import integral_gain

    kp, kd = gains_from_bandwidth(OMEGA_CL, DAMPING)
    pd = ct.ss([[0.0, 1.0], [-kp / 2.0, -kd]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    expected = -DAMPING * OMEGA_CL + 1j * OMEGA_CL * math.sqrt(1.0 - DAMPING**2)
    assert np.sort_complex(ct.poles(pd)) == pytest.approx(np.sort_complex([expected.conjugate(), expected]),
                                                          rel=1e-12)
    limit = 1.0 / (2.0 * DAMPING)
    for factor, stable in ((limit * 1.01, True), (limit * 0.99, False), (10.0, True)):
        ki = integral_gain(kp, OMEGA_CL, factor)
        pid = ct.ss([[0.0, 1.0, 0.0], [-kp / 2.0, -kd, -ki / 2.0], [1.0, 0.0, 0.0]], [[0.0], [1.0], [0.0]],
                    [[1.0, 0.0, 0.0]], [[0.0]])
        assert bool(np.all(ct.poles(pid).real < 0.0)) is stable, factor
    document = document_with(TWO_MASS_SPHERE, wheels=dict(WHEELS_BIG), controller={
        "kind": "wheels", "rate_hz": 1.0, "damping": DAMPING, "integral_time_factor": 0.99 * limit})
    with pytest.raises(ScenarioError, match="controller.integral_time_factor"):
        parse_scenario(document)


def test_anti_windup_freezes_the_integral_while_the_wheel_saturates():
    """A pitch torque of 3 τ_max: the wheel command saturates after a few seconds and stays saturated (the
    disturbance wins). With conditional integration the pitch integral of the attitude error is then frozen
    (the same after 60 s and 120 s), without anti-windup it winds up. After a pulse of that torque the
    attitude recovers with a smaller overshoot with anti-windup than without."""
    small = {"capacity_nms": 1.0, "max_speed_rpm": 6000.0, "max_torque_nm": 1e-7}
    integral = {}
    for mode in ("conditional", "none"):
        for duration in (60.0, 120.0):
            run, _, controller = _pitch_step_run(lambda t: 3e-7, wheels=small, duration=duration, grid_step=1.0,
                                                 integral=True, anti_windup=mode)
            assert controller.anti_windup is (mode == "conditional")
            _, euler, result = _pitch(run)
            assert euler[-1, 1] > 0.0 and np.abs(result_dataset(run.plant, result).wheel_torque.values[-3:, 1]).min() \
                == pytest.approx(1e-7, rel=1e-12)  # the wheel saturates and the disturbance wins
            integral[mode, duration] = result.controller_state[2]
    # frozen: equal to the rounding of the two runs' tracks (the first seconds integrate unsaturated)
    assert integral["conditional", 120.0] == pytest.approx(integral["conditional", 60.0], rel=1e-9)
    assert integral["conditional", 60.0] > 0.0
    assert integral["none", 120.0] > 2.0 * integral["none", 60.0] > 2.0 * integral["conditional", 60.0]

    def pulse(t):  # 3 τ_max for 100 s (ramped over 5 s), then nothing
        return 3e-7 * min(1.0, max(0.0, t / 5.0)) * min(1.0, max(0.0, (105.0 - t) / 5.0))

    overshoot = {}
    for mode in ("conditional", "none"):
        run, _, _ = _pitch_step_run(pulse, wheels=small, duration=1500.0, grid_step=1.0, integral=True,
                                    integral_time_factor=4.0, anti_windup=mode)
        _, euler, _ = _pitch(run)
        overshoot[mode] = -euler[:, 1].min() / euler[:, 1].max()
    assert overshoot["conditional"] < 0.5 * overshoot["none"]


# ------------------------------------------------------------------------------------------- CLI, inputs
def test_example_runs_through_the_cli_with_the_wheel_momentum_in_the_output(tmp_path, capsys):
    """examples/wheels_sphere_masses_unloading.toml, shortened to a third of an orbit and one sample: exit 0,
    and the campaign's dataset holds wheel_momentum (N m s), finite and below the capacity."""
    text = EXAMPLE.read_text().replace("duration_orbits = 3.0", "duration_orbits = 0.3")
    assert "duration_orbits = 0.3" in text
    path = tmp_path / "wheels.toml"
    path.write_text(text)
    out = tmp_path / "campaign"
    assert main(["run", str(path), "--out", str(out), "--samples", "1", "--executor", "serial", "--quiet"]) == 0
    data = load_campaign(out, lazy=False)
    momentum = data.wheel_momentum
    assert momentum.attrs["units"] == "N m s" and momentum.dims == ("sample", "time", "axis")
    assert np.all(np.isfinite(momentum.values)) and 0.0 < np.abs(momentum.values).max() < 0.01
    assert int(data.status.values[0]) == 0
    assert load_scenario(EXAMPLE).orbit.duration == pytest.approx(3.0 * load_scenario(EXAMPLE).orbit.period)
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(out), "--samples", "1", "--executor", "serial"]) == 0  # complete
    assert load_campaign(out, lazy=False).wheel_momentum.values.tobytes() == momentum.values.tobytes()  # kept
    assert main(["summary", str(out)]) == 0
    assert "max_abs_euler" in capsys.readouterr().out


def test_sphere_with_magnetorquer_unloading_records_the_dipole():
    """The example with unloading = "magnetorquers" (continuous, 0.1 A·m² per rod) and no disturbance: the
    truth still carries the IGRF field, so the stored dipole is finite, within the rod limit and not zero;
    the masses stay at home."""
    from shiftmass.simulation.scenario import with_overrides

    scenario = with_overrides(load_scenario(EXAMPLE), {
        "orbit.duration_orbits": 0.1, "controller.unloading": "magnetorquers", "controller.max_dipole_am2": 0.1,
        "controller.unload_on_fraction": 0.0, "controller.unload_off_fraction": 0.0})
    assert not scenario.disturbances.gravity_gradient and not any(scenario.disturbances.residual_dipole)
    run = build_sample(scenario, 0)
    result = run.simulate()
    assert result.status == 0
    data = result_dataset(run.plant, result)
    dipole = data.dipole.values
    assert np.all(np.isfinite(dipole)) and 0.0 < np.abs(dipole).max() <= 0.1 * (1.0 + 1e-9)
    assert np.all(data.travel.values == 0.0)


def test_resource_estimate_counts_the_wheel_plant_columns():
    """`shiftmass check`'s per-sample output size counts every column the wheel plant records."""
    from shiftmass.simulation.resources import SAMPLE_OVERHEAD_BYTES, estimate

    scenario = load_scenario(EXAMPLE)
    found = estimate(scenario, workers=1)
    plant = build_sample(scenario, 0).plant
    columns = sum(width for _, _, width, _ in plant.output_variables())
    assert (found.sample_bytes - SAMPLE_OVERHEAD_BYTES) == found.outputs_per_sample * columns * 8


def test_box_host_flies_wheels_with_magnetorquer_unloading():
    """The 3U CubeSat example with [wheels] and controller.kind = "wheels", magnetorquer unloading switched on
    from the start (on_fraction 0): the box plant takes the held dipole, the wheels hold the attitude."""
    from shiftmass.simulation.scenario import with_overrides

    base = load_scenario(REPO / "examples" / "lqr_cubesat.toml")
    given = copy.deepcopy(dict(base.given))
    given["wheels"] = {"capacity_nms": 5e-4, "max_speed_rpm": 6000.0, "max_torque_nm": 1e-4}
    given["controller"] = {"kind": "wheels", "rate_hz": 1.0, "unloading": "magnetorquers", "max_dipole_am2": 0.2,
                           "unload_on_fraction": 0.0, "unload_off_fraction": 0.0}
    scenario = with_overrides(parse_scenario(given, source="box"), {"orbit.duration_s": 900.0,
                                                                    "environment.wind": "corotation"})
    run = build_sample(scenario, 0)
    assert isinstance(run.plant, WheelPlant) and run.controller.dipole_output
    result = run.simulate()
    assert result.status == 0
    data = result_dataset(run.plant, result)
    dipole = data.dipole.values
    assert np.all(np.isfinite(dipole)) and 0.0 < np.abs(dipole).max() <= 0.2  # within the rod limit
    assert np.all(data.travel.values == 0.0)  # masses locked at home
    assert np.abs(data.wheel_momentum.values).max() > 0.0


def _example_with(wheels="keep", replace: bool = False, **controller) -> str:
    """The example's TOML with its [wheels] table replaced (None: removed) and controller keys changed (or the
    controller table replaced by ``controller``)."""
    import tomllib

    from shiftmass.simulation.scenario.sections import toml_value

    document = tomllib.loads(EXAMPLE.read_text())
    if wheels is None:
        del document["wheels"]
    elif wheels != "keep":
        document["wheels"] = wheels
    if replace:
        document["controller"] = controller
    else:
        document["controller"].update(controller)
    lines = []
    for name, content in document.items():
        for table in content if isinstance(content, list) else [content]:
            lines.append(f"[[{name}]]" if isinstance(content, list) else f"[{name}]")
            lines.extend(f"{key} = {toml_value(value)}" for key, value in table.items())
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("case, message", [
    ("negative capacity", "wheels.capacity_nms"),
    ("missing torque", "wheels.max_torque_nm"),
    ("no section", "controller.kind"),
    ("mesh host", "wheels"),
    ("magnetorquers without dipole", "controller.max_dipole_am2"),
    ("adaptive with wheels", "wheels"),
])
def test_bad_wheel_inputs_give_one_message_naming_the_key_and_exit_2(tmp_path, capsys, case, message):
    if case == "mesh host":
        (tmp_path / "mesh_6u").mkdir()
        shutil.copy(REPO / "examples" / "mesh_6u" / "six_u.stl", tmp_path / "mesh_6u")
        text = (REPO / "examples" / "mesh_6u.toml").read_text()
        text += "\n[wheels]\ncapacity_nms = 0.01\nmax_speed_rpm = 6000.0\nmax_torque_nm = 0.001\n"
    else:
        text = {
            "negative capacity": lambda: _example_with(dict(SPHERE_WHEEL_KEYS, capacity_nms=-0.01)),
            "missing torque": lambda: _example_with({"capacity_nms": 0.01, "max_speed_rpm": 6000.0}),
            "no section": lambda: _example_with(None),
            "magnetorquers without dipole": lambda: _example_with(unloading="magnetorquers"),
            "adaptive with wheels": lambda: _example_with(replace=True, kind="adaptive", rate_hz=1.0),
        }[case]()
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "campaign"
    assert main(["run", str(path), "--out", str(out), "--executor", "serial"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.startswith("shiftmass run: error: ")
    assert f": {message} " in captured.err or f": {message}:" in captured.err, captured.err
    assert "problems in the scenario" not in captured.err, captured.err  # one message
    assert not out.exists()
