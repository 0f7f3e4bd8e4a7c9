"""From a scenario to one simulated sample: build the plant, the on-board controller and the mass driver,
evaluate the truth environment on a grid, apply the sample's dispersions, run the compiled closed loop.

``simulate_sample(scenario, index)`` is a pure function of (scenario, index): the dispersions come from
``SeedSequence(seed, spawn_key=(index,))`` (``dispersions.draw_sample``). ``prepare(scenario)`` builds what
all samples share (the nominal environment track, the on-board density estimate); pass it as ``context``
when running many samples of one scenario in a process.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from shiftmass import aero
from shiftmass.kernels.rotations import euler321_from_dcm, quat_to_dcm
from shiftmass.models.control.adaptive import AdaptiveFeedback
from shiftmass.models.control.mass_driver import MassDriver
from shiftmass.models.control.wheels import WheelController
from shiftmass.models.control.lqr import ANGLE_ON, RATE_OFF, RATE_ON, MagneticLqr, design_magnetic_lqr
from shiftmass.models.control.pid_yaw import PidYaw, YawModel, design_pid, design_pid_for_bandwidth
from shiftmass.models.control.quaternion_feedback import (
    QuaternionFeedback,
    aerodynamic_natural_frequency,
    gains_from_bandwidth,
)
from shiftmass.models.environment.constants import MU_EARTH
from shiftmass.models.environment.flow import flow_angles, relative_velocity_orbit
from shiftmass.models.environment.frames import earth_angular_velocity_eci
from shiftmass.models.environment.track import EnvironmentSamples, EnvironmentTrack, environment_track
from shiftmass.models.mass import MassSystem, RigidHost
from shiftmass.simulation.closed_loop import Schedule, result_dataset, simulate
from shiftmass.models.control.sensors import PerfectSensors, Sensors
from shiftmass.simulation.dispersions import NOISE_STREAM, SampleDraw, draw_sample
from shiftmass.simulation.cubesat import BoxPlant
from shiftmass.simulation.python_controller import PythonController, load_function, simulate_python
from shiftmass.simulation.plants import Disturbances, SpherePlant, YawPlant
from shiftmass.simulation.scenario import (
    AdaptiveSpec,
    LqrSpec,
    PidYawSpec,
    PythonControllerSpec,
    QuaternionFeedbackSpec,
    Scenario,
    MeshHostSpec,
    WheelControllerSpec,
    SphereHostSpec,
    build_mass_system,
    build_orbit,
    build_surface_interaction,
    estimated_density,
    scenario_hash,
)
from shiftmass.simulation.tracks import body_quaternion, navigation_track, relative_flow_eci
from shiftmass.simulation.wheels import WheelPlant, design_wheel_controller

if TYPE_CHECKING:
    import xarray as xr


@dataclass(frozen=True)
class EngineContext:
    """What every sample of a scenario shares: the nominal environment track (used by the samples whose
    orbit, epoch and activity are not dispersed) and the controller's density estimate ρ̂ (kg/m³)."""

    scenario: Scenario
    nominal_track: EnvironmentTrack
    nominal_key: tuple
    density_estimate: float
    scenario_hash: str

    def serves(self, scenario: Scenario) -> bool:
        """True when this context was prepared for ``scenario`` (the same object or an equal copy, e.g. the
        one a worker process unpickled)."""
        return scenario is self.scenario or scenario_hash(scenario) == self.scenario_hash


def _environment_key(draw: SampleDraw) -> tuple:
    return (draw.epoch_offset_s, draw.argument_of_latitude_rad, draw.f107, draw.f107a, draw.ap, draw.atmosphere)


def _plant_class(scenario: Scenario):
    """The host plant's class (with ``[wheels]`` the plant is a :class:`WheelPlant` on it, see :func:`_plant`)."""
    if isinstance(scenario.host, MeshHostSpec):
        from shiftmass.simulation.mesh_host import MeshPlant  # ≈ 10 ms of imports only a mesh host needs

        return MeshPlant
    if not isinstance(scenario.host, SphereHostSpec):
        return BoxPlant
    return YawPlant if isinstance(scenario.controller, PidYawSpec) else SpherePlant


