"""Sentman aerodynamics of a sphere (paper section "Aerodynamic Properties of a Sphere", Eqs. 29-32).

Reference area ``A_ref = pi R^2``. The drag coefficient is independent of attitude; the lift vanishes by
axial symmetry about the flow axis through the centre, so the resultant acts on that axis and the torque
about the centre is zero. Positions in body axes B0 (m); the paper's host has its centre at
``[-d_c, 0, 0]`` (conventions: B0 at the host CoM).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels import sentman
from shiftmass.models.aero.gas import FlowTerms, sphere_drag_coefficient
from shiftmass.models import validation as check

_QUAD_OPTIONS = {"epsabs": 1e-13, "epsrel": 1e-13, "limit": 400}


def _surface_integral(weight, s: float, vr: float) -> float:
    """``(1 / pi R^2) * integral of C_d(cos t) weight(t) dA`` over the sphere, t the polar angle from
    ``i_F`` (``dA = 2 pi R^2 sin t dt``), integrated separately over the windward and lee hemispheres."""

    from scipy.integrate import quad

    def integrand(t):
        return 2.0 * sentman.drag_and_lift_per_sine(math.cos(t), s, vr)[0] * weight(t) * math.sin(t)

    return sum(quad(integrand, a, b, **_QUAD_OPTIONS)[0] for a, b in ((0.0, 0.5 * math.pi), (0.5 * math.pi, math.pi)))


def drag_coefficient_quadrature(s: float, vr: float) -> float:
    """Sphere C_D by adaptive quadrature of the local Eq. (23) over the surface (Eq. 23, ``int C_d dA / A_ref``).

    Independent of the closed form ``kernels.sentman.sphere_drag_coefficient``; ``s`` the speed ratio,
    ``vr`` = v_r/v_inf, one gas species.
    """
    return _surface_integral(lambda t: 1.0, s, vr)


def centre_of_pressure_ratio(s: float, vr: float) -> float:
    """``d_CoP / R`` of Eq. (30): the drag-weighted mean of the coordinate ``x = R cos t`` along ``i_F``.

    Positive: upstream of the centre. Tends to ``(4/3 + sqrt(pi) vr / 2) / (2 + 2 sqrt(pi) vr / 3)`` for
    ``s -> inf`` (2/3 for vr = 0). Torque-wise it is irrelevant: every point of the flow axis through the
    centre is a centre of pressure of the sphere.
    """
    return _surface_integral(math.cos, s, vr) / drag_coefficient_quadrature(s, vr)


def surface_elements(radius: float, centre, n_polar: int, n_azimuth: int):
    """Quadrature elements of a sphere surface in body axes: ``(normals (n,3), areas (n,), points (n,3))``.

    Gauss-Legendre in the cosine of the polar angle from the body k axis, uniform in azimuth; the areas
    sum to ``4 pi R^2`` exactly. Fed to ``kernels.sentman.panel_force_torque`` this integrates the local
    element forces (lift and shear included) over the sphere, an independent check of Eqs. (29)-(32).
    """
    check.positive_array("radius", radius, "m")
    mu, w = np.polynomial.legendre.leggauss(n_polar)
    azimuth = (np.arange(n_azimuth) + 0.5) * (2.0 * np.pi / n_azimuth)
    mu, azimuth = np.meshgrid(mu, azimuth, indexing="ij")
    sine = np.sqrt(1.0 - mu * mu)
    normals = np.stack([sine * np.cos(azimuth), sine * np.sin(azimuth), mu], axis=-1).reshape(-1, 3)
    areas = np.repeat(w * radius**2 * (2.0 * np.pi / n_azimuth), n_azimuth)
    return normals, areas, np.asarray(centre, dtype=float) + radius * normals


@dataclass(frozen=True)
class SphereBody:
    """Sphere of ``radius`` (m) centred at ``centre`` (m, body axes B0)."""

    radius: float
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        check.positive_array("radius", self.radius, "m")
        centre = check.vector3("centre", self.centre, "m")
        object.__setattr__(self, "centre", tuple(float(c) for c in centre))

    @classmethod
    def host(cls, radius: float, com_offset: float) -> SphereBody:
        """The paper's host sphere seen from its CoM: centre at ``[-d_c, 0, 0]``, ``d_c = com_offset`` (m)."""
        return cls(radius=radius, centre=(-float(com_offset), 0.0, 0.0))

    @property
    def reference_area(self) -> float:
        """``A_ref = pi R^2`` (m^2)."""
        return math.pi * self.radius**2

    def force_torque(self, flow_dir, dynamic_pressure: float, terms: FlowTerms, about=(0.0, 0.0, 0.0)):
        """Force (N) and torque (N m) about ``about`` (m), body axes, for unit flow direction ``i_F`` (body
        axes), ``dynamic_pressure`` rho v^2/2 (Pa) and the mixture ``terms`` of one gas state."""
        drag = dynamic_pressure * self.reference_area * float(sphere_drag_coefficient(terms))  # Eq. (21)
        force = np.empty(3)
        torque = np.empty(3)
        lever = np.asarray(self.centre) - np.asarray(about, dtype=float)
        sentman.sphere_force_torque(np.asarray(flow_dir, dtype=float), drag, lever, force, torque)
        return force, torque
