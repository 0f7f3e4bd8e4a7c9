"""Quaternion feedback with partial feedback linearisation (paper Eqs. 43–46) for shifting masses plus an
optional ideal roll actuator; kernel in ``kernels/plugins/quaternion_feedback.py``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import quaternion_feedback as kernel
from shiftmass.kernels import steering
from shiftmass.kernels.steering import MAX_MASSES
from shiftmass.models import validation as check
from shiftmass.models.mass import MassSystem


def gains_from_bandwidth(closed_loop_frequency: float, damping: float) -> tuple[float, float]:
    """Eq. (44): k_p = 2 ω_cl², k_d = 2 ξ ω_cl (ω_cl in rad/s)."""
    return 2.0 * closed_loop_frequency**2, 2.0 * damping * closed_loop_frequency


def aerodynamic_natural_frequency(drag: float, d_p: float, inertia: float) -> float:
    """ω_n = √(|D d_p| / I) (rad/s): the aerodynamic stiffness D d_p of Eq. (41) (masses at home) over the
    transverse inertia; |·| so that an unstable configuration (d_p < 0) gets the same time scale."""
    return math.sqrt(abs(drag * d_p) / inertia)


def check_actuators(system: MassSystem, roll_limit: float, max_dipole: float) -> None:
    """The actuators of a sphere controller: the roll actuator's limit (N·m, ≥ 0) or magnetorquers (A·m² per
    rod, ≥ 0; not both) and at most MAX_MASSES shifting masses."""
    if not roll_limit >= 0.0:
        raise ValueError(f"controller.roll_limit = {roll_limit!r}: must be ≥ 0 N·m")
    if not (max_dipole >= 0.0 and math.isfinite(max_dipole)):
        raise ValueError(f"controller.max_dipole = {max_dipole!r}: must be ≥ 0 A·m² (0: no magnetorquers)")
    if max_dipole > 0.0 and roll_limit > 0.0:
        raise ValueError("controller: magnetorquers (max_dipole > 0) replace the ideal roll actuator; set "
                         "roll_limit = 0")
    if len(system.masses) > MAX_MASSES:
        raise ValueError(f"masses: {len(system.masses)} shifting masses; the steering solves its bounded "
                         f"least squares exactly for at most {MAX_MASSES}")


@dataclass(frozen=True)
class QuaternionFeedback:
    """Controller parameters (SI, body frame B0).

    ``inertia``: the controller's system inertia (kg·m²); ``kp`` (1/s²), ``kd`` (1/s); ``centre``: sphere
    centre (torque-wise CoP) in B0 (m); ``drag_scale`` = ½ ρ̂ Ĉ_D A_ref (kg/m); ``roll_limit``: ideal roll
    actuator torque limit (N·m; 0 = no roll actuator); ``max_dipole`` > 0 (A·m² per rod): magnetorquers
    instead of the roll actuator, the magnetometer reading the IGRF field of the navigation channels;
    ``dipole_command``: command the dipole m (the box and mesh plants' magnetorquer input) instead of its
    torque m × B (the sphere plant's ideal torque input).
    """

    system: MassSystem
    kp: float
    kd: float
    centre: np.ndarray
    drag_scale: float
    roll_limit: float
    max_dipole: float = 0.0
    dipole_command: bool = False

    def __post_init__(self):
        check.positive("controller.kp", self.kp, "1/s²")
        check.positive("controller.kd", self.kd, "1/s")
        check.positive("controller.drag_scale", self.drag_scale, "kg/m")
        check_actuators(self.system, self.roll_limit, self.max_dipole)
        object.__setattr__(self, "centre", check.vector3("controller.centre", self.centre))

    environment_channels = frozenset()
    """Optional environment channels (``track.OPTIONAL_CHANNELS``) the controller's navigation needs."""
    kernel = staticmethod(kernel.step)

    def parameters(self) -> tuple:
        masses = self.system.masses
        home = np.zeros(len(masses))
        inertia = self.system.inertia_about_com(home)
        influence = np.ascontiguousarray(np.array([mass.mass * mass.axis for mass in masses]).T.reshape(3, len(masses)))
        home_moment = self.system.first_moment(home)
        s_min = np.array([mass.s_min for mass in masses], dtype=float)
        s_max = np.array([mass.s_max for mass in masses], dtype=float)
        return (np.ascontiguousarray(inertia), float(self.kp), float(self.kd), self.centre.copy(),
                float(self.drag_scale), float(self.system.total_mass), influence, home_moment, s_min, s_max,
                float(self.roll_limit), np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(4),
                np.zeros((5, max(len(masses), 3))), float(self.max_dipole), bool(self.dipole_command),
                steering.workspace(len(masses)))

    def state(self) -> np.ndarray:
        return np.zeros(0)
