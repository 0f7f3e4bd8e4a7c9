"""Reaction wheels (three, along the body axes) and the wheel controller with momentum management by the
shifting masses or by magnetorquers; kernels in ``kernels/plugins/reaction_wheels.py`` (plant) and
``kernels/plugins/wheel_control.py`` (controller)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.limits import MAX_MASSES
from shiftmass.models import validation as check
from shiftmass.models.mass import MassSystem

RPM = 2.0 * math.pi / 60.0
"""rad/s per revolution per minute."""


@dataclass(frozen=True)
class ReactionWheels:
    """Three identical wheels spinning about the body axes i, j, k: spin inertia ``inertia`` (kg·m²), speed
    limit ``max_speed`` (rad/s) and motor torque limit ``max_torque`` (N·m). Their mass and inertia at rest
    are part of the host's."""

    inertia: float
    max_speed: float
    max_torque: float

    def __post_init__(self):
        check.positive("wheels.inertia", self.inertia, "kg·m²")
        check.positive("wheels.max_speed", self.max_speed, "rad/s")
        check.positive("wheels.max_torque", self.max_torque, "N·m")

    @property
    def max_momentum(self) -> float:
        """h_max = J_w Ω_max (N·m·s) per wheel."""
        return self.inertia * self.max_speed

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(tau_max (3,), h_max (3,)) for the plant and controller kernels."""
        return np.full(3, float(self.max_torque)), np.full(3, float(self.max_momentum))

    def speed(self, momentum):
        """Wheel speed Ω = h / J_w (rad/s) of the momentum ``momentum`` (N·m·s)."""
        return np.asarray(momentum, dtype=float) / self.inertia


UNLOAD_MASSES = "masses"
UNLOAD_MAGNETORQUERS = "magnetorquers"
UNLOADING = (UNLOAD_MASSES, UNLOAD_MAGNETORQUERS)


@dataclass(frozen=True)
class WheelController:
    """Wheel attitude control with momentum management (``kernels/plugins/wheel_control.py``), SI, B0.

    ``kp`` (1/s²), ``kd`` (1/s) of the attitude loop; ``centre`` the torque-wise centre of pressure (m);
    ``drag_scale`` = ½ ρ̂ Ĉ_D (kg/m³) with the projected area ``sphere_area`` (m²) or the box ``face_areas``;
    ``unloading`` "masses" (the CoM bias, gain ``mass_gain`` 1/s, with the magnetorquers as a fallback above
    ``on_fraction`` of the wheel capacity) or "magnetorquers" (masses locked at home); ``max_dipole``
    (A·m² per rod, 0: no magnetorquers), ``magnetic_gain`` (1/s) of the cross-product law, hysteresis
    ``on_fraction`` > ``off_fraction`` (0 and 0: continuous); ``dipole_output`` for a plant whose actuator
    input is the dipole (box) rather than a torque (sphere). ``ki`` (1/s³, 0: none) the integral gain of the
    attitude error, integrated once per controller ``period`` (s), with conditional integration at the wheel
    torque and speed limits when ``anti_windup`` (design rule: :func:`integral_gain`)."""

    system: MassSystem
    wheels: ReactionWheels
    kp: float
    kd: float
    centre: np.ndarray
    drag_scale: float
    unloading: str
    max_dipole: float
    sphere_area: float = 0.0
    face_areas: tuple = (0.0, 0.0, 0.0)
    mass_gain: float = 2e-3
    magnetic_gain: float = 1e-2
    on_fraction: float = 0.2
    off_fraction: float = 0.05
    dipole_output: bool = False
    ki: float = 0.0
    anti_windup: bool = True
    period: float = 1.0

    environment_channels = frozenset({"magnetic_field"})
    """The magnetometer field (navigation channels) of the magnetorquers."""
    @property
    def kernel(self):
        """The compiled controller step (imported on first use: loading a scenario with a ``[wheels]`` section
        needs no numba)."""
        from shiftmass.kernels.plugins import wheel_control

        return wheel_control.step

    def __post_init__(self):
        check.positive("controller.kp", self.kp, "1/s²")
        check.positive("controller.kd", self.kd, "1/s")
        check.positive("controller.drag_scale", self.drag_scale, "kg/m³")
        check.positive("controller.mass_gain", self.mass_gain, "1/s")
        check.positive("controller.magnetic_gain", self.magnetic_gain, "1/s")
        check.positive("controller.period", self.period, "s")
        if not (math.isfinite(self.ki) and 0.0 <= self.ki < self.kp * self.kd):
            raise ValueError(f"controller.ki = {self.ki!r}: must be ≥ 0 and < kp·kd = {self.kp * self.kd:.6g} 1/s³ "
                             "(Routh–Hurwitz: the linearised attitude loop is unstable beyond)")
        if self.unloading not in UNLOADING:
            raise ValueError(f"controller.unloading = {self.unloading!r}: choose one of {list(UNLOADING)}")
        if not (self.max_dipole >= 0.0 and math.isfinite(self.max_dipole)):
            raise ValueError(f"controller.max_dipole = {self.max_dipole!r}: must be ≥ 0 A·m² (0: no magnetorquers)")
        if self.unloading == UNLOAD_MAGNETORQUERS and self.max_dipole == 0.0:
            raise ValueError("controller: unloading = \"magnetorquers\" needs max_dipole > 0 A·m²")
        if not 0.0 <= self.off_fraction <= self.on_fraction < 1.0:
            raise ValueError(f"controller: need 0 ≤ off_fraction ({self.off_fraction!r}) ≤ on_fraction "
                             f"({self.on_fraction!r}) < 1")
        if self.sphere_area <= 0.0 and not any(a > 0.0 for a in self.face_areas):
            raise ValueError("controller: give sphere_area (m²) or the box face_areas (m²)")
        object.__setattr__(self, "centre", check.vector3("controller.centre", self.centre))
        if len(self.system.masses) > MAX_MASSES:
            raise ValueError(f"masses: {len(self.system.masses)} shifting masses; the steering handles at most "
                             f"{MAX_MASSES}")

    def parameters(self) -> tuple:
        from shiftmass.kernels import steering  # with the kernel (numba), on first use

        masses = self.system.masses
        home = np.zeros(len(masses))
        influence = np.ascontiguousarray(np.array([m.mass * m.axis for m in masses]).T.reshape(3, len(masses)))
        tau_max, h_max = self.wheels.limits()
        return (np.ascontiguousarray(self.system.inertia_about_com(home)), float(self.kp), float(self.kd),
                self.centre.copy(), float(self.drag_scale), float(self.sphere_area),
                np.asarray(self.face_areas, dtype=float), float(self.system.total_mass), influence,
                self.system.first_moment(home), np.array([m.s_min for m in masses], dtype=float),
                np.array([m.s_max for m in masses], dtype=float), h_max, tau_max,
                1.0 if self.unloading == UNLOAD_MASSES else 0.0, float(self.mass_gain), float(self.max_dipole),
                float(self.magnetic_gain), float(self.on_fraction), float(self.off_fraction),
                1.0 if self.dipole_output else 0.0, np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(4),
                np.zeros((5, max(len(masses), 3))), float(self.ki), 1.0 if self.anti_windup else 0.0,
                float(self.period), steering.workspace(len(masses)))

    def state(self) -> np.ndarray:
        """[unloading (0/1), ∫q_e dt (3, s)]."""
        return np.zeros(4)


def integral_gain(kp: float, closed_loop_frequency: float, integral_time_factor: float) -> float:
    """k_i = k_p / T_i with the integral time T_i = ``integral_time_factor`` / ω_cl (s): the design rule of the
    wheel loop's integral term. With k_p = 2 ω_cl², k_d = 2 ξ ω_cl (Eq. 44) the linearised loop
    s³ + k_d s² + (k_p/2) s + k_i/2 is stable for ``integral_time_factor`` > 1/(2ξ); a factor ≫ 1 leaves the
    Eq. (44) pole pair nearly where it was and adds a slow real pole ≈ −1/T_i, the time constant with which a
    constant disturbance's attitude error dies out."""
    check.positive("controller.integral_time_factor", integral_time_factor)
    return kp * closed_loop_frequency / integral_time_factor
