"""Shifting-mass driver: PID position servo with speed/acceleration limits; kernel in
``kernels/plugins/mass_driver.py``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import mass_driver as kernel
from shiftmass.models import validation as check
from shiftmass.models.mass import MassSystem


@dataclass(frozen=True)
class MassDriver:
    """``natural_frequency`` (rad/s) and ``damping`` of the position loop, ``integral_gain`` (1/s³),
    ``max_accel`` (m/s²), ``max_speed`` (m/s), first-order reference ``lag`` (s, 0 = none); travel limits
    from the masses."""

    system: MassSystem
    natural_frequency: float
    damping: float
    max_accel: float
    max_speed: float
    integral_gain: float = 0.0
    lag: float = 0.0

    def __post_init__(self):
        check.positive("driver.natural_frequency", self.natural_frequency, "rad/s")
        check.positive("driver.damping", self.damping)
        check.positive("driver.max_accel", self.max_accel, "m/s²")
        check.positive("driver.max_speed", self.max_speed, "m/s")
        if not self.integral_gain >= 0.0:
            raise ValueError(f"driver.integral_gain = {self.integral_gain!r}: must be ≥ 0 1/s³")
        if not self.lag >= 0.0:
            raise ValueError(f"driver.lag = {self.lag!r}: must be ≥ 0 s")

    kernel = staticmethod(kernel.step)

    def parameters(self, first_travel_index: int) -> tuple:
        masses = self.system.masses
        return (float(self.natural_frequency), float(self.damping), float(self.integral_gain),
                float(self.max_accel), float(self.max_speed),
                np.array([mass.s_min for mass in masses], dtype=float),
                np.array([mass.s_max for mass in masses], dtype=float), int(first_travel_index), float(self.lag))

    def state(self) -> np.ndarray:
        return np.zeros(2 * len(self.system.masses) + 2)
