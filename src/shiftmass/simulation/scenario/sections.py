"""Typed scenario objects: one small frozen dataclass per section under :class:`Scenario`, all SI.

Built by ``scenario.parse_scenario`` from a validated file; the file's units (km, deg, h, Hz, days) are
converted once on the way in. Vectors are tuples so that the objects compare and hash by value.
Dispersed quantities are :class:`Fixed`, :class:`Uniform` or truncated :class:`Normal` distributions,
each sampled through its inverse CDF from one uniform variate (``dispersions.py``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from statistics import NormalDist

import numpy as np

from shiftmass.models.aero.gas import SurfaceInteraction
from shiftmass.models.control.wheels import ReactionWheels
from shiftmass.models.environment.activity import SolarActivity
from shiftmass.models.mass import RigidHost, ShiftingMass, SphereHost
from shiftmass.simulation.scenario.values import Number

_SMALLEST_PROBABILITY = 2.0**-53
"""Inverse-CDF probabilities are kept in [2⁻⁵³, 1 − 2⁻⁵³] (a uniform variate of 0 would map to −∞)."""
_STANDARD_NORMAL = NormalDist()


def ndtr(x: float) -> float:
    """Standard normal CDF Φ(x) = erfc(−x/√2)/2, accurate in both tails (the standard library: no scipy.special
    import, ≈ 0.1–0.2 s, on the path of every sample draw); 0 and 1 at ∓∞."""
    return 0.5 * math.erfc(-x / math.sqrt(2.0))


def ndtri(probability: float) -> float:
    """Standard normal quantile Φ⁻¹(p) for p in (0, 1) (``statistics.NormalDist``: Wichura's AS 241, ≈ 1e-16
    relative)."""
    return _STANDARD_NORMAL.inv_cdf(probability)


# ------------------------------------------------------------------------------------------ distributions
@dataclass(frozen=True)
class Fixed:
    """A quantity that is not dispersed."""

    value: float

    def quantile(self, u: float) -> float:
        """The value, whatever the uniform variate ``u``."""
        return self.value


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high]."""

    low: float
    high: float

    def quantile(self, u: float) -> float:
        """Inverse CDF at ``u`` in [0, 1)."""
        return self.low + u * (self.high - self.low)


@dataclass(frozen=True)
class Normal:
    """Normal(mean, std) truncated to [low, high] (the physical range), sampled by inverse CDF: one uniform
    variate per draw, no rejection loop and no probability piled up at the bounds."""

    mean: float
    std: float
    low: float = -math.inf
    high: float = math.inf

    def quantile(self, u: float) -> float:
        """Inverse CDF of the truncated normal at ``u`` in [0, 1)."""
        lower = ndtr((self.low - self.mean) / self.std)
        upper = ndtr((self.high - self.mean) / self.std)
        probability = min(max(lower + u * (upper - lower), _SMALLEST_PROBABILITY), 1.0 - _SMALLEST_PROBABILITY)
        x = self.mean + self.std * float(ndtri(probability))
        return min(max(x, self.low), self.high)


@dataclass(frozen=True)
class LogNormal:
    """ln x ~ Normal(ln median, sigma), truncated to [low, high], by inverse CDF (one variate per draw)."""

    median: float
    sigma: float
    low: float = 0.0
    high: float = math.inf

    def quantile(self, u: float) -> float:
        """Inverse CDF of the truncated log-normal at ``u`` in [0, 1)."""
        log_low = (math.log(self.low) - math.log(self.median)) / self.sigma if self.low > 0.0 else -math.inf
        log_high = (math.log(self.high) - math.log(self.median)) / self.sigma if self.high < math.inf else math.inf
        lower, upper = ndtr(log_low), ndtr(log_high)
        probability = min(max(lower + u * (upper - lower), _SMALLEST_PROBABILITY), 1.0 - _SMALLEST_PROBABILITY)
        x = self.median * math.exp(self.sigma * float(ndtri(probability)))
        return min(max(x, self.low), self.high)


Distribution = Fixed | Uniform | Normal | LogNormal