_CONTROLLER_CLASSES = ((LqrSpec, MagneticLqr), (QuaternionFeedbackSpec, QuaternionFeedback), (PidYawSpec, PidYaw),
                       (PythonControllerSpec, PythonController), (AdaptiveSpec, AdaptiveFeedback),
                       (WheelControllerSpec, WheelController))


def required_channels(scenario: Scenario) -> frozenset:
    """Optional environment channels (``track.OPTIONAL_CHANNELS``) the samples of ``scenario`` need: the union
    of what its plant (truth channels) and its controller (navigation channels) declare in their
    ``environment_channels``; a disturbance model that needs one (a residual magnetic dipole needs the IGRF
    field) adds it here from its scenario settings. Only these are evaluated along the track."""
    needed = set(_plant_class(scenario).environment_channels)
    for spec, controller in _CONTROLLER_CLASSES:
        if isinstance(scenario.controller, spec):
            needed |= controller.environment_channels
    if (isinstance(scenario.controller, (QuaternionFeedbackSpec, AdaptiveSpec))
            and scenario.controller.roll_actuator == "magnetorquers"):
        needed.add("magnetic_field")  # the magnetometer of the magnetorquers
    if any(c != 0.0 for c in scenario.disturbances.residual_dipole) or scenario.dispersions.residual_dipole is not None:
        needed.add("magnetic_field")  # the residual dipole's torque m × B needs the IGRF field
    return frozenset(needed)


TRACK_CACHE_BYTES = 64 * 2**20
"""Memory (bytes) a process keeps for the environment tracks it computed last (:func:`_track`)."""
_TRACKS: OrderedDict = OrderedDict()  # per process: track key → (EnvironmentTrack, bytes), least recent first


def _track_key(scenario: Scenario, draw: SampleDraw) -> tuple:
    """Everything :func:`_track` reads: the orbit and environment settings, the sample's environment draws
    (epoch, orbit phase, activity, truth atmosphere) and the channels. Not the design (host, masses,
    controller, aerodynamics): samples of design points that share these share the track."""
    return (scenario.orbit, scenario.environment, _environment_key(draw), draw.activity, required_channels(scenario))


def _track(scenario: Scenario, draw: SampleDraw) -> EnvironmentTrack:
    """Truth environment of one sample on the scenario's grid, covering the run plus two grid steps; only the
    optional channels the scenario needs (:func:`required_channels`).

    The last tracks computed in this process are kept (least recently used out first, at most
    :data:`TRACK_CACHE_BYTES`) and returned again for the same :func:`_track_key`: the same object, so the
    same bits as computing it again (e.g. sample i at every design point of a sweep that shares the orbit)."""
    key = _track_key(scenario, draw)
    kept = _TRACKS.get(key)
    if kept is not None:
        _TRACKS.move_to_end(key)
        return kept[0]
    orbit = build_orbit(scenario, draw.epoch_offset_s, draw.argument_of_latitude_rad)
    step = scenario.environment.track_step
    track = environment_track(orbit, scenario.orbit.duration + 2.0 * step, step, draw.activity,
                              scenario.environment.wind, draw.atmosphere or scenario.environment.atmosphere,
                              channels=required_channels(scenario))
    size = sum(value.nbytes for value in vars(track.samples).values() if isinstance(value, np.ndarray))
    _TRACKS[key] = (track, size)
    while _TRACKS and sum(entry[1] for entry in _TRACKS.values()) > TRACK_CACHE_BYTES:
        _TRACKS.popitem(last=False)
    return track


class _Held:
    """A key part that compares by identity and keeps its object alive (so its id is not reused meanwhile)."""

    __slots__ = ("item",)

    def __init__(self, item) -> None:
        self.item = item

    def __hash__(self) -> int:
        return id(self.item)

    def __eq__(self, other) -> bool:
        return isinstance(other, _Held) and other.item is self.item


