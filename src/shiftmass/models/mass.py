"""Mass properties: host bodies, shifting masses and the composite system (paper, "Mass and inertia model").

All quantities are SI (kg, m, kg·m²) in the host body frame B0, whose origin is the host CoM
(docs/conventions.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from shiftmass.models import validation as check


def _skew_square(v: np.ndarray) -> np.ndarray:
    """``[v×]ᵀ[v×] = (v·v) 1 − v vᵀ``: the point-mass inertia factor of position v."""
    return float(v @ v) * np.eye(3) - np.outer(v, v)


@dataclass(frozen=True)
class RigidHost:
    """A rigid host: mass (kg), inertia about its CoM in B0 (kg·m²) and a geometric reference point.

    ``reference_point`` (m, B0) is the geometric centre used by the aerodynamic model (e.g. the centre of
    a CubeSat box); B0's origin is the host CoM by definition.
    """

    mass: float
    inertia: np.ndarray
    reference_point: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "mass", check.positive("host.mass", self.mass, "kg"))
        object.__setattr__(self, "inertia", check.inertia_tensor("host.inertia", self.inertia))
        object.__setattr__(self, "reference_point", check.vector3("host.reference_point", self.reference_point))


@dataclass(frozen=True)
class SphereHost:
    """Homogeneous sphere (density ``density`` kg/m³, radius ``radius`` m) plus a fixed point mass
    ``κ M_S`` on the roll axis at signed distance ``d_mp`` (m) from the sphere centre.

    B0 sits at the combined CoM, so the sphere centre is at ``−d_c i`` (``d_c = κ d_MP/(1+κ)``). With the
    masses at home and the flow along −i, ``d_c`` is the paper's d_p: positive (CoM leading the centre of
    pressure) is aerodynamically stable.
    """

    density: float
    radius: float
    kappa: float
    d_mp: float

    def __post_init__(self):
        object.__setattr__(self, "density", check.positive("host.density", self.density, "kg/m³"))
        object.__setattr__(self, "radius", check.positive("host.radius", self.radius, "m"))
        object.__setattr__(self, "kappa", check.positive("host.kappa", self.kappa))
        object.__setattr__(self, "d_mp", check.in_range("host.d_mp", self.d_mp, -self.radius, self.radius, "m"))

    @property
    def sphere_mass(self) -> float:
        """M_S = ρ_S 4/3 π R³ (kg)."""
        return self.density * 4.0 / 3.0 * math.pi * self.radius**3

    @property
    def sphere_inertia(self) -> float:
        """I_S = ρ_S 8/15 π R⁵ (kg·m²), about any axis through the sphere centre."""
        return self.density * 8.0 / 15.0 * math.pi * self.radius**5

    @property
    def point_mass(self) -> float:
        """M_P = κ M_S (kg)."""
        return self.kappa * self.sphere_mass

    @property
    def mass(self) -> float:
        """M_0 = M_S (1 + κ) (kg)."""
        return self.sphere_mass * (1.0 + self.kappa)

    @property
    def d_c(self) -> float:
        """Distance from the sphere centre to the host CoM along +i: κ d_MP / (1 + κ) (m)."""
        return self.kappa * self.d_mp / (1.0 + self.kappa)

    @property
    def inertia(self) -> np.ndarray:
        """I_0 about the host CoM (kg·m²), Eq. (1) with the parallel-axis factor κ/(1+κ) M_S.

        The paper prints (1+κ)/κ; the sphere/point-mass pair about its CoM has the reduced mass
        M_S M_P/(M_S + M_P) = M_S κ/(1+κ) (docs/conventions.md).
        """
        transfer = self.sphere_mass * self.kappa / (1.0 + self.kappa) * self.d_mp**2  # Eq. (1), corrected
        return self.sphere_inertia * np.eye(3) + np.diag([0.0, transfer, transfer])

    @property
    def reference_point(self) -> np.ndarray:
        """Sphere centre in B0 (m): the torque-wise centre of pressure of the sphere."""
        return np.array([-self.d_c, 0.0, 0.0])


@dataclass(frozen=True)
class ShiftingMass:
    """A mass sliding along a fixed unit ``axis`` (B0) from its ``home`` position (m, B0).

    Position ``r = home + s axis`` with the travel ``s`` limited to ``[s_min, s_max]`` (m). ``inertia``
    (kg·m², about its own CoM, B0 axes) is None for a point mass.
    """

    mass: float
    axis: np.ndarray
    home: np.ndarray = field(default_factory=lambda: np.zeros(3))
    s_min: float = -0.01
    s_max: float = 0.01
    inertia: np.ndarray | None = None
    name: str = "mass"

    def __post_init__(self):
        label = f"masses.{self.name}"
        object.__setattr__(self, "mass", check.positive(f"{label}.mass", self.mass, "kg"))
        object.__setattr__(self, "axis", check.unit_vector3(f"{label}.axis", self.axis))
        object.__setattr__(self, "home", check.vector3(f"{label}.home", self.home))
        s_min = check.finite(f"{label}.s_min", self.s_min)
        s_max = check.finite(f"{label}.s_max", self.s_max)
        if s_min > s_max:
            raise ValueError(f"{label}.s_min = {s_min!r} > {label}.s_max = {s_max!r}: need s_min ≤ s_max (m)")
        object.__setattr__(self, "s_min", s_min)
        object.__setattr__(self, "s_max", s_max)
        if self.inertia is not None:
            object.__setattr__(self, "inertia", check.inertia_tensor(f"{label}.inertia", self.inertia))

    def position(self, s: float) -> np.ndarray:
        """r_n = home + s axis (m, B0)."""
        return self.home + s * self.axis


@dataclass(frozen=True)
class MassSystem:
    """The host plus its shifting masses; composite properties for any mass travels ``s`` (N,)."""

    host: RigidHost | SphereHost
    masses: tuple[ShiftingMass, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "masses", tuple(self.masses))

    @property
    def total_mass(self) -> float:
        """M + Σ m_n (kg)."""
        return self.host.mass + sum(mass.mass for mass in self.masses)

    def positions(self, s) -> np.ndarray:
        """Mass positions r_n (N, 3) in B0 (m)."""
        s = np.broadcast_to(np.asarray(s, dtype=float), (len(self.masses),))
        return np.array([mass.position(sn) for mass, sn in zip(self.masses, s)]).reshape(-1, 3)

    def first_moment(self, s) -> np.ndarray:
        """S = Σ m_n r_n (kg·m), Eq. (13)."""
        return sum((mass.mass * r for mass, r in zip(self.masses, self.positions(s))), np.zeros(3))

    def center_of_mass(self, s) -> np.ndarray:
        """System CoM in B0 (m): S / (M + Σ m_n)."""
        return self.first_moment(s) / self.total_mass

    def inertia_about_origin(self, s) -> np.ndarray:
        """Inertia of the whole system about B0's origin (kg·m²)."""
        total = self.host.inertia.copy()
        for mass, r in zip(self.masses, self.positions(s)):
            total += mass.mass * _skew_square(r)
            if mass.inertia is not None:
                total += mass.inertia
        return total

    def inertia_about_com(self, s) -> np.ndarray:
        """Inertia of the whole system about the system CoM (kg·m²), parallel-axis theorem."""
        return self.inertia_about_origin(s) - self.total_mass * _skew_square(self.center_of_mass(s))

    def kernel_arrays(self) -> tuple:
        """Arrays for the multibody kernels: (I0, M0, m, axis, home, In)."""
        n_masses = len(self.masses)
        m = np.array([mass.mass for mass in self.masses], dtype=float)
        axis = np.array([mass.axis for mass in self.masses], dtype=float).reshape(n_masses, 3)
        home = np.array([mass.home for mass in self.masses], dtype=float).reshape(n_masses, 3)
        own = np.zeros((n_masses, 3, 3))
        for n, mass in enumerate(self.masses):
            if mass.inertia is not None:
                own[n] = mass.inertia
        return (np.ascontiguousarray(self.host.inertia), float(self.host.mass), m, axis, home, own)
