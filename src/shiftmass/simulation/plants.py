"""Plant builders for the closed-loop engine: parameters, initial state, truth channels and output
layout of each plant kernel in ``kernels/plugins``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import sphere_plant
from shiftmass.models import validation as check
from shiftmass.models.environment.track import EnvironmentSamples
from shiftmass.models.mass import MassSystem
from shiftmass.simulation.tracks import SplineTrack, relative_flow_eci, spline_track


@dataclass(frozen=True)
class SpherePlant:
    """Spherical host (radius ``radius`` m, sphere centre at ``system.host.reference_point`` in B0) with
    sliding masses, 3 rotational degrees of freedom, aerodynamic force of the truth environment and an
    ideal torque actuator. ``omega_max`` (rad/s) bounds the valid envelope."""

    system: MassSystem
    radius: float
    omega_max: float = 1.0

    derivative = staticmethod(sphere_plant.derivative)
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
                np.zeros((3, 3)))

    def initial_state(self, q_ib: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """State with the masses at rest at their home positions."""
        n = self.n_masses
        return np.concatenate([np.asarray(q_ib, float), np.asarray(omega, float), np.zeros(2 * n)])

    def input_size(self) -> int:
        """Length of u = [s̈ (N), τ_act (3)] and of the controller command [s_ref (N), τ_act (3)]."""
        return self.n_masses + 3

    def truth_track(self, samples: EnvironmentSamples, drag_coefficient) -> SplineTrack:
        """Truth aerodynamic force F_I = −½ ρ |v_rel| v_rel A_ref C_D (ECI, N) on the environment grid
        (Eqs. 21, 29); ``drag_coefficient`` scalar or per sample of the grid."""
        v_rel = relative_flow_eci(samples)
        speed = np.linalg.norm(v_rel, axis=1, keepdims=True)
        cd = np.broadcast_to(np.asarray(drag_coefficient, dtype=float), samples.t_s.shape)[:, None]
        force = -0.5 * samples.density[:, None] * speed * v_rel * self.reference_area * cd
        return spline_track(samples.t_s, force)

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