def distribution_from_file(value, support: Number, factor: float = 1.0) -> Distribution:
    """Typed distribution from its resolved file form, converted to SI by ``factor``."""
    if not isinstance(value, dict):
        return Fixed(value * factor)
    if value["distribution"] == "uniform":
        return Uniform(value["low"] * factor, value["high"] * factor)
    if value["distribution"] == "lognormal":
        return LogNormal(value["median"] * factor, value["sigma"], max(support.low, 0.0) * factor,
                         support.high * factor)
    return Normal(value["mean"] * factor, value["std"] * factor, support.low * factor, support.high * factor)


# ------------------------------------------------------------------------------------------------ sections
@dataclass(frozen=True)
class SphereHostSpec:
    """The paper's host: sphere of ``radius`` (m) and ``density`` (kg/m³) plus the point mass κ M_S at
    signed offset ``d_mp`` (m) from the sphere centre along +i."""

    radius: float
    density: float
    kappa: float
    d_mp: float

    def model(self) -> SphereHost:
        """The mass-model object of this host."""
        return SphereHost(density=self.density, radius=self.radius, kappa=self.kappa, d_mp=self.d_mp)

    @property
    def mass(self) -> float:
        """Host mass M_S (1 + κ) (kg)."""
        return self.model().mass

    @property
    def d_p(self) -> float:
        """Distance (m) by which the host CoM leads the sphere centre (the CoP): κ d_MP / (1 + κ)."""
        return self.model().d_c

    @property
    def centre(self) -> np.ndarray:
        """Sphere centre in B0 (m)."""
        return self.model().reference_point


@dataclass(frozen=True)
class BoxHostSpec:
    """Rectangular box host: ``mass`` (kg), ``inertia`` about its CoM (kg·m², B0), edge lengths ``size``
    (m, along i, j, k) and the CoM offset from the geometric centre ``com_offset`` (m)."""

    mass: float
    inertia: tuple[tuple[float, float, float], ...]
    size: tuple[float, float, float]
    com_offset: tuple[float, float, float]

    def model(self) -> RigidHost:
        """The mass-model object, with the geometric centre as its reference point."""
        return RigidHost(mass=self.mass, inertia=np.array(self.inertia), reference_point=self.centre)

    @property
    def centre(self) -> np.ndarray:
        """Geometric centre of the box in B0 (m): −com_offset."""
        return -np.array(self.com_offset)


@dataclass(frozen=True)
class MeshHostSpec(BoxHostSpec):
    """Mesh host (your own spacecraft, ``simulation/mesh_host.py``): a :class:`BoxHostSpec` whose box is the
    mesh's bounding box (``size``, ``com_offset`` of the CoM from the box centre, used for the travel
    checks), plus the mesh file (absolute path), its unit, the optional database file and the host CoM
    ``com`` in mesh axes (m)."""

    mesh_file: str = ""
    mesh_unit: str = "m"
    database_file: str | None = None
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def model(self) -> RigidHost:
        """The mass-model object, with the mesh origin (−com in B0) as its reference point."""
        return RigidHost(mass=self.mass, inertia=np.array(self.inertia), reference_point=-np.array(self.com))


HostSpec = SphereHostSpec | BoxHostSpec | MeshHostSpec


@dataclass(frozen=True)
class MassSpec:
    """A shifting mass: ``mass`` (kg), unit ``axis`` and ``home`` (m) in B0, travel [s_min, s_max] (m)."""

    name: str
    mass: float
    axis: tuple[float, float, float]
    home: tuple[float, float, float]
    s_min: float
    s_max: float

    def model(self) -> ShiftingMass:
        """The mass-model object (a point mass)."""
        return ShiftingMass(mass=self.mass, axis=np.array(self.axis), home=np.array(self.home), s_min=self.s_min,
                            s_max=self.s_max, name=self.name)