SHARED_ENTRIES = 24
"""Pieces of a sample kept per process (:func:`_shared`): design points that share a sample's environment (e.g. the
sample at every mass fraction of a sweep, run in a row) take its scaled truth environment, truth and navigation
splines and sensor noise from here instead of building them again."""
_SHARED: OrderedDict = OrderedDict()
_SHARED_LOCK = threading.Lock()


def _shared(key: tuple, make):
    """``make()`` once per ``key`` among the last :data:`SHARED_ENTRIES` (the same object again: read it, do not
    modify it). ``key`` holds everything the result depends on (objects by identity through :class:`_Held`)."""
    with _SHARED_LOCK:
        kept = _SHARED.get(key)
        if kept is not None:
            _SHARED.move_to_end(key)
            return kept
    value = make()
    with _SHARED_LOCK:
        _SHARED[key] = value
        while len(_SHARED) > SHARED_ENTRIES:
            _SHARED.popitem(last=False)
    return value


def _scaled(samples: EnvironmentSamples, draw: SampleDraw) -> EnvironmentSamples:
    """The truth samples with the drawn density factor (mass and species densities) and HWM14 wind factor
    (co-rotation kept; the relative flow and its angles follow)."""
    if draw.density_scale == 1.0 and draw.wind_scale == 1.0:
        return samples
    wind = samples.wind_eci * draw.wind_scale
    air = samples.air_velocity_eci + (draw.wind_scale - 1.0) * samples.wind_eci
    v_rel = relative_velocity_orbit(samples.r_eci, samples.v_eci, air)
    speed, theta, psi = flow_angles(v_rel)
    return dataclasses.replace(samples, density=samples.density * draw.density_scale,
                               number_density=samples.number_density * draw.density_scale, wind_eci=wind,
                               air_velocity_eci=air, v_rel_orbit=v_rel, speed=speed, theta_flow=theta, psi_flow=psi)


