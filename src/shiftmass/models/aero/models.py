"""Truth and on-board-estimate aerodynamic models (paper, "Aerodynamic Modeling").

The plant uses :class:`TruthAero`: Sentman's model of the actual body in the true environment (density,
temperature, composition and the velocity relative to the rotating, windy atmosphere). The controller
uses :class:`EstimatedAero`: a nominal drag coefficient (2.2, Table 1), a mean density at the altitude
and the inertial velocity as flow direction, as the paper does. Forces in N, torques in N m, body axes
B0; positions in m in B0 (origin at the host CoM).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shiftmass.kernels import sentman
from shiftmass.models.aero import small_angle
from shiftmass.models.aero.gas import SurfaceInteraction, flow_terms
from shiftmass.models.aero.panels import PanelBody
from shiftmass.models.aero.sphere import SphereBody
from shiftmass.models import validation as check
from shiftmass.models.environment.atmosphere import AtmosphereState

NOMINAL_DRAG_COEFFICIENT = 2.2
"""Controller's nominal C_D (paper Table 1)."""


def _speed_and_direction(name: str, velocity):
    velocity = check.vector3(name, velocity, "m/s")
    speed = float(np.linalg.norm(velocity))
    check.positive_array(f"|{name}|", speed, "m/s")
    return speed, velocity / speed


@dataclass(frozen=True)
class TruthAero:
    """Plant aerodynamics: Sentman (``interaction``) on ``body`` (a SphereBody or a convex PanelBody)."""

    body: SphereBody | PanelBody
    interaction: SurfaceInteraction

    def __post_init__(self):
        if not isinstance(self.body, (SphereBody, PanelBody)):
            raise ValueError(f"body = {self.body!r} must be a SphereBody or a PanelBody")
        if not isinstance(self.interaction, SurfaceInteraction):
            raise ValueError(f"interaction = {self.interaction!r} must be a SurfaceInteraction")

    def force_torque(self, v_rel_body, atmosphere: AtmosphereState, about=(0.0, 0.0, 0.0)):
        """Force (N) and torque about ``about`` (N m; default the B0 origin), body axes.

        ``v_rel_body``: spacecraft velocity relative to the local atmosphere in body axes (m/s);
        ``atmosphere``: the true state at the spacecraft (scalar mass density and temperature,
        number densities of shape (9,)). The dynamic pressure uses the model's total mass density; the
        composition sets the species mass fractions of the Sentman mixture.
        """
        speed, flow_dir = _speed_and_direction("v_rel_body", v_rel_body)
        check.non_negative_array("mass_density", atmosphere.mass_density, "kg/m^3")
        terms = flow_terms(speed, atmosphere.temperature, atmosphere.number_density, self.interaction)
        dynamic_pressure = 0.5 * float(atmosphere.mass_density) * speed**2
        return self.body.force_torque(flow_dir, dynamic_pressure, terms, check.vector3("about", about, "m"))


@dataclass(frozen=True)
class EstimatedAero:
    """Controller's aerodynamics: ``D = rho_mean v^2 A_ref C_D / 2`` along the inertial velocity, acting
    through ``centre_of_pressure`` (m, B0; torque-wise CoP, the sphere centre for the paper's host)."""

    mean_density: float
    reference_area: float
    centre_of_pressure: tuple[float, float, float]
    drag_coefficient: float = NOMINAL_DRAG_COEFFICIENT

    def __post_init__(self):
        check.positive_array("mean_density", self.mean_density, "kg/m^3")
        check.positive_array("reference_area", self.reference_area, "m^2")
        check.positive_array("drag_coefficient", self.drag_coefficient)
        centre = check.vector3("centre_of_pressure", self.centre_of_pressure, "m")
        object.__setattr__(self, "centre_of_pressure", tuple(float(c) for c in centre))

    @classmethod
    def for_sphere(cls, sphere: SphereBody, mean_density: float,
                   drag_coefficient: float = NOMINAL_DRAG_COEFFICIENT) -> EstimatedAero:
        """Estimate for a sphere: ``A_ref = pi R^2``, CoP at the sphere centre."""
        return cls(mean_density=mean_density, reference_area=sphere.reference_area,
                   centre_of_pressure=sphere.centre, drag_coefficient=drag_coefficient)

    @property
    def com_offset(self) -> float:
        """``d_c`` (m): distance of the CoP behind the B0 origin along -i (positive = stable)."""
        return -self.centre_of_pressure[0]

    def drag(self, speed) -> float:
        """Estimated drag D (N) at inertial speed ``speed`` (m/s), Eq. (21)."""
        check.positive_array("speed", speed, "m/s")
        return 0.5 * self.mean_density * np.asarray(speed, dtype=float) ** 2 * self.reference_area \
            * self.drag_coefficient

    def force_torque(self, v_inertial_body, about=(0.0, 0.0, 0.0)):
        """Force (N, Eq. 29) and torque about ``about`` (N m, Eq. 32), body axes, with the flow taken along
        the inertial velocity ``v_inertial_body`` (m/s, body axes)."""
        speed, flow_dir = _speed_and_direction("v_inertial_body", v_inertial_body)
        force = np.empty(3)
        torque = np.empty(3)
        lever = np.asarray(self.centre_of_pressure) - check.vector3("about", about, "m")
        sentman.sphere_force_torque(flow_dir, float(self.drag(speed)), lever, force, torque)
        return force, torque

    def small_angle_force_torque(self, speed, theta_rel, psi_rel):
        """Eqs. (33)-(34) about the B0 origin for the flow-relative pitch ``theta_rel`` and yaw ``psi_rel``
        (rad, see ``small_angle.relative_flow_angles``); uses ``d_c = com_offset`` (the CoP's y, z
        offsets are outside these forms)."""
        drag = self.drag(speed)
        return (small_angle.force(drag, theta_rel, psi_rel),
                small_angle.torque(drag, self.com_offset, theta_rel, psi_rel))
