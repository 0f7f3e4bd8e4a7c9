"""On-board sensors (kernels in ``kernels/plugins/sensors.py``): star tracker, gyro, magnetometer and mass
encoders with per-sample biases and white noise per controller update, or perfect sensors."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import sensors as kernel

ERROR_COLUMNS = ("attitude_x", "attitude_y", "attitude_z", "rate_x", "rate_y", "rate_z", "field_x", "field_y",
                 "field_z")
"""Fixed columns of the bias vector and the noise table (rad, rad/s, T; body axes)."""


@dataclass(frozen=True)
class PerfectSensors:
    """The controller sees the truth state."""

    kernel = staticmethod(kernel.perfect)

    def parameters(self, first_travel_index: int, extra_states: int = 0) -> tuple:
        return (int(first_travel_index),)

    def state(self) -> np.ndarray:
        return np.zeros(1)


@dataclass(frozen=True)
class Sensors:
    """Measurement errors: ``bias`` (9,) drawn once per sample and ``noise`` (rows, 9), row k added at the
    k-th controller update (columns :data:`ERROR_COLUMNS`), mass-encoder ``resolution`` (m, 0 = exact);
    ``yaw`` selects the 1-DOF plant's layout."""

    bias: np.ndarray
    noise: np.ndarray
    resolution: float = 0.0
    yaw: bool = False

    def __post_init__(self):
        bias = np.ascontiguousarray(self.bias, dtype=float)
        noise = np.ascontiguousarray(self.noise, dtype=float)
        if bias.shape != (9,) or noise.ndim != 2 or noise.shape[1] != 9 or noise.shape[0] < 1:
            raise ValueError("sensors: bias must have 9 entries and noise shape (rows ≥ 1, 9)")
        if not (np.all(np.isfinite(bias)) and np.all(np.isfinite(noise))):
            raise ValueError("sensors: bias and noise must be finite")
        if not self.resolution >= 0.0:
            raise ValueError(f"sensors.resolution = {self.resolution!r}: must be ≥ 0 m")
        object.__setattr__(self, "bias", bias)
        object.__setattr__(self, "noise", noise)

    @property
    def kernel(self):
        return kernel.yaw if self.yaw else kernel.rigid

    def parameters(self, first_travel_index: int, extra_states: int = 0) -> tuple:
        """``extra_states``: plant states after the mass rates (reaction-wheel momenta), measured exactly."""
        return (self.bias, self.noise, float(self.resolution), int(first_travel_index), int(extra_states))

    def state(self) -> np.ndarray:
        return np.zeros(1)