def _tilted(axis: np.ndarray, tilt: float, azimuth: float) -> np.ndarray:
    """``axis`` turned by ``tilt`` (rad) towards the perpendicular direction at ``azimuth`` (rad)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    tilted = math.cos(tilt) * axis + math.sin(tilt) * (math.cos(azimuth) * e1 + math.sin(azimuth) * e2)
    return tilted / np.linalg.norm(tilted)


def stretched_inertia(inertia: np.ndarray, error) -> np.ndarray:
    """The inertia of a body whose second moments of mass ∫ r_i² dm along the B0 axes are (1 + e_i) times
    those of the body of ``inertia`` (the body stretched by √(1 + e_i) along axis i)."""
    inertia = np.asarray(inertia, dtype=float)
    second = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    scale = np.sqrt(1.0 + np.asarray(error, dtype=float))
    second = scale[:, None] * second * scale[None, :]
    return np.trace(second) * np.eye(3) - second


def truth_system(scenario: Scenario, draw: SampleDraw) -> MassSystem:
    """The mass model the plant flies: the nominal one (what the controller assumes) with the drawn host CoM
    offset δ (the CoM moves by δ in the structure, so in B0 the body and the rails move by −δ), host inertia
    error and rail misalignments.

    The inertia error stretches the host's mass distribution: the second moments J = ∫ r rᵀ dm = ½ tr(I) 𝟙 − I
    become S J S with S = diag(√(1 + e)) (e_i: relative error of ∫ r_i² dm), and I = tr(J) 𝟙 − J. J stays
    positive semidefinite, so every draw is a body that exists (the triangle inequality of the principal
    moments holds); scaling I itself would not be one for a flat host whose I_xx + I_yy ≈ I_zz."""
    system = build_mass_system(scenario)
    offset = np.asarray(draw.com_offset_m, dtype=float)
    if not (offset.any() or any(draw.inertia_error) or draw.axis_misalignment):
        return system
    host = system.host
    rigid = RigidHost(host.mass, stretched_inertia(host.inertia, draw.inertia_error),
                      np.asarray(host.reference_point, dtype=float) - offset)
    masses = []
    for n, mass in enumerate(system.masses):
        axis = mass.axis
        if n < len(draw.axis_misalignment):
            axis = _tilted(axis, *draw.axis_misalignment[n])
        masses.append(dataclasses.replace(mass, axis=axis, home=mass.home - offset))
    return MassSystem(rigid, tuple(masses))


def prepare(scenario: Scenario) -> EngineContext:
    """Set-up shared by all samples of ``scenario`` (one environment evaluation, one density estimate)."""
    nominal = draw_sample(scenario, 0)
    return EngineContext(scenario, _track(scenario, nominal), _environment_key(nominal), estimated_density(scenario),
                         scenario_hash(scenario))


def _plant(scenario: Scenario, draw: SampleDraw | None = None):
    """The plant plugin for the scenario's host and controller (the scenario checks they fit together): the
    truth of sample ``draw`` (mass model and residual dipole), or the nominal plant the controller assumes;
    with ``[wheels]`` the :class:`WheelPlant` carrying them on that host plant."""
    plant = _host_plant(scenario, draw)
    return plant if scenario.wheels is None else WheelPlant(plant, scenario.wheels.model())


def _host_plant(scenario: Scenario, draw: SampleDraw | None = None):
    """The host's plant plugin (:func:`_plant` without the wheels)."""
    host = scenario.host
    plant = _plant_class(scenario)
    system = build_mass_system(scenario) if draw is None else truth_system(scenario, draw)
    spec = scenario.disturbances
    dipole = tuple(spec.residual_dipole)
    if draw is not None:
        dipole = tuple(a + b for a, b in zip(dipole, draw.residual_dipole_am2))
    disturbances = Disturbances(spec.gravity_gradient, dipole, spec.solar_pressure, spec.reflectivity)
    if isinstance(host, MeshHostSpec):
        from shiftmass.simulation.mesh_host import MeshPlant, mesh_and_database

        mesh, database = mesh_and_database(host.mesh_file, host.mesh_unit, host.database_file)
        return MeshPlant(system, host.size, mu=disturbances.mu, disturbances=disturbances, mesh=mesh,
                         database=database)
    if plant is BoxPlant:
        return BoxPlant(system, host.size, mu=disturbances.mu, disturbances=disturbances)
    if plant is SpherePlant and isinstance(scenario.controller, WheelControllerSpec) and scenario.controller.max_dipole:
        return plant(system, host.radius, disturbances=disturbances, field_channels=True)  # dipole recorded
    return plant(system, host.radius, disturbances=disturbances)


def _truth_track(scenario: Scenario, plant, draw: SampleDraw, track: EnvironmentTrack):
    """The plant's truth channels with the truth aerodynamics: the (dispersed) fixed C_D, or Sentman with the
    sample's σ_a (Eqs. 23–28; for a sphere its C_D along the track, for a box per panel inside the loop)."""
    samples = track.samples
    fixed = scenario.aerodynamics.model == "fixed_cd"
    if isinstance(plant, BoxPlant):
        if fixed:
            return plant.truth_track(samples, drag_coefficient=draw.cd)
        return plant.truth_track(samples, build_surface_interaction(scenario, draw.accommodation))
    cd = sphere_drag_coefficient(scenario, draw, samples)
    if type(plant) in (SpherePlant, YawPlant):  # their truth channels: the area, the disturbances and the C_D
        signature = (type(plant), plant.reference_area, plant.disturbances, getattr(plant, "field_channels", False),
                     np.asarray(cd, dtype=float).tobytes())
        return _shared(("truth", _Held(samples), signature), lambda: plant.truth_track(samples, cd))
    return plant.truth_track(samples, cd)


def sphere_drag_coefficient(scenario: Scenario, draw: SampleDraw, samples: EnvironmentSamples):
    """The truth C_D of a sphere host: the sample's fixed value, or Sentman's along the track (Eqs. 23–28)."""
    if scenario.aerodynamics.model == "fixed_cd":
        return draw.cd
    interaction = build_surface_interaction(scenario, draw.accommodation)
    speed = np.linalg.norm(relative_flow_eci(samples), axis=1)
    return aero.sphere_cd(speed, samples.temperature, samples.number_density, interaction.accommodation,
                          interaction.wall_temperature, law=interaction.law.value, mixture=interaction.mixture.value)