@dataclass(frozen=True)
class OrbitSpec:
    """Circular SSO: ``altitude`` a − R_E (m), ``ltan_h`` (h, mean local time, as the orbit model takes
    it), ``epoch`` (UTC), ``argument_of_latitude`` at the epoch (rad), nodal ``period`` and ``duration`` (s)."""

    altitude: float
    ltan_h: float
    epoch: np.datetime64
    argument_of_latitude: float
    period: float
    duration: float


@dataclass(frozen=True)
class EnvironmentSpec:
    """Truth environment: atmosphere model name, nominal ``activity``, wind model, track step (s)."""

    atmosphere: str
    activity: SolarActivity
    wind: str
    track_step: float


@dataclass(frozen=True)
class AerodynamicsSpec:
    """Truth aerodynamics: ``model`` "sentman" (with ``interaction``) or "fixed_cd" (with ``cd``)."""

    model: str
    cd: float | None
    interaction: SurfaceInteraction | None


@dataclass(frozen=True)
class EstimateSpec:
    """On-board estimate: nominal ``cd``, ``density`` (kg/m³; None = orbit mean, see ``estimated_density``)
    and the assumed ``flow`` direction."""

    cd: float
    density: float | None
    flow: str


class PeriodicTask:
    """A discrete flight-software task run at ``rate`` (Hz)."""

    rate: float

    @property
    def period(self) -> float:
        """Update period (s)."""
        return 1.0 / self.rate


@dataclass(frozen=True)
class QuaternionFeedbackSpec(PeriodicTask):
    """Quaternion feedback (Eq. 43): ``rate`` (Hz), ω_cl = ``bandwidth_factor`` × ω_n, ``damping`` ξ, roll
    actuator "ideal" (saturating at ``max_roll_torque`` N·m), "none" or "magnetorquers" (``max_dipole``
    A·m² per rod)."""

    rate: float
    bandwidth_factor: float
    damping: float
    roll_actuator: str
    max_roll_torque: float | None
    max_dipole: float | None = None
    kind: str = field(default="quaternion_feedback", init=False)


@dataclass(frozen=True)
class PidYawSpec(PeriodicTask):
    """Yaw PID of the reduced model (Eqs. 38-42): ``rate`` (Hz), loop crossover ``crossover_factor`` × ω_n,
    ``phase_margin`` (rad); ``closed_loop_bandwidth_factor`` (× ω_n) replaces the crossover target by the
    closed-loop −3 dB bandwidth when set; ``anti_windup`` "back_calculation" or "none"."""

    rate: float
    crossover_factor: float
    phase_margin: float
    closed_loop_bandwidth_factor: float | None = None
    anti_windup: str = "back_calculation"
    kind: str = field(default="pid_yaw", init=False)

    @property
    def bandwidth_factor(self) -> float:
        """Deprecated name of ``crossover_factor`` (the scenario key ``bandwidth_factor`` of pid_yaw)."""
        return self.crossover_factor


@dataclass(frozen=True)
class LqrSpec(PeriodicTask):
    """Gain-scheduled LQR with shifting masses and magnetorquers (the paper's 3U CubeSat): ``rate`` (Hz),
    magnetorquer limit ``max_dipole`` (A·m² per rod), schedule thresholds ``rate_on``/``rate_off`` (rad/s)
    and ``angle_on`` (rad), on-station ``integral_action`` (integral of the attitude error and feed-forward
    of the estimated bias torque)."""

    rate: float
    max_dipole: float
    rate_on: float
    rate_off: float
    angle_on: float
    integral_action: bool = True
    kind: str = field(default="lqr", init=False)


@dataclass(frozen=True)
class PythonControllerSpec(PeriodicTask):
    """A controller written in Python: ``rate`` (Hz), ``function`` "module:function" and the design whose
    parameters it receives, ``parameters_from`` ("quaternion_feedback", "lqr" or "none")."""

    rate: float
    function: str
    parameters_from: str
    kind: str = field(default="python", init=False)


