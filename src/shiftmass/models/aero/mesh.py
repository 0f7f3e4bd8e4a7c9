"""Triangle-mesh spacecraft under Sentman free-molecular flow, with self-shadowing.

A :class:`MeshBody` is a triangle mesh in body axes B0 (m): vertices, facets (outward counter-clockwise
winding), and per-facet material groups carrying a gas-surface interaction (energy accommodation, wall
temperature). A mesh may be non-convex and hold several bodies (connected components, e.g. a bus and
deployed panels). Each facet carries the uniform Sentman load of ``kernels/sentman.py`` on its *lit* area
at the lit part's centroid; the lit part comes from the occlusion test of ``kernels/mesh_shadow.py``
(rasterisation on the plane normal to the flow, error stated there). A convex mesh skips the test (exact).

Files are read with ``trimesh`` (STL binary/ASCII, OBJ). :func:`load_mesh` checks, each with one message
naming the file and the first bad facet: missing/unreadable file, zero-area facets, open or non-manifold
bodies (unless ``watertight=False``), inconsistent winding, inward normals, implausible size (wrong unit).
Material groups: OBJ ``o``/``g`` names, else connected bodies ``body0``, ``body1``, ... (ordered by first
facet); a side table ``{group: {"accommodation": a, "wall_temperature_k": T}}`` sets their materials
(key ``"*"`` for every group not named).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shiftmass.kernels import mesh_shadow
from shiftmass.models.aero.gas import FlowTerms, SurfaceInteraction

UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3, "in": 0.0254, "ft": 0.3048}
"""Length units accepted for mesh files (factor to metres)."""
MAX_SIZE_M = 50.0
"""Largest plausible spacecraft extent (m): the ISS is ~110 m, a VLEO satellite a few metres."""
MIN_SIZE_M = 0.01
"""Smallest plausible spacecraft extent (m)."""
ZERO_AREA = 1e-12
"""Facet area below ``ZERO_AREA * extent^2`` counts as zero (degenerate)."""
DEFAULT_RESOLUTION = 256
"""Default rasterisation resolution (pixels across the mesh's bounding diameter)."""
PANEL_NORMAL_TOLERANCE = 1e-12
"""Facets of one material group whose unit normals agree to this (per component) form one Sentman panel."""
CONVEXITY_TOLERANCE = 1e-9
"""Allowed protrusion of a vertex beyond a facet plane, relative to the extent, for the convex path."""


class MeshError(ValueError):
    """A mesh file or array set that cannot be used; the message names the source and the first bad facet."""


@dataclass(frozen=True)
class Material:
    """Gas-surface interaction tag of a facet group; ``None`` takes the value given at evaluation time."""

    accommodation: float | None = None
    wall_temperature: float | None = None


def _face_geometry(vertices, faces):
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    cross = np.cross(b - a, c - a)
    double = np.linalg.norm(cross, axis=1)
    return 0.5 * double, cross, (a + b + c) / 3.0


def _edge_table(faces):
    """Directed edges (E, 2), the facet of each, and the undirected key of each."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    owner = np.tile(np.arange(faces.shape[0]), 3)
    undirected = np.sort(directed, axis=1)
    return directed, owner, undirected


def _components(n_vertices, faces):
    """Connected-component label of each facet (components ordered by their first facet)."""
    parent = np.arange(n_vertices)

    def find(i):
        root = i
        while parent[root] != root:
            root = parent[root]
        while parent[i] != root:
            parent[i], i = root, parent[i]
        return root

    for f in faces:
        r0 = find(f[0])
        for v in f[1:]:
            r = find(v)
            if r != r0:
                parent[r] = r0
    roots = np.array([find(f[0]) for f in faces])
    _, first = np.unique(roots, return_index=True)
    order = {roots[i]: k for k, i in enumerate(sorted(first))}
    return np.array([order[r] for r in roots], dtype=np.int64)


def check_mesh(vertices, faces, source: str, watertight: bool = True) -> np.ndarray:
    """Validate a mesh (m); returns the body label of each facet. Raises :class:`MeshError` naming
    ``source`` and the first bad facet (0-based index, as in the file's facet order)."""
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise MeshError(f"{source}: expected triangles, got vertices {vertices.shape} and facets {faces.shape}")
    if not np.all(np.isfinite(vertices)):
        bad = int(np.argmax(~np.all(np.isfinite(vertices[faces]).reshape(len(faces), -1), axis=1)))
        raise MeshError(f"{source}: facet {bad} has a non-finite vertex {vertices[faces[bad]].tolist()}")
    used = vertices[np.unique(faces)]
    extent = float(np.linalg.norm(np.ptp(used, axis=0)))
    if not MIN_SIZE_M <= extent <= MAX_SIZE_M:
        raise MeshError(f"{source}: the mesh spans {extent:.4g} m (bounding-box diagonal), outside the plausible "
                        f"[{MIN_SIZE_M:g}, {MAX_SIZE_M:g}] m of a spacecraft; wrong unit? pass unit= one of "
                        f"{sorted(UNITS)} (the file is read as the given unit and converted to metres)")
    areas, cross, _ = _face_geometry(vertices, faces)
    tiny = np.flatnonzero(~(areas > ZERO_AREA * extent**2))
    if tiny.size:
        f = int(tiny[0])
        raise MeshError(f"{source}: facet {f} has zero area ({areas[f]:.3g} m^2; vertices "
                        f"{vertices[faces[f]].tolist()} m); {tiny.size} degenerate facet(s) in all: remove them")
    bodies = _components(vertices.shape[0], faces)
    directed, owner, undirected = _edge_table(faces)
    _, inverse, counts = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    if watertight:
        bad_edge = counts[inverse] != 2
        if np.any(bad_edge):
            f = int(owner[bad_edge].min())
            edge = undirected[bad_edge & (owner == f)][0]
            n_use = int(counts[inverse[np.flatnonzero(bad_edge & (owner == f))[0]]])
            kind = "an open boundary (the body is not closed)" if n_use == 1 else f"shared by {n_use} facets (non-manifold)"
            raise MeshError(f"{source}: facet {f} (body {int(bodies[f])}) has edge {edge.tolist()} on {kind}; "
                            "every body must be watertight (or load it with watertight=False for thin sheets)")
    _, dcounts = np.unique(directed, axis=0, return_counts=True)
    if np.any(dcounts > 1):
        keys, dinverse = np.unique(directed, axis=0, return_inverse=True)[0:2]
        dup = np.bincount(dinverse.ravel())[dinverse.ravel()] > 1
        f = int(owner[dup].min())
        raise MeshError(f"{source}: facet {f} (body {int(bodies[f])}) is wound against its neighbour (an edge is "
                        "traversed twice in the same direction): inconsistent normals; fix the facet orientation")
    if watertight:
        a = vertices[faces[:, 0]]
        volume6 = np.einsum("ij,ij->i", a, cross)
        for body in range(int(bodies.max()) + 1):
            members = bodies == body
            if np.sum(volume6[members]) < 0.0:
                f = int(np.flatnonzero(members)[0])
                raise MeshError(f"{source}: body {body} (first facet {f}) has inward normals (negative enclosed "
                                "volume): the facets are flipped; reverse their winding")
    return bodies


@dataclass(frozen=True)
class MeshBody:
    """Checked triangle mesh in B0 (m), facets sorted by material group.

    ``vertices`` (V, 3) m; ``faces`` (F, 3) vertex indices; ``group_names`` and ``materials`` one per group;
    ``group_start`` (G + 1,) facet offsets of the groups; ``closed``: every body watertight (then only
    windward facets can occlude); ``source``: where the mesh came from (messages, hashes); ``resolution``:
    rasterisation pixels across the bounding diameter.
    """

    vertices: np.ndarray
    faces: np.ndarray
    group_names: tuple
    materials: tuple
    group_start: np.ndarray
    closed: bool
    source: str = "<arrays>"
    resolution: int = DEFAULT_RESOLUTION
    face_index: np.ndarray = field(default=None, repr=False)
    """Index of each (sorted) facet in the source file's facet order."""
    bodies: np.ndarray = field(default=None, repr=False)
    """Connected body (component) of each (sorted) facet."""

    def __post_init__(self):
        for name in ("vertices", "faces", "group_start"):
            array = np.ascontiguousarray(getattr(self, name), dtype=float if name == "vertices" else np.int64)
            array.flags.writeable = False
            object.__setattr__(self, name, array)
        if self.face_index is None:
            object.__setattr__(self, "face_index", np.arange(self.faces.shape[0]))
        if self.bodies is None:
            object.__setattr__(self, "bodies", _components(self.vertices.shape[0], self.faces))
        object.__setattr__(self, "bodies", np.ascontiguousarray(self.bodies, dtype=np.int64))
        if not (isinstance(self.resolution, int) and 16 <= self.resolution <= 8192):
            raise MeshError(f"{self.source}: resolution = {self.resolution!r} must be an integer in [16, 8192] pixels")
        areas, cross, centroids = _face_geometry(self.vertices, self.faces)
        normals = cross / (2.0 * areas[:, None])
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        centre = 0.5 * (lo + hi)
        radius = float(np.max(np.linalg.norm(self.vertices - centre, axis=1))) * (1.0 + 1e-9)
        extent = float(np.linalg.norm(hi - lo))
        height = np.einsum("fk,vk->fv", normals, self.vertices) - np.einsum("fk,fk->f", normals, centroids)[:, None]
        convex = bool(np.max(height) <= CONVEXITY_TOLERANCE * extent)
        for name, value in (("areas", areas), ("normals", normals), ("centroids", centroids),
                            ("centre", centre)):
            value = np.ascontiguousarray(value)
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "extent", extent)
        object.__setattr__(self, "convex", convex)
        # panels: facets of one group with the same normal (to PANEL_NORMAL_TOLERANCE), see kernels/mesh_shadow
        group = np.repeat(np.arange(len(self.group_start) - 1), np.diff(self.group_start))
        key = np.column_stack([group, np.round(normals / PANEL_NORMAL_TOLERANCE)])
        _, first, facet_panel = np.unique(key, axis=0, return_index=True, return_inverse=True)
        panel_group_start = np.searchsorted(group[first], np.arange(len(self.group_start)))
        for name, value in (("facet_panel", facet_panel.ravel().astype(np.int64)),
                            ("panel_normals", normals[first]), ("panel_group_start", panel_group_start.astype(np.int64))):
            value = np.ascontiguousarray(value)
            value.flags.writeable = False
            object.__setattr__(self, name, value)

    @classmethod
    def from_arrays(cls, vertices, faces, groups=None, materials=None, watertight: bool = True,
                    source: str = "<arrays>", resolution: int = DEFAULT_RESOLUTION,
                    group_names=None) -> MeshBody:
        """Checked mesh from arrays (m). ``groups``: per-facet group label (int), default the connected
        bodies; ``group_names`` names of the labels; ``materials``: side table (see module docstring)."""
        vertices = np.asarray(vertices, dtype=float)
        faces = np.asarray(faces, dtype=np.int64)
        if faces.ndim == 2 and faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise MeshError(f"{source}: facet vertex indices must lie in [0, {len(vertices) - 1}]")
        bodies = check_mesh(vertices, faces, source, watertight)
        if groups is None:
            groups = bodies
            group_names = [f"body{k}" for k in range(int(bodies.max()) + 1)]
        groups = np.asarray(groups, dtype=np.int64)
        if group_names is None:
            group_names = [f"group{k}" for k in range(int(groups.max()) + 1)]
        table = dict(materials or {})
        unknown = sorted(set(table) - set(group_names) - {"*"})
        if unknown:
            raise MeshError(f"{source}: materials name group(s) {unknown} that the mesh does not have; its groups "
                            f"are {list(group_names)} (use \"*\" for all others)")
        order = np.argsort(groups, kind="stable")
        present = np.unique(groups)
        start = np.searchsorted(groups[order], np.append(present, present[-1] + 1))
        names = tuple(group_names[g] for g in present)
        mats = tuple(_material(source, name, table.get(name, table.get("*"))) for name in names)
        return cls(vertices=vertices, faces=faces[order], group_names=names, materials=mats, group_start=start,
                   closed=bool(watertight), source=source, resolution=resolution, face_index=order,
                   bodies=bodies[order])

    @property
    def hash(self) -> str:
        """SHA-256 of the geometry (vertices and facets, m) and material tags."""
        digest = hashlib.sha256()
        digest.update(np.ascontiguousarray(self.vertices).tobytes())
        digest.update(np.ascontiguousarray(self.faces).tobytes())
        digest.update(repr((self.group_names, self.materials)).encode())
        return digest.hexdigest()

    def with_resolution(self, resolution: int) -> MeshBody:
        """The same mesh rasterised with ``resolution`` pixels across its bounding diameter."""
        return MeshBody(self.vertices, self.faces, self.group_names, self.materials, self.group_start, self.closed,
                        self.source, int(resolution), self.face_index, self.bodies)

    @property
    def kernel_geometry(self) -> tuple:
        """The mesh as the ``geometry`` tuple of ``kernels/mesh_shadow.py`` (field order ``GEOMETRY``)."""
        return (self.vertices, self.faces, self.bodies, self.normals, self.areas, self.centroids, self.centre,
                float(self.radius), int(self.resolution), not self.closed, float(self.depth_tolerance),
                self.facet_panel, self.panel_normals, self.panel_group_start)

    @property
    def pixel_size(self) -> float:
        """Side of one rasterisation pixel (m)."""
        return 2.0 * self.radius / self.resolution

    @property
    def depth_tolerance(self) -> float:
        """Upstream height (m) by which an occluder must lead a surface point to shadow it."""
        return 1e-9 * self.extent

    def lit_areas(self, flow_dir):
        """Lit area (F,) m^2 and lit-part centroid (F, 3) m of each facet for unit upstream direction
        ``flow_dir`` = i_F (body axes), facets in this body's (group-sorted) order."""
        flow = _unit(flow_dir)
        fraction = np.ones(self.areas.shape[0])
        lit = np.array(self.centroids)
        mesh_shadow.lit_fractions(flow, self.kernel_geometry, fraction, lit)
        return self.areas * fraction, lit

    def vr_table(self, speed, gas_constants, accommodation: float, wall_temperature: float, law_code: int):
        """Re-emission ratios (..., G, K) per group for mixture terms of specific gas constants (..., K)."""
        from shiftmass.kernels.sentman import reemission_speed_ratio_ufunc
        acc = np.array([accommodation if m.accommodation is None else m.accommodation for m in self.materials])
        wall = np.array([wall_temperature if m.wall_temperature is None else m.wall_temperature
                         for m in self.materials])
        speed = np.asarray(speed, dtype=float)[..., None, None]
        gas = np.asarray(gas_constants, dtype=float)[..., None, :]
        return reemission_speed_ratio_ufunc(speed, gas, wall[:, None], acc[:, None], law_code)

    def force_torque_groups(self, flow_dir, dynamic_pressure: float, speed_ratios, vr_by_group, weights,
                            about=(0.0, 0.0, 0.0), shadowing: bool | None = None):
        """Force (N) and torque about ``about`` (N m), body axes. ``speed_ratios`` (K,), ``weights`` (K,)
        and ``vr_by_group`` (G, K) describe the mixture; ``shadowing`` None = test unless convex."""
        flow = _unit(flow_dir)
        shadow = (not self.convex) if shadowing is None else bool(shadowing)
        force, torque = np.empty(3), np.empty(3)
        mesh_shadow.shadowed_force_torque(
            flow, self.kernel_geometry, shadow, np.asarray(about, dtype=float), float(dynamic_pressure),
            np.ascontiguousarray(speed_ratios, dtype=float),
            np.ascontiguousarray(vr_by_group, dtype=float), np.ascontiguousarray(weights, dtype=float), force, torque)
        return force, torque

    def force_torque(self, flow_dir, dynamic_pressure: float, terms: FlowTerms, about=(0.0, 0.0, 0.0),
                     shadowing: bool | None = None):
        """Force and torque for one gas state whose ``terms`` hold one set of re-emission ratios for every
        group (the PanelBody interface; groups' own materials are ignored here, see
        :meth:`force_torque_groups`)."""
        s = np.atleast_1d(terms.speed_ratios).astype(float)
        vr = np.tile(np.atleast_1d(terms.vr_ratios).astype(float), (len(self.materials), 1))
        w = np.broadcast_to(terms.weights, s.shape).astype(float)
        return self.force_torque_groups(flow_dir, dynamic_pressure, s, vr, w, about, shadowing)


def _unit(vector) -> np.ndarray:
    vector = np.asarray(vector, dtype=float)
    norm = float(np.linalg.norm(vector)) if vector.shape == (3,) else float("nan")
    if not (np.all(np.isfinite(vector)) and norm > 0.0):
        raise ValueError(f"flow direction = {np.asarray(vector).tolist()} must be a finite, non-zero 3-vector")
    return vector / norm


def _material(source: str, name: str, entry) -> Material:
    if entry is None:
        return Material()
    if isinstance(entry, Material):
        return entry
    if not isinstance(entry, dict) or set(entry) - {"accommodation", "wall_temperature_k"}:
        raise MeshError(f"{source}: materials[{name!r}] = {entry!r} must be a table with keys 'accommodation' "
                        "(in [0, 1]) and/or 'wall_temperature_k' (K, > 0)")
    acc, wall = entry.get("accommodation"), entry.get("wall_temperature_k")
    try:
        SurfaceInteraction(0.5 if acc is None else float(acc), 300.0 if wall is None else float(wall))
    except (TypeError, ValueError) as exc:
        raise MeshError(f"{source}: materials[{name!r}]: {exc}") from None
    return Material(None if acc is None else float(acc), None if wall is None else float(wall))


def _obj_groups(path: Path, n_faces: int):
    """Per-triangle group labels and names from the ``o``/``g`` lines of an OBJ file (fan triangulation of
    polygons, trimesh's order); None when the file has fewer than two groups or the count disagrees."""
    names, labels, current = [], [], None
    with open(path, errors="replace") as handle:
        for line in handle:
            parts = line.split()
            if not parts:
                continue
            if parts[0] in ("o", "g") and len(parts) > 1:
                current = " ".join(parts[1:])
                if current not in names:
                    names.append(current)
            elif parts[0] == "f":
                if current is None:
                    current = "default"
                    names.append(current)
                labels.extend([names.index(current)] * max(len(parts) - 3, 0))
    if len(names) < 2 or len(labels) != n_faces:
        return None, None
    return np.array(labels, dtype=np.int64), names


def load_mesh(path, unit: str = "m", materials=None, watertight: bool = True,
              resolution: int = DEFAULT_RESOLUTION) -> MeshBody:
    """Read an STL (binary or ASCII) or OBJ file with trimesh, convert ``unit`` to metres and check it
    (see the module docstring). ``materials``: side table of group materials; ``watertight=False`` allows
    open sheets (then every facet may occlude). Raises FileNotFoundError or :class:`MeshError`."""
    import trimesh

    path = Path(path)
    if unit not in UNITS:
        raise MeshError(f"{path}: unit = {unit!r} is not known; choose one of {sorted(UNITS)}")
    if not path.is_file():
        raise FileNotFoundError(f"mesh file {path} does not exist (or is not a file)")
    if path.suffix.lower() not in (".stl", ".obj"):
        raise MeshError(f"{path}: unsupported mesh format {path.suffix!r}; use .stl (binary or ASCII) or .obj")
    try:
        loaded = trimesh.load_mesh(str(path), process=False)
    except Exception as exc:  # trimesh raises many exception types on malformed files
        raise MeshError(f"{path}: cannot be read as a mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise MeshError(f"{path}: holds no triangles (empty or not a mesh file)")
    faces_raw = np.asarray(loaded.faces, dtype=np.int64)
    groups, names = (None, None)
    if path.suffix.lower() == ".obj":
        groups, names = _obj_groups(path, faces_raw.shape[0])
    # merge coincident vertices (STL stores a triangle soup) without touching the facets
    merged = trimesh.Trimesh(np.asarray(loaded.vertices, dtype=float) * UNITS[unit], faces_raw, process=False)
    merged.merge_vertices(merge_tex=True, merge_norm=True)
    return MeshBody.from_arrays(np.asarray(merged.vertices), np.asarray(merged.faces), groups, materials,
                                watertight, str(path), resolution, names)