_LQR_DESIGNS: dict[tuple, object] = {}  # per process: (scenario hash, ρ̂, |r0|) → the designed MagneticLqr
_LQR_DESIGNS_KEPT = 64


def _controller(scenario: Scenario, plant, density: float, r0: np.ndarray, v0: np.ndarray, scenario_key=None):
    """The on-board controller, designed from the estimate only (ρ̂, Ĉ_D, flow = inertial velocity) and the
    nominal ``plant``. The LQR design (two Riccati solutions) depends on the scenario, ρ̂ and |r0| only, so
    samples of one scenario (``scenario_key``, its hash) at the same |r0| share it: the same object, the
    same bits."""
    spec = scenario.controller
    plant = plant.base if isinstance(plant, WheelPlant) else plant
    if isinstance(spec, PythonControllerSpec):
        function = load_function(spec.function)
        if spec.parameters_from == "none":
            return PythonController(function)
        roll = "none" if isinstance(plant, BoxPlant) else "ideal"  # box and mesh plants: no ideal torquer
        defaults = {"quaternion_feedback": QuaternionFeedbackSpec(spec.rate, 2.0, 0.7, roll, None),
                    "lqr": LqrSpec(spec.rate, 0.2, RATE_ON, RATE_OFF, ANGLE_ON)}[spec.parameters_from]
        design = _controller(dataclasses.replace(scenario, controller=defaults), plant, density, r0, v0)
        return PythonController(function, design.parameters(), design.state())
    if isinstance(spec, LqrSpec):
        radius = float(np.linalg.norm(r0))
        key = None if scenario_key is None else (scenario_key, float(density), radius)
        design = _LQR_DESIGNS.get(key) if key is not None else None
        if design is None:
            design = design_magnetic_lqr(plant.system, plant.centre, plant.face_areas, density, scenario.estimate.cd,
                                         radius, spec.max_dipole, spec.rate_on, spec.rate_off, spec.angle_on,
                                         integral=spec.integral_action, period=spec.period)[0]
            if key is not None:
                if len(_LQR_DESIGNS) >= _LQR_DESIGNS_KEPT:
                    _LQR_DESIGNS.pop(next(iter(_LQR_DESIGNS)))
                _LQR_DESIGNS[key] = design
        return design
    if isinstance(spec, WheelControllerSpec):
        return design_wheel_controller(plant, plant.system, spec.period, scenario.wheels.model(),
                                       0.5 * density * scenario.estimate.cd, spec.unloading, spec.max_dipole,
                                       spec.bandwidth, spec.damping, spec.integral_time_factor,
                                       mass_gain=spec.mass_gain, magnetic_gain=spec.magnetic_gain,
                                       on_fraction=spec.on_fraction, off_fraction=spec.off_fraction,
                                       anti_windup=spec.anti_windup)
    speed = float(np.linalg.norm(v0))
    host = plant.system.host
    drag_scale = 0.5 * density * scenario.estimate.cd * plant.reference_area
    drag = drag_scale * speed**2
    if isinstance(spec, (QuaternionFeedbackSpec, AdaptiveSpec)):
        # box and mesh plants: the estimate's centre of pressure is the plant's (box centre, the mesh's
        # equivalent centre), d_p its distance behind the CoM; their magnetorquers take the dipole
        box_like = isinstance(plant, BoxPlant)
        centre = plant.centre if box_like else host.reference_point
        inertia = plant.system.inertia_about_com(np.zeros(plant.n_masses))
        omega_n = aerodynamic_natural_frequency(drag, -float(centre[0]) if box_like else host.d_c,
                                                max(inertia[1, 1], inertia[2, 2]))
        if spec.roll_actuator in ("none", "magnetorquers"):
            roll_limit = 0.0
        else:
            roll_limit = math.inf if spec.max_roll_torque is None else spec.max_roll_torque
        dipole = spec.max_dipole if spec.roll_actuator == "magnetorquers" else 0.0
        if isinstance(spec, AdaptiveSpec):
            return adaptive_controller(scenario, spec, plant, spec.bandwidth_factor * omega_n, drag_scale, speed,
                                       roll_limit, dipole)
        kp, kd = gains_from_bandwidth(spec.bandwidth_factor * omega_n, spec.damping)  # Eq. (44)
        return QuaternionFeedback(plant.system, kp, kd, centre, drag_scale, roll_limit, dipole, box_like)
    mass = plant.system.masses[0]
    model = YawModel.from_paper(host.inertia[2, 2], host.mass, mass.mass, mass.home[0], mass.home[1], drag, host.d_c)
    if spec.closed_loop_bandwidth_factor is None:
        kp, ki, kd = design_pid(model, spec.crossover_factor * model.natural_frequency, spec.phase_margin)
    else:
        kp, ki, kd = design_pid_for_bandwidth(model, spec.closed_loop_bandwidth_factor * model.natural_frequency,
                                              spec.phase_margin)
    return PidYaw(kp, ki, kd, spec.period, mass.s_min, mass.s_max,
                  math.inf if spec.anti_windup == "none" else None)


