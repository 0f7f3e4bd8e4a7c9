"""Spline tracks handed to the closed-loop kernel: the truth channels a plant needs and the navigation
channels (on-board orbit knowledge), each sampled on the environment grid and splined once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.interpolation import cubic_spline_coefficients
from shiftmass.kernels.rotations import dcm_to_quat, quat_multiply
from shiftmass.models.environment.frames import orbit_frame
from shiftmass.models.environment.track import EnvironmentSamples


@dataclass(frozen=True)
class SplineTrack:
    """Cubic-spline coefficients of channels sampled every ``step`` s from ``t0`` (s after the epoch)."""

    coefficients: np.ndarray
    t0: float
    step: float
    exp_mask: np.ndarray

    def as_kernel_tuple(self) -> tuple:
        return (self.coefficients, float(self.t0), float(self.step), self.exp_mask)

    @property
    def end(self) -> float:
        """Last time (s after the epoch) covered by the grid."""
        return self.t0 + self.step * self.coefficients.shape[0]


def spline_track(t_s: np.ndarray, values: np.ndarray) -> SplineTrack:
    """Spline the columns of ``values`` (n, channels) sampled at the uniform times ``t_s`` (n,)."""
    t_s = np.asarray(t_s, dtype=float)
    step = float(t_s[1] - t_s[0])
    if not np.allclose(np.diff(t_s), step, rtol=1e-9, atol=0.0):
        raise ValueError("spline_track: the samples must be uniformly spaced in time")
    values = np.ascontiguousarray(values, dtype=float).reshape(len(t_s), -1)
    coefficients = cubic_spline_coefficients(values, step)
    return SplineTrack(coefficients, float(t_s[0]), step, np.zeros(values.shape[1], dtype=np.bool_))


def navigation_track(samples: EnvironmentSamples, reflectivity: float | None = None) -> SplineTrack:
    """What the flight software knows: ECI position (m) and velocity (m/s) from orbit determination and the
    geomagnetic field (T, ECI; a magnetometer reading once rotated with the attitude), channels
    [r (3), v (3), B (3)]. Nothing of the atmosphere: the controller's aerodynamic estimate is its own.

    ``reflectivity``: a nominal C_R for a controller that feeds the solar pressure forward; then the channels
    go on with the on-board Sun ephemeris as the pressure vector p☉ = P☉ (1 AU/d)² C_R ŝ (N/m², ECI) and the
    shadow margin (m, < 0 in eclipse), from the one copy of the solar-pressure model the plants use
    (``plants.Disturbances.channels_eci``)."""
    columns = [samples.r_eci, samples.v_eci, samples.b_eci]
    if reflectivity is not None:
        from shiftmass.simulation.plants import Disturbances

        columns.append(Disturbances(solar_pressure=True, reflectivity=reflectivity).channels_eci(samples)[:, 6:])
    return spline_track(samples.t_s, np.hstack(columns))


def relative_flow_eci(samples: EnvironmentSamples) -> np.ndarray:
    """Spacecraft velocity relative to the local atmosphere (co-rotation and wind), ECI (m/s), (n, 3)."""
    return samples.v_eci - samples.air_velocity_eci


def body_quaternion(q_ob: np.ndarray, r_eci: np.ndarray, v_eci: np.ndarray) -> np.ndarray:
    """q_IB = q_IO ⊗ q_OB for an attitude ``q_ob`` given relative to the orbit frame at (r, v)."""
    q_io = np.zeros(4)
    dcm_to_quat(np.ascontiguousarray(orbit_frame(np.asarray(r_eci, float), np.asarray(v_eci, float))), q_io)
    q_ib = np.zeros(4)
    quat_multiply(q_io, np.asarray(q_ob, dtype=float), q_ib)
    return q_ib
