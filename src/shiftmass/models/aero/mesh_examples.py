"""Example meshes built in code (m, body axes B0): a finely divided box and a 6U-like bus with two deployed
solar panels, for tests, benchmarks and ``examples/mesh_6u``.

6U-like bus (CubeSat Design Specification 6U envelope, 0.34 x 0.226 x 0.1 m) flying its long axis along the
velocity (roll **i**), with two 0.30 x 0.20 x 0.004 m panels rooted just behind the aft corners of the ±**j**
faces, their spans swept back by ``sweep_deg`` (30°) from **j** about **k** and then canted up by the
dihedral angle ``dihedral_deg`` (20°) about **i** (a shallow V seen from ahead). Swept-back panels put the
centre of pressure behind the bus centre: the "shuttlecock" that makes the spacecraft weathervane into the
flow; the dihedral makes no panel edge parallel to a bus edge. Each part is a closed box (its own body).
"""

from __future__ import annotations

import math

import numpy as np

from shiftmass.models.aero.mesh import MeshBody

BUS_SIZE = (0.34, 0.226, 0.1)
"""6U bus edges (m) along roll, pitch, yaw."""
PANEL_SPAN, PANEL_CHORD, PANEL_THICKNESS = 0.30, 0.20, 0.004
"""Panel span (outward), chord (along k) and thickness (m)."""
HINGE_GAP = 0.005
"""Clearance between the aft face of the bus and a panel root (m)."""
SWEEP_DEG = 30.0
"""Sweep-back of each panel's span from the j axis (deg)."""
DIHEDRAL_DEG = 20.0
"""Dihedral: cant of each panel's span above the i-j plane (deg)."""


def box_grid(size, divisions, centre=(0.0, 0.0, 0.0), rotation=None):
    """Closed box of edge ``size`` (m) whose faces are cut into a grid of ``divisions`` (nx, ny, nz) cells
    per edge (2 triangles per cell, outward winding), rotated by ``rotation`` (3x3) then moved to
    ``centre``; returns ``(vertices, faces)`` with shared vertices (watertight)."""
    size = np.asarray(size, dtype=float)
    n = [int(d) for d in divisions]
    points, faces, index = [], [], {}

    def vertex(key):
        if key not in index:
            index[key] = len(points)
            points.append([key[a] / n[a] - 0.5 for a in range(3)])
        return index[key]

    for axis in range(3):
        u_axis, v_axis = (axis + 1) % 3, (axis + 2) % 3  # (u, v, axis) right-handed
        for side in (0, n[axis]):
            for i in range(n[u_axis]):
                for j in range(n[v_axis]):
                    corners = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        key = [0, 0, 0]
                        key[axis], key[u_axis], key[v_axis] = side, i + di, j + dj
                        corners.append(vertex(tuple(key)))
                    if side == 0:  # outward normal along -axis: reverse the winding
                        corners = corners[::-1]
                    faces.append([corners[0], corners[1], corners[2]])
                    faces.append([corners[0], corners[2], corners[3]])
    vertices = np.array(points) * size
    if rotation is not None:
        vertices = vertices @ np.asarray(rotation, dtype=float).T
    return vertices + np.asarray(centre, dtype=float), np.array(faces, dtype=np.int64)


def _rotation_x(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rotation_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def six_u_with_panels_arrays(sweep_deg: float = SWEEP_DEG, dihedral_deg: float = DIHEDRAL_DEG,
                             cells_per_metre: float = 30.0):
    """Vertices and facets of the 6U bus with two swept, canted panels (module docstring); the bus centre at
    the origin. ``cells_per_metre`` sets the facet size (30 -> 1,036 facets; 75 -> 6,080)."""
    lx, ly, lz = BUS_SIZE
    parts = [box_grid(BUS_SIZE, [max(1, round(e * cells_per_metre)) for e in BUS_SIZE])]
    panel = (PANEL_THICKNESS, PANEL_SPAN, PANEL_CHORD)
    cells = [1, max(1, round(PANEL_SPAN * cells_per_metre)), max(1, round(PANEL_CHORD * cells_per_metre))]
    for sign in (1.0, -1.0):
        # local axes of the +j panel: thickness x, span y, chord z; swept back about k, then canted about i
        rotation = _rotation_x(sign * math.radians(dihedral_deg)) @ _rotation_z(sign * math.radians(sweep_deg))
        if sign < 0.0:
            rotation = rotation @ np.diag([1.0, -1.0, -1.0])  # span along -j, still a proper rotation
        span = rotation[:, 1]
        root = np.array([-0.5 * lx - HINGE_GAP, sign * 0.5 * ly, 0.0])
        parts.append(box_grid(panel, cells, root + 0.5 * PANEL_SPAN * span, rotation))
    vertices, faces, offset = [], [], 0
    for v, f in parts:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.vstack(vertices), np.vstack(faces)


def six_u_with_panels(sweep_deg: float = SWEEP_DEG, dihedral_deg: float = DIHEDRAL_DEG,
                      cells_per_metre: float = 30.0, resolution: int | None = None, materials=None) -> MeshBody:
    """The 6U bus with two swept panels as a checked :class:`MeshBody` (groups body0 = bus, body1/2 =
    panels)."""
    vertices, faces = six_u_with_panels_arrays(sweep_deg, dihedral_deg, cells_per_metre)
    extra = {} if resolution is None else {"resolution": int(resolution)}
    return MeshBody.from_arrays(vertices, faces, materials=materials, source="six_u_with_panels", **extra)