def adaptive_controller(scenario: Scenario, spec: AdaptiveSpec, plant, closed_loop_frequency: float,
                        drag_scale: float, speed: float, roll_limit: float, dipole: float) -> AdaptiveFeedback:
    """The adaptive law of the nominal ``plant`` (``models/control/adaptive.py``), starting from the mean-density
    ``drag_scale`` k₀ (kg/m); its estimate logged once per output interval (every update when the interval is
    not a whole number of controller periods)."""
    ratio = scenario.outputs.interval / spec.period
    log_every = max(1, round(ratio)) if abs(ratio - round(ratio)) <= 1e-9 * max(1.0, ratio) else 1
    rows = int(math.ceil(scenario.orbit.duration / spec.period)) // log_every + 1
    earth_rate = earth_angular_velocity_eci(np.array([scenario.orbit.epoch]))[0] if spec.corotation else np.zeros(3)
    design = AdaptiveFeedback.design(plant.system, plant.radius, closed_loop_frequency, spec.damping, drag_scale,
                                     speed, spec.adaptation_time * scenario.orbit.period, spec.rho_cd_range,
                                     spec.max_cop_offset, roll_limit, dipole, spec.period, log_every, rows, earth_rate,
                                     orbit_rate=2.0 * math.pi / scenario.orbit.period)
    # (A16) the disturbances the scenario's world has, fed forward from the nominal model: the gravity gradient
    # of the nominal inertia, the solar pressure on the nominal cross-section through the nominal CoP
    disturbances = scenario.disturbances
    return dataclasses.replace(design, gravity_parameter=MU_EARTH if disturbances.gravity_gradient else 0.0,
                               solar_area=plant.reference_area if disturbances.solar_pressure else 0.0)


def _initial_state(plant, draw: SampleDraw, r0: np.ndarray, v0: np.ndarray) -> np.ndarray:
    """Plant state from the drawn attitude and rate, both given relative to the orbit frame."""
    if isinstance(plant, YawPlant):
        r_ob = np.zeros((3, 3))
        quat_to_dcm(np.asarray(draw.q_OB, dtype=float), r_ob)
        angles = np.zeros(3)
        euler321_from_dcm(r_ob, angles)
        return plant.initial_state(angles[2], draw.initial_rate_rad_s[2])
    q_ib = body_quaternion(draw.q_OB, r0, v0)
    r_ib = np.zeros((3, 3))
    quat_to_dcm(q_ib, r_ib)
    orbit_rate = np.cross(r0, v0) / float(r0 @ r0)  # angular velocity of the orbit frame, ECI
    return plant.initial_state(q_ib, np.asarray(draw.initial_rate_rad_s) + r_ib.T @ orbit_rate)


