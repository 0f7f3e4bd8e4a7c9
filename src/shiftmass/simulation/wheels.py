"""Reaction wheels on a sphere or box host (kernel ``kernels/plugins/reaction_wheels.py``) and the wheel
configurations of a sample run: the engine's sample (truth, navigation, sensors, driver, draws) flown with
the wheel plant and a wheel controller (``models/control/wheels.py``).

Design note: the wheel momentum h_w is a state of the plant (three entries after the mass rates), integrated
by the loop's RK4 step under the held wheel-torque command; the body feels −τ_w − ω × h_w. Controllers
that know nothing of wheels (the magnetic LQR, quaternion feedback) fly the same plant with the wheel
commands left at zero: h_w stays exactly 0 and the dynamics are those of the base plant.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import reaction_wheels
from shiftmass.models.control.quaternion_feedback import gains_from_bandwidth
from shiftmass.models.control.wheels import ReactionWheels, WheelController, integral_gain
from shiftmass.models.mass import MassSystem
from shiftmass.simulation.cubesat import BoxPlant
from shiftmass.simulation.plants import SpherePlant


@dataclass(frozen=True)
class WheelPlant:
    """``base`` (a :class:`SpherePlant` or :class:`BoxPlant`) with three reaction wheels ``wheels``."""

    base: object
    wheels: ReactionWheels

    extra_states = reaction_wheels.WHEELS
    """Plant states after the mass rates: h_w (3)."""

    def __post_init__(self):
        if type(self.base) not in (SpherePlant, BoxPlant):
            raise ValueError(f"reaction wheels fly on a sphere or box host plant, not {type(self.base).__name__}")

    @property
    def _box(self) -> bool:
        return isinstance(self.base, BoxPlant)

    @property
    def derivative(self):
        return reaction_wheels.box_derivative if self._box else reaction_wheels.sphere_derivative

    @property
    def record(self):
        return reaction_wheels.box_record if self._box else reaction_wheels.sphere_record

    post_step = staticmethod(reaction_wheels.post_step)

    @property
    def system(self):
        return self.base.system

    @property
    def n_masses(self) -> int:
        return self.base.n_masses

    @property
    def first_travel_index(self) -> int:
        return self.base.first_travel_index

    @property
    def environment_channels(self) -> frozenset:
        return self.base.environment_channels

    def parameters(self) -> tuple:
        return (self.base.parameters(), self.wheels.limits(), np.zeros(self.n_masses + 3))

    def initial_state(self, *args, momentum=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The base plant's initial state with the wheel momenta ``momentum`` (N·m·s)."""
        return np.concatenate([self.base.initial_state(*args), np.asarray(momentum, dtype=float)])

    def input_size(self) -> int:
        """u = [s̈ (N), actuator (3), τ_w (3)]."""
        return self.base.input_size() + 3

    def output_variables(self) -> list[tuple[str, str, int, dict]]:
        return self.base.output_variables() + [
            ("wheel_momentum", "axis", 3, {"units": "N m s", "long_name": "reaction-wheel spin momentum h_w, B0"}),
            ("wheel_torque", "axis", 3, {"units": "N m", "long_name": "applied wheel-motor torque (body feels minus)"}),
            ("dipole", "axis", 3, {"units": "A m2", "long_name": "magnetorquer dipole, B0"}),
        ]


def with_wheels(run, wheels: ReactionWheels, controller=None):
    """The engine's sample ``run`` (``engine.SampleRun``) flown on the wheel plant with ``controller`` (None:
    the run's own controller, wheels idle), starting with the wheels at rest."""
    plant = WheelPlant(run.plant, wheels)
    y0 = np.concatenate([run.initial_state, np.zeros(reaction_wheels.WHEELS)])
    return dataclasses.replace(run, plant=plant, controller=run.controller if controller is None else controller,
                               initial_state=y0)


def wheel_controller(run, wheels: ReactionWheels, drag_scale: float, unloading: str, max_dipole: float,
                     bandwidth: float, damping: float = 0.7, integral_time_factor: float | None = None,
                     **options) -> WheelController:
    """A :class:`WheelController` for the host of the engine's sample ``run``, designed on its nominal mass
    model (``run.controller.system``: what the on-board software assumes) and run at its controller period:
    :func:`design_wheel_controller`."""
    return design_wheel_controller(run.plant, run.controller.system, run.schedule.control_period, wheels,
                                   drag_scale, unloading, max_dipole, bandwidth, damping, integral_time_factor,
                                   **options)


def design_wheel_controller(plant, system: MassSystem, period: float, wheels: ReactionWheels, drag_scale: float,
                            unloading: str, max_dipole: float, bandwidth: float, damping: float = 0.7,
                            integral_time_factor: float | None = None, **options) -> WheelController:
    """A :class:`WheelController` for the host ``plant`` (a sphere or box plant, or a :class:`WheelPlant` on
    one) with the on-board mass model ``system``, updated every ``period`` (s): attitude gains of Eq. (44)
    for the closed-loop frequency ``bandwidth`` (rad/s) and ``damping``, the integral term of
    ``models/control/wheels.integral_gain`` with T_i = ``integral_time_factor``/ω_cl (None: no integral
    action); ``drag_scale`` = ½ ρ̂ Ĉ_D (kg/m³); the other arguments as :class:`WheelController`. The one
    construction of the wheel controller (the savings study and scenario files alike)."""
    plant = plant.base if isinstance(plant, WheelPlant) else plant
    kp, kd = gains_from_bandwidth(bandwidth, damping)  # Eq. (44)
    if integral_time_factor is not None:
        options["ki"] = integral_gain(kp, bandwidth, integral_time_factor)
    centre = np.asarray(system.host.reference_point, dtype=float)
    if isinstance(plant, BoxPlant):
        return WheelController(system, wheels, kp, kd, centre, drag_scale, unloading, max_dipole,
                               face_areas=tuple(plant.face_areas), dipole_output=True, period=period, **options)
    return WheelController(system, wheels, kp, kd, centre, drag_scale, unloading, max_dipole,
                           sphere_area=math.pi * plant.radius**2, period=period, **options)


def locked_system(system: MassSystem) -> MassSystem:
    """``system`` with every mass's travel limits set to home (s_min = s_max = 0): what a controller steering
    it commands is home for every mass."""
    return MassSystem(system.host, tuple(dataclasses.replace(mass, s_min=0.0, s_max=0.0) for mass in system.masses))


def with_locked_masses(run):
    """The engine's sample ``run`` with its controller (same gains and estimate) seeing the masses locked at
    home: the masses stay at home (the driver holds them there) and every torque goes to the other actuators."""
    return dataclasses.replace(run, controller=dataclasses.replace(run.controller,
                                                                   system=locked_system(run.controller.system)))
