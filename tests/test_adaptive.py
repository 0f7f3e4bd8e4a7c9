"""The adaptive controller (controller.kind = "adaptive", models/control/adaptive.py): Lyapunov function along
a trajectory of the exact model, projection bounds, validation, and the ρ C_D estimate and pointing error
under the realistic profile against quaternion feedback with the mean-density estimate."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shiftmass.kernels.interpolation import cubic_evaluate
from shiftmass.kernels.plugins import adaptive as kernel
from shiftmass.models.control import adaptive as law
from shiftmass.simulation.closed_loop import result_dataset
from shiftmass.simulation.campaign import assemble_batch, simulate_batch
from shiftmass.simulation.dispersions import draw_sample
from shiftmass.simulation.engine import build_sample, prepare, simulate_sample, truth_system
from shiftmass.simulation.scenario import ScenarioError, load_scenario, parse_scenario

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "adaptive_sphere.toml"


def _given():
    return copy.deepcopy(dict(load_scenario(EXAMPLE).given))


# ------------------------------------------------------------------------------------------- Lyapunov
def _exact_run(factor: float, orbits: float, instrument: bool = False, inertia_error: float = 0.0,
               com_offset=None, altitude_km=None, rails: bool = True, **controller):
    """A run whose truth is the controller's model structure: constant density (``factor`` × the estimate),
    air at rest in inertial space (the controller's flow: the inertial velocity), fixed C_D = Ĉ_D, no
    disturbances, perfect sensors and mass properties, ideal roll actuator; start 2° off the orbit frame.
    ``instrument``: the ratio's prediction term with the dither instrument (A14, the default law) instead of
    the gradient (A11) whose Lyapunov function (A5) the tests check; ``inertia_error``: the truth host's second
    moments of mass that much off the controller's (``engine.truth_system``), the only other difference;
    ``com_offset`` (m, B0): the truth host CoM that far from where the controller puts it (the structure and
    the rails −δ from it, ``engine.truth_system``); ``altitude_km`` replaces the example's; ``rails``: the
    rail-offset estimate of (A17)."""
    given = _given()
    given["scenario"]["profile"] = "none"
    given["environment"] = {"wind": "corotation"}
    given["aerodynamics"] = {"model": "fixed_cd", "cd": 2.2}
    given["orbit"]["duration_orbits"] = orbits
    if altitude_km is not None:
        given["orbit"]["altitude_km"] = altitude_km
    given["controller"].update(roll_actuator="ideal", corotation=False, **controller)
    given["controller"].pop("magnetorquer_dipole_am2")
    given["outputs"] = {"interval_s": 10.0}
    given["dispersions"] = {"inertia_error": inertia_error} if inertia_error else {}
    scenario = parse_scenario(given)
    context = prepare(scenario)
    draw = None if com_offset is None else dataclasses.replace(draw_sample(scenario, 0),
                                                                com_offset_m=tuple(float(c) for c in com_offset))
    run = build_sample(scenario, 0, context, draw=draw)
    samples = run.truth_samples
    exact = dataclasses.replace(samples, density=np.full_like(samples.density, factor * context.density_estimate),
                                air_velocity_eci=np.zeros_like(samples.air_velocity_eci))
    q_tilt = Rotation.from_rotvec(np.radians(2.0) * np.array([0.3, 0.6, -0.74]) / np.linalg.norm([0.3, 0.6, -0.74]))
    x, y, z, w = (Rotation.from_quat(np.r_[run.initial_state[1:4], run.initial_state[0]]) * q_tilt).as_quat()
    start = run.initial_state.copy()
    start[:4] = (w, x, y, z)
    # φ small: the roll actuator's share makes the rest exactly achievable by the masses (kernels/steering.py)
    controller = dataclasses.replace(run.controller, share_floor=0.01, instrument=instrument,
                                     rail_offset_estimate=rails)
    run = dataclasses.replace(run, truth=run.plant.truth_track(exact, 2.2), truth_samples=exact, initial_state=start,
                              controller=controller)
    return scenario, run


def _lyapunov(run, result, data, factor: float) -> np.ndarray:
    """V = ½ sᵀ I s + 2 k_q (1 − q₀) + ½ k₀ θ̃ᵀ Γ⁻¹ θ̃ (Eq. A5) at the output times, from the truth state
    and the controller's logged estimate (truth θ = (factor, 0))."""
    controller = run.controller
    gains = controller.gains()
    inertia = controller.inertia
    ratio, offset = controller.estimates_at(result.controller_state, result.times)
    eta = offset * ratio[:, None]
    gamma = np.array([gains["gamma_r"], gains["gamma_eta"], gains["gamma_eta"], gains["gamma_eta"]])
    nav = np.zeros(run.navigation.coefficients.shape[1])
    values = []
    for j, t in enumerate(result.times):
        cubic_evaluate(*run.navigation.as_kernel_tuple(), float(t), nav)
        r, v = nav[:3], nav[3:6]
        rate = np.linalg.norm(np.cross(r, v)) / (r @ r)  # orbit-frame rate, about −j
        roll, pitch, yaw = data.euler.values[j]
        r_ob = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()
        q = Rotation.from_matrix(r_ob).as_quat()
        q = -q if q[3] < 0.0 else q
        s = data.omega.values[j] - r_ob.T @ np.array([0.0, -rate, 0.0]) + gains["lam"] * q[:3]
        error = np.r_[ratio[j] - factor, eta[j]]
        values.append(0.5 * s @ inertia @ s + 2.0 * gains["k_q"] * (1.0 - q[3])
                      + 0.5 * controller.drag_scale * np.sum(error**2 / gamma))
    return np.array(values)


def test_lyapunov_function_does_not_increase_along_the_exact_model(monkeypatch):
    """(A7′), gradient form of the update (instrument off): with the model structure exact and nothing
    saturating, V is non-increasing up to the error of the discrete controller, the mass driver and RK4 and
    the estimate learns the truth (measured: r̂ 1 → 1.94, truth 2).

    The dither (A12) is a known torque outside (A4): its attitude excursion keeps s and q_v from falling below
    its own level, so V cannot fall to zero with it. The law's dither (0.25 of the travel) moves V by up to
    0.26 % of V₀ and leaves it at 3 % of V₀ after the orbit; the check flies 0.1 of the travel, whose
    torque is below the error of the discrete controller (max step 2.4e-6 V₀). The gyro low-pass of (A13), for
    a noisy gyro, is a lag outside (A5)–(A7′) (with it the largest step is 3e-5 V₀); the check, with perfect
    sensors, flies without it, and without the rail-offset estimate of (A17) and its second dither tone (a
    prediction-error gradient of a parameter V does not hold, with a torque of its own: max step 1.5e-12 against
    the 1.5e-13 allowed). It flies the prediction rate ω_d/3 (``SEPARATION`` 3, the law's before the noise
    averaging of docs/controllers.md; (A7′) holds for any rate): with the law's ω_d/6 the orbit ends at r̂ 1.81
    and V at 3 % of V₀, still falling."""
    monkeypatch.setattr(law, "SEPARATION", 3.0)
    factor = 2.0
    scenario, run = _exact_run(factor, 1.0)
    small = run.controller.dither * 0.1 / law.DITHER  # 0.1 of the travel
    run = dataclasses.replace(run, controller=dataclasses.replace(run.controller, dither=small, rate_filter=False,
                                                                   rail_offset_estimate=False))
    result = run.simulate()
    assert result.status == 0
    data = result_dataset(run.plant, result)
    values = _lyapunov(run, result, data, factor)
    steps = np.diff(values)
    assert steps.max() <= 1e-5 * values[0], (steps.max(), values[0])
    assert steps[steps > 0.0].sum() <= 1e-3 * (values[0] - values[-1])
    assert values[-1] < 0.01 * values[0]
    assert result.controller_state[5] == 0.0  # no allocation shortfall at the end (masses unsaturated)
    ratio, _ = run.controller.estimates_at(result.controller_state, result.times)
    assert ratio[-1] == pytest.approx(factor, rel=0.05)


def test_instrument_form_learns_the_truth_of_the_exact_model():
    """The default law (A14: the ratio's prediction term correlates the error with the known dither lever
    instead of the measured one) gives up the strict V̇ ≤ 0 of (A7′) but on the exact model still learns
    r = 2 from 1 within one orbit (measured 1.984 with the second dither tone and the rail-offset estimate of
    A17, 1.995 without them; 1.88 while r̂ kept its tracking term, A14) with the CoP offset at zero (truth 0)."""
    scenario, run = _exact_run(2.0, 1.0, instrument=True)
    result = run.simulate()
    assert result.status == 0
    ratio, offset = run.controller.estimates_at(result.controller_state, result.times)
    assert ratio[0] == pytest.approx(1.0, abs=0.01)
    assert ratio[-1] == pytest.approx(2.0, rel=0.01)
    assert np.abs(offset[-1]).max() <= 1e-4  # 0.1 mm against the 7.5 mm CoM–CoP distance


@pytest.mark.parametrize("error", (-0.1, 0.1))
def test_the_estimate_carries_the_inertia_error(error):
    """Observability: the attitude motion measures torque/inertia, so on the exact model with the truth host's
    second moments (1 + e) times the controller's the estimate converges to r I_controller/I_truth, not to r
    (3 orbits; measured 2.214 for e = −0.1, 1.811 for e = +0.1 against 2.222 and 1.818).
    With the realistic 5 % 1σ per second moment (≈ 3.5 % 1σ on a transverse inertia) this alone puts about
    one sample in 200 outside 10 % at any altitude (sample 2 of examples/adaptive_sphere.toml: −9.7 %)."""
    scenario, run = _exact_run(2.0, 3.0, instrument=True, inertia_error=error)
    result = run.simulate()
    assert result.status == 0
    n = run.plant.n_masses
    scale = np.diag(run.controller.inertia) / np.diag(run.plant.system.inertia_about_com(np.zeros(n)))
    assert scale == pytest.approx(1.0 / (1.0 + error), rel=0.02)  # the masses' share is not stretched
    ratio, _ = run.controller.estimates_at(result.controller_state, result.times)
    assert ratio[-1] == pytest.approx(2.0 * scale.mean(), rel=0.01)
    assert ratio[-1] == pytest.approx(2.0 * run.controller.identifiable(run.plant.system), rel=0.01)
    assert abs(ratio[-1] / 2.0 - 1.0) > 0.07  # the bias is the inertia's, not hidden by the tolerance


# ------------------------------------------------------------------------------- reaction of the rails (A17)
def _relative_momentum(system, travels, rates) -> np.ndarray:
    """Σ_i m_i (r_i − c) × (ṙ_i − ċ) over the host (CoM at the body origin, at rest in B0) and the point masses
    at ``travels`` moving at ``rates`` along their rails, written here from the definition (kg·m²/s)."""
    parts = [(system.host.mass, np.zeros(3), np.zeros(3))]
    for mass, s, v in zip(system.masses, travels, rates):
        axis = np.asarray(mass.axis, dtype=float)
        parts.append((mass.mass, np.asarray(mass.home, dtype=float) + s * axis, v * axis))
    total = sum(m for m, _, _ in parts)
    centre = sum(m * r for m, r, _ in parts) / total
    drift = sum(m * v for m, _, v in parts) / total
    return sum(m * np.cross(r - centre, v - drift) for m, r, v in parts)


def test_rail_reaction_is_the_offset_cross_the_push():
    """(A17)'s closed form against the definition of the relative angular momentum: for the truth host CoM
    δ from where the controller puts it (``engine.truth_system``: structure and rails −δ), the relative
    momentum of the masses moving on their rails differs from the nominal one by −(M_h/M) δ × P,
    P = Σ m_n a_n ṡ_n, whatever the travels and rates (1e-12 relative)."""
    given = _given()
    given["scenario"]["profile"] = "none"
    given["dispersions"] = {}
    scenario = parse_scenario(given)
    offset = np.array([2e-3, -1.2e-3, 0.7e-3])
    truth = truth_system(scenario, dataclasses.replace(draw_sample(scenario, 0), com_offset_m=tuple(offset)))
    nominal = build_sample(scenario, 0).controller.system
    host_fraction = (nominal.total_mass - sum(mass.mass for mass in nominal.masses)) / nominal.total_mass
    rng = np.random.default_rng(7)
    for _ in range(20):
        travels = rng.uniform(-0.05, 0.05, len(nominal.masses))
        rates = rng.uniform(-2e-3, 2e-3, len(nominal.masses))
        push = sum(mass.mass * np.asarray(mass.axis) * v for mass, v in zip(nominal.masses, rates))
        difference = _relative_momentum(truth, travels, rates) - _relative_momentum(nominal, travels, rates)
        expected = -host_fraction * np.cross(offset, push)
        assert np.abs(expected).max() > 1e-9  # a real reaction: ~1e-7 kg·m²/s
        np.testing.assert_allclose(difference, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_rail_offset_along_the_flow_biases_rho_cd_unless_estimated():
    """The exact model (truth r = 2) with the truth host CoM 2 mm along the flow from where the controller puts
    it: masses accelerating on rails that miss the CoM make the host rotate, a torque the one-tone dither cannot
    tell from a larger ρ C_D (it adds ω_d² M_h δ_x/(k₀|f|) to the apparent r at 450 km). Without the rail-offset
    estimate r̂ reads ≥ 15 % high after 3 orbits (measured 1.207 of the truth; 1.279 for a truth of 1.5); with
    (A17) it is within 1 % (measured 1.004) and δ̂ along the flow within 5 % of the 2 mm (measured 2.035 mm)."""
    readings = {}
    for estimate in (False, True):
        scenario, run = _exact_run(2.0, 3.0, instrument=True, com_offset=(2e-3, 0.0, 0.0), altitude_km=450.0,
                                   rails=estimate)
        result = run.simulate()
        assert result.status == 0
        ratio, _ = run.controller.estimates_at(result.controller_state, result.times)
        readings[estimate] = (ratio[-1] / 2.0, run.controller.rail_offset(result.controller_state))
    assert readings[False][0] >= 1.15, readings
    assert readings[True][0] == pytest.approx(1.0, abs=0.01), readings
    assert readings[True][1][0] == pytest.approx(2e-3, rel=0.05), readings
    np.testing.assert_array_equal(readings[False][1], 0.0)  # no estimate without (A17)


# ------------------------------------------------------------------------------------------ projection
def test_projection_keeps_the_estimate_inside_its_bounds():
    """A truth at 2× the estimate with the range capped at 1.2: the estimate reaches the cap and never
    leaves [0.8, 1.2] ρ̂ Ĉ_D; each CoP-offset component stays within r_max × max_cop_offset."""
    scenario, run = _exact_run(2.0, 0.5, rho_cd_range=[0.8, 1.2], max_cop_offset_m=1e-4)
    result = run.simulate()
    rows = result.controller_state[kernel.HEADER:].reshape(-1, kernel.LOG_WIDTH)
    rows = rows[np.isfinite(rows[:, 0])]
    assert rows.shape[0] > 100
    assert rows[:, 0].min() >= 0.8 and rows[:, 0].max() <= 1.2
    assert rows[:, 0].max() == pytest.approx(1.2)
    assert np.abs(rows[:, 1:]).max() <= 1.2 * 1e-4 * (1.0 + 1e-12)


def test_projection_keeps_rho_cd_positive_under_a_violent_error():
    """One kernel update with an absurd rate error: r̂ is clipped to r_min > 0, never below."""
    scenario, run = _exact_run(1.0, 0.1)
    controller = run.controller
    p, state = controller.parameters(), controller.state()
    nav = np.zeros(run.navigation.coefficients.shape[1])
    cubic_evaluate(*run.navigation.as_kernel_tuple(), 0.0, nav)
    y = run.initial_state.copy()
    command = np.zeros(run.plant.input_size())
    for sign in (1.0, -1.0):
        for _ in range(5):
            y[4:7] = sign * np.array([0.3, -0.5, 0.4])
            y[7:7 + run.plant.n_masses] = sign * 0.1
            controller.kernel(0.0, y, nav, p, state, command)
            low, high = controller.ratio_bounds
            assert low <= state[0] <= high
    assert state[0] > 0.0


# --------------------------------------------------------------------------- known disturbances (A16)
def _inertia_about_com(system, travels) -> np.ndarray:
    """Inertia (kg·m²) of the host and point masses about the system CoM at ``travels``, written here from the
    parallel-axis theorem: I = Σ_k (I_k + m_k (|r_k|² 1 − r_k r_kᵀ)) − M (|c|² 1 − c cᵀ), c = Σ m_k r_k / M,
    the host's CoM at the body origin."""
    host = system.host
    parts = [(host.mass, np.zeros(3), np.asarray(host.inertia, dtype=float))]
    for mass, s in zip(system.masses, travels):
        own = np.zeros((3, 3)) if mass.inertia is None else np.asarray(mass.inertia, dtype=float)
        parts.append((mass.mass, np.asarray(mass.home, dtype=float) + s * np.asarray(mass.axis, dtype=float), own))
    total = sum(m for m, _, _ in parts)
    centre = sum(m * r for m, r, _ in parts) / total
    about = sum(own + m * (r @ r * np.eye(3) - np.outer(r, r)) for m, r, own in parts)
    return about - total * (centre @ centre * np.eye(3) - np.outer(centre, centre))


def test_known_disturbance_torque_is_the_nominal_gravity_gradient_plus_solar_pressure():
    """(A16) against closed forms written here: 3μ/|r|⁵ r_B × (J r_B) with the controller's nominal inertia about
    the system CoM at the measured travels (:func:`_inertia_about_com`) and the ECI position of the ephemeris,
    plus (c₀ − S/M) × F☉ with F☉ = −(S☉/c)(1 AU/d)² C_R π R² ŝ in sunlight and 0 in eclipse, at a tilted
    attitude and displaced masses; to 1e-9 relative (the Sun comes from the splined navigation channels)."""
    from shiftmass.models.environment.constants import ASTRONOMICAL_UNIT, MU_EARTH, SOLAR_IRRADIANCE_1AU, SPEED_OF_LIGHT

    given = _given()
    given["orbit"].update(altitude_km=450.0, duration_orbits=1.0)
    scenario = parse_scenario(given)
    run = build_sample(scenario, 0, prepare(scenario))
    controller, samples = run.controller, run.truth_samples
    assert controller.gravity_parameter == MU_EARTH and controller.solar_area == pytest.approx(np.pi * 0.25**2)
    lit = np.flatnonzero(samples.shadow_margin > 1e5)[3]
    dark = np.flatnonzero(samples.shadow_margin < -1e5)[3]
    rng = np.random.default_rng(5)
    for index, sunlit in ((lit, True), (dark, False)):
        t = float(samples.t_s[index])
        nav = np.zeros(run.navigation.coefficients.shape[1])
        cubic_evaluate(*run.navigation.as_kernel_tuple(), t, nav)
        y = run.initial_state.copy()
        q = Rotation.from_rotvec(rng.normal(0.0, 0.3, 3)).as_quat()
        y[:4] = (q[3], q[0], q[1], q[2])
        travels = rng.uniform(-0.05, 0.05, run.plant.n_masses)
        y[7:7 + run.plant.n_masses] = travels
        y[4:7] = rng.normal(0.0, 1e-3, 3)  # a tumble, so the gyroscopic torque is not negligible
        state = controller.state()
        controller.kernel(t, y, nav, controller.parameters(), state, np.zeros(run.plant.input_size()))
        r_bi = Rotation.from_quat(q).as_matrix().T  # ECI → body
        r_b = r_bi @ samples.r_eci[index]
        inertia = _inertia_about_com(controller.system, travels)
        assert np.abs(inertia - controller.inertia).max() > 1e-4 * np.abs(inertia).max()  # the travels count
        expected = 3.0 * MU_EARTH / np.linalg.norm(r_b) ** 5 * np.cross(r_b, inertia @ r_b)
        if sunlit:
            to_sun = samples.sun_eci[index] - samples.r_eci[index]
            d = np.linalg.norm(to_sun)
            force = -(SOLAR_IRRADIANCE_1AU / SPEED_OF_LIGHT) * (ASTRONOMICAL_UNIT / d) ** 2 \
                * scenario.disturbances.reflectivity * np.pi * 0.25**2 * (r_bi @ to_sun) / d
            lever = controller.centre - controller.system.first_moment(travels) / controller.system.total_mass
            expected = expected + np.cross(lever, force)
            assert np.linalg.norm(np.cross(lever, force)) > 0.1 * np.linalg.norm(expected)  # both parts count
        known = state[kernel.KNOWN:kernel.KNOWN + 3]
        np.testing.assert_allclose(known, expected, rtol=1e-9, atol=1e-9 * np.linalg.norm(expected))
        # (A10) on the first update: the momentum filter starts at J(s) ω and the known-torque filter takes
        # α (ω × J(s) ω − τ_known) (no complement torque held yet), with J(s) the same inertia at the travels
        omega = y[4:7]
        np.testing.assert_allclose(state[kernel.FILTERS:kernel.FILTERS + 3], inertia @ omega, rtol=1e-12)
        alpha = controller.parameters()[27]
        gyroscopic = np.cross(omega, inertia @ omega) - known
        np.testing.assert_allclose(state[kernel.FILTERS + 3:kernel.FILTERS + 6], alpha * gyroscopic, rtol=1e-9,
                                   atol=1e-12 * np.linalg.norm(gyroscopic))


# ------------------------------------------------------------------------------------------ validation
@pytest.mark.parametrize(("key", "value", "message"), [
    ("rho_cd_range", [2.0, 5.0], r"controller\.rho_cd_range = \[2\.0, 5\.0\]: expected \[low, high\] with low ≤ 1 ≤ high"),
    ("rho_cd_range", [0.0, 5.0], r"controller\.rho_cd_range"),
    ("adaptation_time_orbits", -1.0, r"controller\.adaptation_time_orbits = -1\.0"),
    ("max_cop_offset_m", 0.5, r"controller\.max_cop_offset_m = 0\.5: must be ≤ host\.radius_m = 0\.25 m"),
    ("share", 1.0, r"controller\.share = 1\.0: unknown key"),
])
def test_bad_controller_parameters_give_one_clear_message(key, value, message):
    given = _given()
    given["controller"][key] = value
    with pytest.raises(ScenarioError, match=message) as error:
        parse_scenario(given)
    assert len(error.value.issues) == 1


def test_adaptive_keys_only_apply_to_the_adaptive_controller():
    given = _given()
    given["controller"]["kind"] = "quaternion_feedback"
    with pytest.raises(ScenarioError, match=r"controller\.adaptation_time_orbits.*only allowed when controller\.kind"):
        parse_scenario(given)


# ------------------------------------------------------------------------- realistic profile, 250–450 km
ALTITUDES = (250.0, 350.0, 400.0, 450.0)
SAMPLES = 4
ORBITS = 6.0


@pytest.fixture(scope="module")
def realistic_runs():
    """Adaptive and quaternion feedback (mean-density estimate, same masses and magnetorquers) on the same
    samples (common random numbers: same seed, same draws) at each altitude, 6 orbits, with the sample's
    identifiable factor."""
    runs = {}
    for altitude in ALTITUDES:
        given = _given()
        given["orbit"].update(altitude_km=altitude, duration_orbits=ORBITS)
        adaptive = parse_scenario(given)
        given["controller"] = {"kind": "quaternion_feedback", "rate_hz": 1.0, "bandwidth_factor": 2.0,
                               "damping": 0.7, "roll_actuator": "magnetorquers", "magnetorquer_dipole_am2": 0.2}
        feedback = parse_scenario(given)
        context = prepare(adaptive)
        runs[altitude] = [(simulate_sample(adaptive, i, context), simulate_sample(feedback, i),
                           _identifiable(adaptive, i, context)) for i in range(SAMPLES)]
    return runs


def _identifiable(scenario, index, context) -> float:
    """What a torque-based estimate of sample ``index`` can converge to, as a factor on the truth: the
    controller's over the truth host's transverse moment of inertia (mean of pitch and yaw), the law measuring
    torque/inertia (test_the_estimate_carries_the_inertia_error). 1.008, 0.990, 1.08 and 0.99 for samples
    0–3 (sample 2's host is 9.7 % lighter about pitch than the controller assumes)."""
    run = build_sample(scenario, index, context)
    return run.controller.identifiable(run.plant.system)


def _last_orbit(data, period):
    return data.time.values >= data.time.values[-1] - period


@pytest.mark.parametrize("altitude", ALTITUDES)
def test_rho_cd_estimate_converges_within_ten_percent(realistic_runs, altitude):
    """The estimate starts from the mean-density value, off by the sample's solar-activity, atmosphere-model
    and density-scale draws (0.38–0.69 of the truth here); over the last of 6 orbits its mean, over the truth's
    mean times what the law can identify (r I_controller/I_truth, :func:`_identifiable`: physics, the attitude
    motion measures torque/inertia), is within 10 % (the truth varies along the orbit; 4 orbits are not
    always enough from 0.4) within 10 % of the truth itself, and within 5 % of what it can identify. Measured
    over the identifiable value, samples 0–3: 0.98, 0.98, 0.98, 0.98 at 250 km, 0.99, 0.99, 0.98, 1.01 at
    350 km, 0.99, 0.99, 0.99, 1.02 at 400 km and 0.99, 0.98, 1.00, 0.97 at 450 km (identifiable 1.008, 0.990,
    1.08, 0.99; over the truth 0.96–1.08), with the rail-offset estimate of (A17) and the prediction rate
    ω_d/6 (A11). Before them 450 km read 0.99, 0.94, 1.07, 1.03; before J(s) in (A10), the gyro low-pass of
    (A13), r̂ by the prediction term alone (A14) and the 0.25 dither (A12) it read 0.94, 0.89, 1.14, 1.27
    (docs/controllers.md)."""
    period = load_scenario(EXAMPLE).orbit.period
    for adaptive, _, identifiable in realistic_runs[altitude]:
        _assert_converged(adaptive, identifiable, period)


def _assert_converged(adaptive, identifiable, period, far: bool = True) -> float:
    """Last-orbit mean estimate within 10 % of the truth and 5 % of the identifiable value; ``far``: from more
    than 25 % off at the start. Returns the start over the truth."""
    assert adaptive.attrs["status"] == 0
    last = _last_orbit(adaptive, period)
    estimate, truth = adaptive.rho_cd_estimate.values, adaptive.rho_cd_truth.values
    reading = (estimate[0] / truth[last].mean(), estimate[last].mean() / truth[last].mean(), identifiable)
    assert not far or abs(reading[0] - 1.0) > 0.25, reading  # a real test: far off at the start
    assert abs(reading[1] - 1.0) <= 0.10, reading
    assert abs(reading[1] / identifiable - 1.0) <= 0.05, reading
    return reading[0]


def test_rho_cd_estimate_converges_in_twelve_samples_at_450_km():
    """Samples 4–11 at 450 km (0–3 are above), where the dither's torque is smallest against the torques the
    model leaves out: each within 10 % of the truth and 5 % of its identifiable value over the last of 6 orbits
    (measured 0.97–1.03 of the identifiable value; before the rail-offset estimate of (A17) sample 6, whose
    host CoM sits −0.47 mm along the roll axis from the controller's (δ̂_x −0.53 mm), read 0.88, and before the prediction rate ω_d/6
    sample 11, a density 0.28 of the estimate with the profile's 10″ star-tracker noise, read 1.26–1.43)."""
    given = _given()
    given["orbit"].update(altitude_km=450.0, duration_orbits=ORBITS)
    scenario = parse_scenario(given)
    context = prepare(scenario)
    starts = [_assert_converged(simulate_sample(scenario, index, context), _identifiable(scenario, index, context),
                                scenario.orbit.period, far=False) for index in range(SAMPLES, 12)]
    assert sum(abs(start - 1.0) > 0.25 for start in starts) >= 4, starts  # half start far off: 0.55, 0.64, 0.32, 3.58


@pytest.mark.parametrize("altitude", ALTITUDES)
def test_pointing_no_worse_than_quaternion_feedback(realistic_runs, altitude):
    """RMS attitude error (all axes) over the last orbit: adaptive ≤ quaternion feedback, sample by sample
    summed over the samples (same draws for both)."""
    period = load_scenario(EXAMPLE).orbit.period
    adaptive_rms, feedback_rms = [], []
    for adaptive, feedback, _ in realistic_runs[altitude]:
        assert feedback.attrs["status"] == 0
        for data, store in ((adaptive, adaptive_rms), (feedback, feedback_rms)):
            euler = data.euler.values[_last_orbit(data, period)]
            store.append(np.sqrt(np.mean(euler**2)))
    assert np.mean(adaptive_rms) <= np.mean(feedback_rms), (np.degrees(adaptive_rms), np.degrees(feedback_rms))


CLEAN_SENSORS = {key: 0.0 for key in ("attitude_noise_arcsec", "attitude_bias_arcsec", "rate_noise_deg_s",
                                      "rate_bias_deg_h", "magnetometer_noise_nt", "magnetometer_bias_nt",
                                      "travel_resolution_m", "driver_lag_s")}


@pytest.mark.parametrize("altitude", (350.0, 450.0))
def test_residual_dipole_estimate_finds_the_drawn_dipole(altitude):
    """(A15): with the residual dipole (1 mA·m² 1σ per axis, twice the realistic profile's) the only
    unmodelled torque (no wind, exact mass properties and sensors, no gravity gradient or solar pressure),
    the estimate μ̂ after 4 orbits is within 35 % of the drawn dipole (|μ̂ − μ|/|μ|; measured 0.03–0.26, the
    along-field component the slowest) for both samples; μ̂ starts at zero (100 %)."""
    given = _given()
    given["orbit"].update(altitude_km=altitude, duration_orbits=4.0)
    given["disturbances"] = {"gravity_gradient": False, "solar_pressure": False}
    given["environment"] = {"wind": "corotation"}
    given["sensors"] = dict(CLEAN_SENSORS)
    given.setdefault("dispersions", {}).update(
        com_offset_m=0.0, inertia_error=0.0, axis_misalignment_deg=0.0,
        residual_dipole_am2={"distribution": "normal", "mean": 0.0, "std": 0.001})
    scenario = parse_scenario(given)
    context = prepare(scenario)
    for index in range(2):
        run = build_sample(scenario, index, context)
        result = run.simulate()
        assert result.status == 0
        truth = np.asarray(run.draw.residual_dipole_am2)
        estimate = result.controller_state[kernel.DIPOLE:kernel.DIPOLE + 3]
        assert np.linalg.norm(truth) > 5e-4
        assert np.linalg.norm(estimate - truth) <= 0.35 * np.linalg.norm(truth), (estimate, truth)


def test_estimate_channels_are_recorded_in_samples_and_batches():
    """The per-sample datasets and the campaign batches carry the estimate beside the truth, the same bits."""
    import xarray as xr

    scenario = parse_scenario({**_given(), "orbit": {"altitude_km": 300.0, "duration_orbits": 0.2}})
    samples = [simulate_sample(scenario, index) for index in (0, 1)]
    for data in samples:
        assert {"rho_cd_estimate", "rho_cd_truth", "cop_offset_estimate"} <= set(data.data_vars)
        assert data.rho_cd_estimate.attrs["units"] == "kg m-3"
        assert np.all(np.isfinite(data.rho_cd_estimate.values)) and np.all(np.isfinite(data.rho_cd_truth.values))
        # the estimate starts from the mean-density one: ρ̂ Ĉ_D
        assert data.rho_cd_estimate.values[0] == pytest.approx(prepare(scenario).density_estimate * 2.2, rel=1e-3)
    xr.testing.assert_identical(simulate_batch(scenario, 0, 2), assemble_batch(samples, np.arange(2)))


def test_gyro_low_pass_stops_the_noise_from_jittering_the_masses():
    """(A13): at 400 km for the low-activity sample 3 (F10.7a 112) the gyro's white noise (0.0025°/s per 1 s
    sample) went through κ I s into the travels: the 1 s travel increments had a standard deviation of ~10 mm
    (measured 11.4, 9.4 mm), 30 times the dither's own ~0.3 mm/s, and biased ρ̂ C_D low by up to 17 %. The
    low-pass τ_w = 0.1/ω_cl passes √(T/(2 τ_w)) ≈ 1/16 of a white noise's standard deviation (T = 1 s,
    ω_cl ≈ 8e-4 rad/s); measured 0.8, 1.0 mm. The check: at least 5× smaller, on the same sample and noise."""
    from shiftmass.simulation.closed_loop import output_arrays

    given = _given()
    given["orbit"].update(altitude_km=400.0, duration_orbits=0.2)
    given["outputs"] = {"interval_s": 1.0}
    scenario = parse_scenario(given)
    context = prepare(scenario)
    spread = {}
    for on in (True, False):
        run = build_sample(scenario, 3, context)
        run = dataclasses.replace(run, controller=dataclasses.replace(run.controller, rate_filter=on))
        result = run.simulate()
        assert result.status == 0
        spread[on] = np.diff(output_arrays(run.plant, result)["travel"], axis=0).std(axis=0)
    assert np.all(spread[False] > 5e-3), spread  # the jitter is there without the low-pass
    assert np.all(spread[True] < spread[False] / 5.0), spread