@dataclass(frozen=True)
class SampleRun:
    """Everything one closed-loop run needs, ready for ``closed_loop.simulate``."""

    plant: object
    controller: object
    driver: MassDriver
    truth: object
    navigation: object
    initial_state: np.ndarray
    schedule: Schedule
    draw: SampleDraw
    sensors: object = None
    truth_samples: EnvironmentSamples | None = None

    def simulate(self, resume=None):
        """The closed-loop run (``closed_loop.RunResult``); ``resume``: the result of a shorter run of this sample
        to go on from (``closed_loop.simulate``; compiled controllers only)."""
        if isinstance(self.controller, PythonController):
            if resume is not None:
                raise ValueError("resume: a run with a Python controller cannot be continued; run it whole")
            return simulate_python(self.plant, self.controller, self.driver, self.truth, self.navigation,
                                   self.initial_state, self.schedule, sensors=self.sensors)
        return simulate(self.plant, self.controller, self.driver, self.truth, self.navigation, self.initial_state,
                        self.schedule, sensors=self.sensors, resume=resume)


def build_sample(scenario: Scenario, index: int, context: EngineContext | None = None,
                 draw: SampleDraw | None = None) -> SampleRun:
    """Plant, on-board controller, driver, tracks and initial state of sample ``index``; ``draw`` replaces
    the sample's dispersion draw (e.g. a fixed initial condition from a paper figure)."""
    if context is None or not context.serves(scenario):
        context = prepare(scenario)
    draw = draw_sample(scenario, index) if draw is None else draw
    track = context.nominal_track if _environment_key(draw) == context.nominal_key else _track(scenario, draw)
    plant = _plant(scenario, draw)
    samples = track.samples
    truth_samples = _shared(("scaled", _Held(samples), draw.density_scale, draw.wind_scale),
                            lambda: _scaled(samples, draw))
    r0, v0 = samples.r_eci[0], samples.v_eci[0]
    spec = scenario.driver
    schedule = Schedule(scenario.integrator.dt, scenario.orbit.duration, scenario.controller.period, spec.period,
                        scenario.outputs.interval)
    controller = _controller(scenario, _plant(scenario), context.density_estimate, r0, v0, context.scenario_hash)
    # a controller that feeds the solar pressure forward gets the on-board Sun ephemeris with the nominal C_R
    solar = getattr(controller, "solar_area", 0.0) > 0.0
    return SampleRun(
        plant=plant,
        controller=controller,
        driver=MassDriver(plant.system, spec.natural_frequency, spec.damping, spec.max_accel, spec.max_speed,
                          lag=scenario.sensors.driver_lag),
        truth=_truth_track(scenario, plant.base if isinstance(plant, WheelPlant) else plant, draw,
                           dataclasses.replace(track, samples=truth_samples)),
        navigation=_shared(("navigation", _Held(samples), solar, scenario.disturbances.reflectivity),
                           lambda: navigation_track(samples, scenario.disturbances.reflectivity if solar else None)),
        initial_state=_initial_state(plant, draw, r0, v0),
        schedule=schedule,
        draw=draw,
        sensors=sensors_for(scenario, draw, plant, schedule),
        truth_samples=truth_samples,
    )


DRAW_SCALARS = ("cd", "accommodation", "epoch_offset_s", "argument_of_latitude_rad", "f107", "f107a", "ap",
                "density_scale", "wind_scale")
DRAW_VECTORS = ("com_offset_m", "inertia_error", "residual_dipole_am2", "q_OB", "initial_rate_rad_s")


def draw_record(scenario: Scenario, draw: SampleDraw) -> dict:
    """The sample's draws as ``{"draw_<name>": float or vector}`` (NaN for a draw that does not apply;
    ``draw_atmosphere_msis21`` is 1 when the sample's truth atmosphere is NRLMSIS 2.1)."""
    record = {}
    for name in DRAW_SCALARS:
        value = getattr(draw, name)
        record[f"draw_{name}"] = np.nan if value is None else float(value)
    record["draw_atmosphere_msis21"] = float((draw.atmosphere or scenario.environment.atmosphere) == "nrlmsis2.1")
    for name in DRAW_VECTORS:
        record[f"draw_{name}"] = np.asarray(getattr(draw, name), dtype=float)
    return record


