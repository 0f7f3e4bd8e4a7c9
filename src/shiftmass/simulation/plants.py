"""Plant builders for the closed-loop engine: parameters, initial state, truth channels and output
layout of each plant kernel in ``kernels/plugins``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import sphere_plant, yaw_plant
from shiftmass.models import validation as check
from shiftmass.models.environment.constants import MU_EARTH
from shiftmass.models.environment.disturbances import solar_pressure_vector
from shiftmass.models.environment.track import EnvironmentSamples
from shiftmass.models.mass import MassSystem
from shiftmass.models.environment.frames import orbit_frame
from shiftmass.simulation.tracks import SplineTrack, relative_flow_eci, spline_track


def aerodynamic_force_eci(samples: EnvironmentSamples, reference_area: float, drag_coefficient) -> np.ndarray:
    """Truth aerodynamic force F_I = −½ ρ |v_rel| v_rel A_ref C_D (ECI, N), (n, 3) (Eqs. 21, 29);
    ``drag_coefficient`` a scalar or one value per sample of the grid."""
    v_rel = relative_flow_eci(samples)
    speed = np.linalg.norm(v_rel, axis=1, keepdims=True)
    cd = np.broadcast_to(np.asarray(drag_coefficient, dtype=float), samples.t_s.shape)[:, None]
    return -0.5 * samples.density[:, None] * speed * v_rel * reference_area * cd


@dataclass(frozen=True)
class Disturbances:
    """The disturbance torques a plant applies besides aerodynamics (``kernels/disturbances.py``): gravity
    gradient (on/off), the residual magnetic dipole ``residual_dipole`` (A·m², B0; zero = off) in the IGRF
    field of the track, and cannon-ball solar radiation pressure with reflectivity C_R
    ``reflectivity`` and the cylindrical eclipse of the track (on/off)."""

    gravity_gradient: bool = False
    residual_dipole: tuple[float, float, float] = (0.0, 0.0, 0.0)
    solar_pressure: bool = False
    reflectivity: float = 1.3

    def __post_init__(self):
        dipole = check.vector3("residual_dipole", self.residual_dipole)
        object.__setattr__(self, "residual_dipole", tuple(float(c) for c in dipole))
        if not 1.0 <= self.reflectivity <= 2.0:
            raise ValueError(f"reflectivity = {self.reflectivity!r}: C_R must be in [1, 2]")

    @property
    def active(self) -> bool:
        """True when any disturbance is on (the plant then needs the disturbance channels)."""
        return self.gravity_gradient or self.solar_pressure or any(c != 0.0 for c in self.residual_dipole)

    @property
    def mu(self) -> float:
        """Gravitational parameter handed to the kernel (0 switches the gravity gradient off)."""
        return MU_EARTH if self.gravity_gradient else 0.0

    def channels_eci(self, samples: EnvironmentSamples) -> np.ndarray:
        """[r (3, m), B (3, T), p☉ (3, N/m²), shadow margin (m)] in ECI on the grid, (n, 10); p☉ is zero when
        solar pressure is off."""
        pressure = np.zeros_like(samples.r_eci)
        if self.solar_pressure:
            pressure = solar_pressure_vector(samples.sun_eci - samples.r_eci, self.reflectivity)
        return np.hstack([samples.r_eci, samples.b_eci, pressure, samples.shadow_margin[:, None]])


NO_DISTURBANCES = Disturbances()


@dataclass(frozen=True)
class SpherePlant:
    """Spherical host (radius ``radius`` m, sphere centre at ``system.host.reference_point`` in B0) with
    sliding masses, 3 rotational degrees of freedom, aerodynamic force of the truth environment, the
    ``disturbances`` and an ideal torque actuator. ``omega_max`` (rad/s) bounds the valid envelope.
    ``field_channels``: the truth carries the disturbance channels (with the IGRF field) even when no
    disturbance is on, so that the wheel plant can record the magnetorquer dipole of the actuator torque."""

    system: MassSystem
    radius: float
    omega_max: float = 1.0
    disturbances: Disturbances = NO_DISTURBANCES
    field_channels: bool = False

    environment_channels = frozenset()
    """Optional environment channels (``track.OPTIONAL_CHANNELS``) the plant's truth channels need."""

    @property
    def derivative(self):
        """The derivative kernel: with the disturbance torques only when one is on."""
        return sphere_plant.derivative_disturbed if self.disturbances.active else sphere_plant.derivative

    post_step = staticmethod(sphere_plant.post_step)
    record = staticmethod(sphere_plant.record)
    first_travel_index = 7

    def __post_init__(self):
        check.positive("host.radius", self.radius, "m")
        check.positive("omega_max", self.omega_max, "rad/s")

    @property
    def reference_area(self) -> float:
        """A_ref = π R² (m²)."""
        return math.pi * self.radius**2

    @property
    def n_masses(self) -> int:
        return len(self.system.masses)

    def parameters(self) -> tuple:
        I0, M0, m, axis, home, In = self.system.kernel_arrays()
        n = self.n_masses
        masses = self.system.masses
        return (I0, M0, m, axis, home, In, np.asarray(self.system.host.reference_point, dtype=float).copy(),
                np.array([mass.s_min for mass in masses], dtype=float),
                np.array([mass.s_max for mass in masses], dtype=float), float(self.omega_max),
                np.zeros((3, n, 3)), np.zeros((2, n, 3)), np.zeros(3), np.zeros(3), np.zeros((3, 3)),
                np.zeros((3, 3)), self.disturbances.mu, np.array(self.disturbances.residual_dipole),
                self.reference_area)

    def initial_state(self, q_ib: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """State with the masses at rest at their home positions."""
        n = self.n_masses
        return np.concatenate([np.asarray(q_ib, float), np.asarray(omega, float), np.zeros(2 * n)])

    def input_size(self) -> int:
        """Length of u = [s̈ (N), τ_act (3)] and of the controller command [s_ref (N), τ_act (3)]."""
        return self.n_masses + 3

    def truth_values(self, samples: EnvironmentSamples, drag_coefficient) -> np.ndarray:
        """Truth aerodynamic force in ECI (N) on the environment grid, plus the disturbance channels (layout
        of ``kernels/plugins/sphere_plant.py``) when a disturbance is on."""
        force = aerodynamic_force_eci(samples, self.reference_area, drag_coefficient)
        if not (self.disturbances.active or self.field_channels):
            return force
        return np.hstack([force, self.disturbances.channels_eci(samples)])

    def truth_track(self, samples: EnvironmentSamples, drag_coefficient) -> SplineTrack:
        """:meth:`truth_values` splined on the environment grid."""
        return spline_track(samples.t_s, self.truth_values(samples, drag_coefficient))

    def output_variables(self) -> list[tuple[str, str, int, dict]]:
        """(name, second dimension, width, attrs) of the recorded columns, in row order."""
        n = self.n_masses
        return [
            ("euler", "axis", 3, {"units": "rad", "long_name": "roll, pitch, yaw of B0 relative to the orbit frame (3-2-1)"}),
            ("omega", "axis", 3, {"units": "rad s-1", "long_name": "body angular velocity relative to inertial, B0"}),
            ("travel", "mass", n, {"units": "m", "long_name": "shifting-mass travel from home"}),
            ("travel_rate", "mass", n, {"units": "m s-1", "long_name": "shifting-mass travel rate"}),
            ("actuator_torque", "axis", 3, {"units": "N m", "long_name": "torque of the non-mass actuators, B0"}),
            ("aero_torque", "axis", 3, {"units": "N m", "long_name": "aerodynamic torque about the host CoM, B0"}),
        ]


@dataclass(frozen=True)
class YawPlant:
    """The 1-DOF yaw plant (Eq. 35) of a spherical host with one mass sliding along j; same output layout as
    :class:`SpherePlant`. ``rate_max`` (rad/s) bounds the valid envelope."""

    system: MassSystem
    radius: float
    rate_max: float = 1.0
    disturbances: Disturbances = NO_DISTURBANCES

    environment_channels = frozenset()

    @property
    def derivative(self):
        """The derivative kernel: with the disturbance torques only when one is on."""
        return yaw_plant.derivative_disturbed if self.disturbances.active else yaw_plant.derivative

    post_step = staticmethod(yaw_plant.post_step)
    record = staticmethod(yaw_plant.record)
    first_travel_index = 2
    output_variables = SpherePlant.output_variables
    reference_area = SpherePlant.reference_area
    n_masses = SpherePlant.n_masses

    def __post_init__(self):
        check.positive("host.radius", self.radius, "m")
        check.positive("rate_max", self.rate_max, "rad/s")
        if len(self.system.masses) != 1 or self.system.masses[0].axis[1] < math.cos(math.radians(10.0)):
            raise ValueError("the 1-DOF yaw plant needs exactly one mass with axis [0, 1, 0] (pitch axis j; a truth "
                             "rail may be misaligned by up to 10°)")

    def parameters(self) -> tuple:
        mass = self.system.masses[0]
        I0, _, masses, axis, home, own = self.system.kernel_arrays()
        return (float(self.system.host.inertia[2, 2]), float(self.system.host.mass), float(mass.mass),
                float(mass.home[0]), float(mass.home[1]),
                np.asarray(self.system.host.reference_point, dtype=float).copy(),
                np.array([mass.s_min]), np.array([mass.s_max]), float(self.rate_max), self.disturbances.mu,
                np.array(self.disturbances.residual_dipole), self.reference_area, I0, masses, axis, home, own)

    def initial_state(self, psi: float, psi_dot: float) -> np.ndarray:
        """State with the mass at rest at home."""
        return np.array([psi, psi_dot, 0.0, 0.0])

    def input_size(self) -> int:
        return 4

    def truth_values(self, samples: EnvironmentSamples, drag_coefficient) -> np.ndarray:
        """Truth aerodynamic force in the orbit frame (N) on the environment grid, plus the disturbance channels
        in the orbit frame when a disturbance is on (layout of ``kernels/plugins/yaw_plant.py``)."""
        frame = orbit_frame(samples.r_eci, samples.v_eci)
        force = aerodynamic_force_eci(samples, self.reference_area, drag_coefficient)
        columns = [np.einsum("nji,nj->ni", frame, force)]
        if self.disturbances.active:
            extra = self.disturbances.channels_eci(samples)
            columns += [np.einsum("nji,nj->ni", frame, extra[:, k:k + 3]) for k in (0, 3, 6)] + [extra[:, 9:]]
        return np.hstack(columns)

    def truth_track(self, samples: EnvironmentSamples, drag_coefficient) -> SplineTrack:
        """:meth:`truth_values` splined on the environment grid."""
        return spline_track(samples.t_s, self.truth_values(samples, drag_coefficient))