@dataclass(frozen=True)
class AdaptiveSpec(PeriodicTask):
    """Adaptive control of ρ C_D and the CoP offset (``models/control/adaptive.py``): ``rate`` (Hz), ω_cl =
    ``bandwidth_factor`` × ω_n, ``damping`` ξ, the complement as quaternion feedback (``roll_actuator``,
    ``max_roll_torque`` N·m, ``max_dipole`` A·m²), ``adaptation_time`` (orbits), ``rho_cd_range`` (factors on
    the mean-density estimate), ``max_cop_offset`` (m) and ``corotation`` (the flow model includes the
    atmosphere's co-rotation)."""

    rate: float
    bandwidth_factor: float
    damping: float
    roll_actuator: str
    max_roll_torque: float | None
    max_dipole: float | None
    adaptation_time: float
    rho_cd_range: tuple[float, float]
    max_cop_offset: float
    corotation: bool = True
    kind: str = field(default="adaptive", init=False)


@dataclass(frozen=True)
class WheelControllerSpec(PeriodicTask):
    """Reaction wheels holding the attitude (``models/control/wheels.py``): ``rate`` (Hz), ω_cl = ``bandwidth``
    (rad/s) and ``damping`` ξ of Eq. (44), ``integral_time_factor`` T_i ω_cl of the integral term (None: PD)
    with conditional-integration ``anti_windup``; momentum ``unloading`` "masses" or "magnetorquers" with the
    magnetorquers' ``max_dipole`` (A·m² per rod, 0: none), gains ``mass_gain`` and ``magnetic_gain`` (1/s) and
    the hysteresis ``on_fraction`` / ``off_fraction`` of the wheel capacity."""

    rate: float
    bandwidth: float
    damping: float
    integral_time_factor: float | None
    anti_windup: bool
    unloading: str
    max_dipole: float
    mass_gain: float
    magnetic_gain: float
    on_fraction: float
    off_fraction: float
    kind: str = field(default="wheels", init=False)


ControllerSpec = (QuaternionFeedbackSpec | PidYawSpec | LqrSpec | PythonControllerSpec | AdaptiveSpec
                  | WheelControllerSpec)


@dataclass(frozen=True)
class WheelsSpec:
    """Three reaction wheels along the body axes: spin ``inertia`` (kg·m²), speed limit ``max_speed`` (rad/s),
    motor torque limit ``max_torque`` (N·m) — the fields of ``models.control.wheels.ReactionWheels``."""

    inertia: float
    max_speed: float
    max_torque: float

    def model(self) -> ReactionWheels:
        """The wheels' model object (validates the values)."""
        return ReactionWheels(self.inertia, self.max_speed, self.max_torque)


@dataclass(frozen=True)
class DriverSpec(PeriodicTask):
    """Mass driver: ``rate`` (Hz), limits ``max_speed`` (m/s) and ``max_accel`` (m/s²), servo
    ``natural_frequency`` (rad/s) and ``damping``."""

    kind: str
    rate: float
    max_speed: float
    max_accel: float
    natural_frequency: float
    damping: float


@dataclass(frozen=True)
class IntegratorSpec:
    """Fixed-step RK4 with step ``dt`` (s)."""

    dt: float


@dataclass(frozen=True)
class OutputsSpec:
    """Outputs every ``interval`` (s)."""

    interval: float


@dataclass(frozen=True)
class CampaignSpec:
    """Monte Carlo: ``samples``, root ``seed``, ``batch_size`` and storage ``format``."""

    samples: int
    seed: int
    batch_size: int
    format: str


