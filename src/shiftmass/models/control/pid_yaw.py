"""PID yaw controller of the paper's 1-DOF study (Eqs. 38–42), tuned for a closed-loop bandwidth and a phase
margin; kernel in ``kernels/plugins/pid_yaw.py``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import pid_yaw as kernel
from shiftmass.models import validation as check

INTEGRAL_RATIO = 10.0
"""Design rule: k_i = k_d ω_c² / 10 (the integral corner a decade below the crossover)."""


@dataclass(frozen=True)
class YawModel:
    """The linear model of Eqs. (38)–(42): ``I' ψ̈ = −k ψ + b y`` with I' (kg·m²), k (N·m/rad), b (N)."""

    inertia: float
    stiffness: float
    gain: float

    @classmethod
    def from_paper(cls, iz: float, host_mass: float, mass: float, x0: float, y0: float, drag: float, d_c: float):
        """Eqs. (40)–(42) with the reduced mass μ of Eq. (19); ``drag`` D (N), ``d_c`` (m), positions (m)."""
        mu = mass * host_mass / (host_mass + mass)
        return cls(inertia=iz + mu * (x0**2 + y0**2),  # Eq. (40)
                   stiffness=drag * (mu / host_mass * x0 + d_c),  # Eq. (41)
                   gain=-drag * mu / host_mass)  # Eq. (42)

    @property
    def natural_frequency(self) -> float:
        """ω_n = √(|k| / I') (rad/s)."""
        return math.sqrt(abs(self.stiffness) / self.inertia)

    def response(self, omega: float) -> float:
        """T(jω) = b / (k − I' ω²), Eq. (39) (real)."""
        return self.gain / (self.stiffness - self.inertia * omega**2)


def design_pid(model: YawModel, crossover: float, phase_margin: float) -> tuple[float, float, float]:
    """(k_p, k_i, k_d) of C(s) = k_p + k_i/s + k_d s acting on −ψ so that the loop C T crosses 0 dB at
    ``crossover`` (rad/s) with ``phase_margin`` (rad)."""
    check.positive("crossover", crossover, "rad/s")
    check.in_range("phase_margin", phase_margin, 1e-6, math.pi / 2, "rad")
    plant = model.response(crossover)
    if plant == 0.0 or not math.isfinite(plant):
        raise ValueError(f"crossover = {crossover!r} rad/s sits on the plant resonance; choose another bandwidth")
    phase = -math.pi + phase_margin if plant > 0 else phase_margin  # arg C needed for arg(C T) = −π + PM
    magnitude = 1.0 / abs(plant)
    kp = magnitude * math.cos(phase)
    kd = magnitude * math.sin(phase) / (crossover * (1.0 - 1.0 / INTEGRAL_RATIO))
    ki = kd * crossover**2 / INTEGRAL_RATIO
    return kp, ki, kd


@dataclass(frozen=True)
class PidYaw:
    """Gains (m/rad, m/(rad s), m s/rad), controller ``period`` (s) and the mass travel limits (m)."""

    kp: float
    ki: float
    kd: float
    period: float
    s_min: float
    s_max: float

    def __post_init__(self):
        for name in ("kp", "ki", "kd"):
            check.finite(f"controller.{name}", getattr(self, name))
        check.positive("controller.period", self.period, "s")

    environment_channels = frozenset()
    """Optional environment channels (``track.OPTIONAL_CHANNELS``) the controller's navigation needs."""
    kernel = staticmethod(kernel.step)

    def parameters(self) -> tuple:
        return (float(self.kp), float(self.ki), float(self.kd), float(self.period),
                np.array([self.s_min]), np.array([self.s_max]))

    def state(self) -> np.ndarray:
        return np.zeros(1)
