"""Host mass properties from components: boxes, cylinders, spheres, point masses and meshes.

Each component is a homogeneous solid (or a point) with a mass (given, or density x volume), a position
(m, B0: of its centroid for primitives, of the mesh origin for meshes) and an orientation (3-2-1 Euler
angles yaw, pitch, roll in deg, rotating the component's axes into B0). The host's mass, CoM and inertia
about the CoM (B0 axes) follow by summing the rotated inertias and the parallel-axis terms:

    I_c = sum_i [ R_i I_i R_i^T + m_i (|d_i|^2 E - d_i d_i^T) ],   d_i = p_i - c,   c = sum m_i p_i / M.

Closed forms about the centroid, body axes of the component: box ``m/12 diag(b^2+c^2, a^2+c^2, a^2+b^2)``;
solid cylinder (axis along its local z) ``m (3 r^2 + h^2)/12`` (x, y) and ``m r^2/2`` (z); solid sphere
``2 m r^2/5``; point 0; mesh: trimesh's volume integrals (the mesh must be watertight).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

KINDS = ("box", "cylinder", "sphere", "point", "mesh")


def euler_321_matrix(yaw_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """Rotation R (component axes -> B0) = R_z(yaw) R_y(pitch) R_x(roll), angles in degrees."""
    y, p, r = (math.radians(a) for a in (yaw_deg, pitch_deg, roll_deg))
    cz, sz, cy, sy, cx, sx = math.cos(y), math.sin(y), math.cos(p), math.sin(p), math.cos(r), math.sin(r)
    rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    return rz @ ry @ rx


@dataclass(frozen=True)
class MassProperties:
    """Mass (kg), CoM (m, B0) and inertia about the CoM (kg m^2, B0 axes)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Component:
    """One host component (module docstring). ``size`` (box edges, m), ``radius``/``length`` (m),
    ``mesh`` (a watertight ``MeshBody``) as the kind needs; exactly one of ``mass`` (kg) and ``density``
    (kg/m^3), except a point, which needs ``mass``."""

    kind: str
    name: str = ""
    mass: float | None = None
    density: float | None = None
    position: tuple = (0.0, 0.0, 0.0)
    orientation_deg: tuple = (0.0, 0.0, 0.0)
    size: tuple | None = None
    radius: float | None = None
    length: float | None = None
    mesh: object = None

    def _where(self) -> str:
        return f"component {self.name!r} ({self.kind})" if self.name else f"{self.kind} component"

    def __post_init__(self):
        where = self._where()
        if self.kind not in KINDS:
            raise ValueError(f"{where}: kind must be one of {list(KINDS)}")
        if (self.mass is None) == (self.density is None) and self.kind != "point":
            raise ValueError(f"{where}: give exactly one of mass_kg and density_kg_m3")
        if self.kind == "point" and (self.mass is None or self.density is not None):
            raise ValueError(f"{where}: a point mass needs mass_kg (and no density)")
        for label, value in (("mass_kg", self.mass), ("density_kg_m3", self.density), ("radius_m", self.radius),
                             ("length_m", self.length)):
            if value is not None and not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"{where}: {label} = {value!r} must be finite and > 0")
        needs = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",), "point": (),
                 "mesh": ("mesh",)}[self.kind]
        for attribute in needs:
            if getattr(self, attribute) is None:
                raise ValueError(f"{where}: needs {attribute}")
        if self.kind == "box":
            size = np.asarray(self.size, dtype=float)
            if size.shape != (3,) or not np.all(np.isfinite(size) & (size > 0.0)):
                raise ValueError(f"{where}: size_m = {self.size!r} must be three edges > 0 m")
        if self.kind == "mesh" and not getattr(self.mesh, "closed", False):
            raise ValueError(f"{where}: the mesh {getattr(self.mesh, 'source', '')} must be watertight to have a volume")
        for label, value in (("position_m", self.position), ("orientation_deg", self.orientation_deg)):
            array = np.asarray(value, dtype=float)
            if array.shape != (3,) or not np.all(np.isfinite(array)):
                raise ValueError(f"{where}: {label} = {value!r} must be three finite numbers")

    def local(self):
        """(mass, centroid in the component frame, inertia about the centroid in the component frame)."""
        if self.kind == "point":
            return float(self.mass), np.zeros(3), np.zeros((3, 3))
        if self.kind == "mesh":
            import trimesh

            shape = trimesh.Trimesh(self.mesh.vertices, self.mesh.faces, process=False)
            volume = float(shape.volume)
            density = self.density if self.density is not None else self.mass / volume
            shape.density = density
            return float(shape.mass), np.array(shape.center_mass), np.array(shape.moment_inertia)
        if self.kind == "box":
            a, b, c = (float(x) for x in self.size)
            volume = a * b * c
            mass = self.mass if self.mass is not None else self.density * volume
            return mass, np.zeros(3), mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
        if self.kind == "cylinder":
            r, h = float(self.radius), float(self.length)
            mass = self.mass if self.mass is not None else self.density * math.pi * r * r * h
            side = mass * (3.0 * r * r + h * h) / 12.0
            return mass, np.zeros(3), np.diag([side, side, 0.5 * mass * r * r])
        r = float(self.radius)
        mass = self.mass if self.mass is not None else self.density * 4.0 / 3.0 * math.pi * r**3
        return mass, np.zeros(3), np.eye(3) * 0.4 * mass * r * r

    def in_body(self):
        """(mass, centroid in B0, inertia about the centroid in B0 axes)."""
        mass, centroid, inertia = self.local()
        rotation = euler_321_matrix(*self.orientation_deg)
        return mass, np.asarray(self.position, dtype=float) + rotation @ centroid, rotation @ inertia @ rotation.T


def combine(components) -> MassProperties:
    """Mass, CoM and inertia about the CoM of a list of components (module docstring)."""
    parts = [component.in_body() for component in components]
    if not parts:
        raise ValueError("host.components is empty: give at least one component")
    total = sum(m for m, _, _ in parts)
    com = sum(m * p for m, p, _ in parts) / total
    inertia = np.zeros((3, 3))
    for m, p, i in parts:
        d = p - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass=float(total), com=com, inertia=0.5 * (inertia + inertia.T))