@dataclass(frozen=True)
class DispersionsSpec:
    """Per-sample distributions in SI (None = nominal value): truth ``cd`` or ``accommodation``,
    ``epoch_offset`` (s), ``orbit_phase`` (rad), ``f107`` (sfu), ``ap``, ``initial_attitude`` ("aligned" |
    "uniform_so3"), ``initial_rate`` (signed magnitude, rad/s); truth ``density_scale`` and ``wind_scale``
    factors, the fraction of samples flying the other MSIS model, ``f107a`` (sfu) and the daily
    ``f107_ratio`` F10.7/F10.7a, and per axis (iid) the host ``com_offset`` (m), relative ``inertia_error``,
    ``residual_dipole`` (A·m², added to the disturbances' value) and per mass the rail ``axis_misalignment``
    tilt (rad, azimuth uniform)."""

    cd: Distribution | None
    accommodation: Distribution | None
    epoch_offset: Distribution
    orbit_phase: Distribution | None
    f107: Distribution | None
    ap: Distribution | None
    initial_attitude: str
    initial_rate: Distribution
    density_scale: Distribution | None = None
    alternative_atmosphere_fraction: float = 0.0
    f107a: Distribution | None = None
    f107_ratio: Distribution | None = None
    wind_scale: Distribution | None = None
    com_offset: Distribution | None = None
    inertia_error: Distribution | None = None
    axis_misalignment: Distribution | None = None
    residual_dipole: Distribution | None = None


@dataclass(frozen=True)
class DisturbancesSpec:
    """Disturbance torques: ``gravity_gradient`` and ``solar_pressure`` switches, the ``residual_dipole``
    (A·m², B0) and the solar ``reflectivity`` C_R."""

    gravity_gradient: bool = False
    residual_dipole: tuple[float, float, float] = (0.0, 0.0, 0.0)
    solar_pressure: bool = False
    reflectivity: float = 1.3


@dataclass(frozen=True)
class SensorsSpec:
    """Sensor errors in SI (standard deviations per axis): attitude noise and bias (rad), rate noise (rad/s
    per controller update) and bias (rad/s), magnetometer noise and bias (T); mass-encoder
    ``travel_resolution`` (m) and the driver's reference ``driver_lag`` (s)."""

    attitude_noise: float = 0.0
    attitude_bias: float = 0.0
    rate_noise: float = 0.0
    rate_bias: float = 0.0
    magnetometer_noise: float = 0.0
    magnetometer_bias: float = 0.0
    travel_resolution: float = 0.0
    driver_lag: float = 0.0

    @property
    def perfect(self) -> bool:
        """True when the controller sees the truth (every error zero; the driver lag is not a sensor)."""
        return all(getattr(self, name) == 0.0 for name in ("attitude_noise", "attitude_bias", "rate_noise",
                                                            "rate_bias", "magnetometer_noise",
                                                            "magnetometer_bias", "travel_resolution"))


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; all fields SI. ``source`` names where it came from (file or "<string>"),
    ``resolved_json`` holds the resolved document (see ``to_dict``) and ``given`` the keys as written, to
    which ``scenario.with_overrides`` applies its changes."""

    name: str
    description: str
    host: HostSpec
    masses: tuple[MassSpec, ...]
    orbit: OrbitSpec
    environment: EnvironmentSpec
    aerodynamics: AerodynamicsSpec
    estimate: EstimateSpec
    controller: ControllerSpec
    driver: DriverSpec
    integrator: IntegratorSpec
    outputs: OutputsSpec
    campaign: CampaignSpec
    dispersions: DispersionsSpec
    disturbances: DisturbancesSpec = DisturbancesSpec()
    sensors: SensorsSpec = SensorsSpec()
    wheels: WheelsSpec | None = None
    source: str = field(default="<string>", compare=False)
    resolved_json: str = field(default="{}", repr=False, compare=False)
    given: Mapping = field(default_factory=dict, repr=False, compare=False)

    def to_dict(self) -> dict:
        """The resolved scenario: every applicable key with defaults filled, in the file's units."""
        return json.loads(self.resolved_json)

    def to_toml(self) -> str:
        """``to_dict()`` as TOML text (reads back to the same scenario)."""
        return _toml_document(self.to_dict())


def toml_value(value) -> str:
    """A plain value (bool, number, string, list, table) in TOML syntax."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"


def _toml_document(document: dict) -> str:
    lines = []
    for name, content in document.items():
        tables = content if isinstance(content, list) else [content]
        for table in tables:
            lines.append(f"[[{name}]]" if isinstance(content, list) else f"[{name}]")
            lines.extend(f"{key} = {toml_value(value)}" for key, value in table.items())
            lines.append("")
    return "\n".join(lines)