def run_sample(scenario: Scenario, index: int, context: EngineContext | None = None):
    """``(run, result)`` of sample ``index``: the :class:`SampleRun` and its ``closed_loop.RunResult`` (plain
    arrays; what a batch is assembled from without a dataset per sample)."""
    run = build_sample(scenario, index, context)
    return run, run.simulate()


def sensors_for(scenario: Scenario, draw: SampleDraw, plant, schedule: Schedule):
    """The sample's sensors: per-sample biases (σ × the draw's standard normals, fixed slots) and white noise
    per controller update from the noise stream ``SeedSequence(seed, spawn_key=(index, NOISE_STREAM))``
    (columns ``sensors.ERROR_COLUMNS``); :class:`PerfectSensors` when every error is zero."""
    spec = scenario.sensors
    if spec.perfect:
        return PerfectSensors()
    bias_std = np.repeat([spec.attitude_bias, spec.rate_bias, spec.magnetometer_bias], 3)
    noise_std = np.repeat([spec.attitude_noise, spec.rate_noise, spec.magnetometer_noise], 3)
    noise = np.zeros((1, 9))
    if np.any(noise_std > 0.0):
        updates = schedule.n_steps // schedule.steps("control_period", schedule.control_period) + 1
        seed, index = scenario.campaign.seed, int(draw.index)
        normals = _shared(("noise", seed, index, updates), lambda: np.random.default_rng(
            np.random.SeedSequence(seed, spawn_key=(index, NOISE_STREAM))).standard_normal((updates, 9)))
        noise = normals * noise_std
    return Sensors(bias_std * np.asarray(draw.sensor_normals), noise, spec.travel_resolution,
                   yaw=isinstance(plant, YawPlant))


def estimate_variables(scenario: Scenario, run: SampleRun, result) -> dict:
    """The adaptive law's estimate beside the truth, at the output times: ``rho_cd_estimate`` (ρ̂ Ĉ_D × r̂),
    ``rho_cd_truth`` (ρ C_D of the sample's truth environment) and ``cop_offset_estimate`` (δĉ, B0), each
    ``(dims, values, attrs)``; empty for the other controllers."""
    if not isinstance(run.controller, AdaptiveFeedback):
        return {}
    ratio, offset = run.controller.estimates_at(result.controller_state, result.times)
    scale = 2.0 / run.plant.reference_area  # k = ½ ρ C_D A_ref
    samples = run.truth_samples
    truth = samples.density * sphere_drag_coefficient(scenario, run.draw, samples)
    truth = np.interp(result.times, samples.t_s, np.broadcast_to(truth, samples.t_s.shape))
    ended = ~np.isfinite(result.rows[:, 0])
    truth[ended] = np.nan
    unit = {"units": "kg m-3"}
    return {
        "rho_cd_estimate": (("time",), scale * run.controller.drag_scale * ratio,
                            dict(unit, long_name="on-board estimate of density × drag coefficient")),
        "rho_cd_truth": (("time",), truth, dict(unit, long_name="truth density × drag coefficient")),
        "cop_offset_estimate": (("time", "axis"), offset, {
            "units": "m", "long_name": "on-board estimate of the centre-of-pressure offset from nominal, B0"}),
    }


def simulate_sample(scenario: Scenario, index: int, context: EngineContext | None = None) -> xr.Dataset:
    """Simulate sample ``index`` of ``scenario``; dims time × (axis | mass), attrs status, reason,
    failure_time, index and the draws (``draw_*``)."""
    run, result = run_sample(scenario, index, context)
    data = result_dataset(run.plant, result)
    data = data.assign(estimate_variables(scenario, run, result))
    data.attrs["index"] = int(index)
    data.attrs.update(draw_record(scenario, run.draw))
    return data
