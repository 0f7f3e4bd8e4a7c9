"""Mesh-host plant builder (``host.kind = "mesh"``; kernel ``kernels/plugins/mesh_plant.py``): your own
spacecraft from a mesh file, its aerodynamic database in the loop.

Frames: the mesh file's axes are the body axes; B0 has its origin at the host CoM, so a mesh point ``x``
is at ``x - com`` in B0 (``com``: host CoM in mesh axes, ``host.com_m``). The database
(``models/aero/mesh_database.py``) is read from ``host.database_file`` or, when absent, built once and cached
beside the mesh as ``<mesh>.<sha256[:12]>.aerodb.nc`` (keyed by the mesh hash and the shadow resolution).

Controller estimate (the LQR of the box host is designed on a box model): ``face_areas`` are the mesh's
projected areas along i, j, k, and ``centre`` is the equivalent centre of pressure in B0 whose box model
reproduces the database's end-on drag line (y, z: ``F x T / |F|^2``) and the mean of its pitch and yaw
stiffness (x: ``dT_y/da / D = -dT_z/db / D``), both at zero flow angles for atomic oxygen at s = 7.9.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shiftmass.kernels.plugins import mesh_plant
from shiftmass.models.aero.gas import MOLAR_GAS_CONSTANT, MOLAR_MASSES, SurfaceInteraction, flow_terms
from shiftmass.models.aero.mesh import MeshBody, load_mesh
from shiftmass.models.aero.mesh_database import MeshDatabase, build
from shiftmass.models.environment.track import EnvironmentSamples
from shiftmass.simulation.cubesat import DEFAULT_INTERACTION, BoxPlant
from shiftmass.simulation.tracks import SplineTrack, relative_flow_eci, spline_track

_AO = 2  # index of atomic oxygen in SPECIES
LOOP_CHANNELS = 14
"""Truth channels the loop interpolates for the mesh plant (the box plant's 0–13); the term weights follow."""


@functools.lru_cache(maxsize=8)
def _cached_mesh(path: str, unit: str, mtime: float) -> MeshBody:
    return load_mesh(path, unit)


@functools.lru_cache(maxsize=8)
def _cached_database(path: str, unit: str, mtime: float, database: str | None) -> MeshDatabase:
    mesh = _cached_mesh(path, unit, mtime)
    if database is not None:
        db = MeshDatabase.load(database)
        if db.settings.get("mesh_sha256") != mesh.hash:
            raise ValueError(f"host.database_file {database} was built for another mesh (sha256 "
                             f"{str(db.settings.get('mesh_sha256'))[:12]}, {path} has {mesh.hash[:12]}); rebuild "
                             f"it with `shiftmass aero build {path} --out {database}`")
        return db
    cache = Path(f"{path}.{mesh.hash[:12]}.r{mesh.resolution}.aerodb.nc")
    if cache.exists():
        return MeshDatabase.load(cache)
    db = build(mesh, step_deg=5.0)
    temporary = cache.with_name(f"{cache.name}.{os.getpid()}.tmp")
    try:  # atomic: parallel workers may build the same cache
        db.save(temporary)
        os.replace(temporary, cache)
    except OSError:
        temporary.unlink(missing_ok=True)  # read-only folder: keep it in memory
    return db


def mesh_and_database(path, unit: str = "m", database=None) -> tuple[MeshBody, MeshDatabase]:
    """The checked mesh and its database (read from ``database`` or from / into the cache beside the mesh)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"host.mesh_file {path} does not exist")
    mtime = path.stat().st_mtime
    return (_cached_mesh(str(path), unit, mtime),
            _cached_database(str(path), unit, mtime, None if database is None else str(database)))


def oxygen_reemission(speed: float, interaction: SurfaceInteraction) -> float:
    """(v_r/v_inf) of atomic oxygen at ``speed`` (m/s) for ``interaction`` (Eq. 28)."""
    from shiftmass.kernels.sentman import reemission_speed_ratio

    return float(reemission_speed_ratio(speed, MOLAR_GAS_CONSTANT / MOLAR_MASSES[_AO], interaction.wall_temperature,
                                        interaction.accommodation, interaction.law.code))


@dataclass(frozen=True)
class MeshPlant(BoxPlant):
    """Mesh host with sliding masses: :class:`BoxPlant` physics with the aerodynamics of ``database``
    (of ``mesh``, whose origin is at ``system.host.reference_point`` in B0). ``size``: the mesh's bounding
    box edges (m)."""

    mesh: MeshBody = None
    database: MeshDatabase = None

    derivative = staticmethod(mesh_plant.derivative)
    post_step = staticmethod(mesh_plant.post_step)
    record = staticmethod(mesh_plant.record)

    def __post_init__(self):
        super().__post_init__()
        if not isinstance(self.mesh, MeshBody) or not isinstance(self.database, MeshDatabase):
            raise ValueError("a mesh plant needs the MeshBody and its MeshDatabase")

    @property
    def origin(self) -> np.ndarray:
        """Mesh origin in B0 (m): −(host CoM in mesh axes)."""
        return np.asarray(self.system.host.reference_point, dtype=float)

    @functools.cached_property
    def face_areas(self) -> np.ndarray:
        """Projected areas (m²) of the mesh seen along i, j, k (windward facets, no shadowing)."""
        normals, areas = self.mesh.normals, self.mesh.areas
        areas = np.array([float(np.sum(areas * np.clip(normals[:, k], 0.0, None))) for k in range(3)])
        areas.flags.writeable = False
        return areas

    def _end_on(self):
        """(force, torque about the B0 origin) per unit q, end-on flow (i_F = +i), atomic oxygen, s = 7.9."""
        vr = np.full((self.database.n_parts - 1, 1), oxygen_reemission(7700.0, DEFAULT_INTERACTION))

        def loads(a, b):
            flow = np.array([math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b)])
            return self.database.loads(flow, 1.0, [7.9], [1.0], vr, about=-self.origin)

        return loads

    @functools.cached_property
    def centre(self) -> np.ndarray:
        """Equivalent centre of pressure in B0 for the controller's box model (module docstring); computed once
        per plant (ten database evaluations), as every run's parameters need it."""
        loads = self._end_on()
        force, torque = loads(0.0, 0.0)
        drag = -force[0]
        h = 1e-3
        pitch = (loads(h, 0.0)[1][1] - loads(-h, 0.0)[1][1]) / (2 * h)
        yaw = (loads(0.0, h)[1][2] - loads(0.0, -h)[1][2]) / (2 * h)
        centre = np.cross(force, torque) / float(force @ force)
        centre[0] = 0.5 * (pitch - yaw) / drag
        centre.flags.writeable = False
        return centre

    @property
    def reference_area(self) -> float:
        """A_ref (m²): the projected area seen along roll i (flow-facing at the target attitude)."""
        return float(self.face_areas[0])

    parameters_need_truth = True
    """The kernel reads the database term weights' spline from the truth track (``closed_loop.prepare_run``
    passes the track to :meth:`parameters`)."""

    def parameters(self, truth: MeshTruthTrack | None = None) -> tuple:
        """Kernel parameters (layout of ``kernels/plugins/mesh_plant.py``) for a run on the truth track ``truth``
        (:meth:`truth_track`: the loop channels and the term weights' spline the kernel reads itself)."""
        n_terms = self.database.coefficients.shape[2]
        weights = getattr(truth, "weights", None)
        if weights is None or weights.coefficients.shape[1] != n_terms or np.any(weights.exp_mask):
            raise ValueError(f"a mesh plant's parameters need its truth track (MeshPlant.truth_track, with the "
                             f"spline of the {n_terms} database term weights)")
        box = super().parameters()
        mesh = self.mesh
        centroids = np.ascontiguousarray(mesh.centroids + self.origin)
        area_centre = (mesh.areas @ mesh.centroids) / mesh.areas.sum() + self.origin
        return box[:16] + (np.ascontiguousarray(mesh.normals), np.ascontiguousarray(mesh.areas), centroids,
                           box[19], area_centre, self.database.coefficients, np.array([self.database.step]),
                           self.origin.copy(), np.zeros((5, 16, 6)), np.full(4, np.nan),
                           np.ascontiguousarray(weights.coefficients), np.array([weights.t0, weights.step]))

    def truth_values(self, samples: EnvironmentSamples, interaction: SurfaceInteraction = DEFAULT_INTERACTION,
                     drag_coefficient=None) -> np.ndarray:
        """Truth channels (n, 14 + M), layout of ``kernels/plugins/mesh_plant.py``: the box channels 0–13,
        then the database term weights of the true mixture (species with zero mass fraction along the
        whole grid left out). With ``drag_coefficient`` the dynamic pressure is scaled so that the end-on
        drag referenced to :attr:`reference_area` equals it."""
        db = self.database
        v_rel = relative_flow_eci(samples)
        speed = np.linalg.norm(v_rel, axis=1)
        terms = flow_terms(speed, samples.temperature, samples.number_density, interaction)
        weights = np.broadcast_to(terms.weights, terms.speed_ratios.shape)
        gas_constants = MOLAR_GAS_CONSTANT / MOLAR_MASSES
        from shiftmass.kernels.sentman import reemission_speed_ratio_ufunc

        n_s, n_p = db.values.shape[0], db.n_parts
        term_weights = np.zeros((speed.size, n_s, n_p))
        for k in np.flatnonzero(np.any(weights > 0.0, axis=0)):
            basis = db.speed_basis(terms.speed_ratios[:, k])  # (n, n_s)
            parts = [np.ones(speed.size)]
            for material in db.part_materials:
                acc = interaction.accommodation if material.accommodation is None else material.accommodation
                wall = interaction.wall_temperature if material.wall_temperature is None else material.wall_temperature
                parts.append(reemission_speed_ratio_ufunc(speed, gas_constants[k], wall, acc, interaction.law.code))
            term_weights += weights[:, k, None, None] * basis[:, :, None] * np.stack(parts, axis=-1)[:, None, :]
        pressure = 0.5 * samples.density * speed**2
        if drag_coefficient is not None:
            target = np.broadcast_to(np.asarray(drag_coefficient, dtype=float), speed.shape)
            end_on = np.array([self._end_on_drag(w) for w in term_weights.reshape(speed.size, -1)])
            pressure = pressure * target * self.reference_area / end_on
        solar = self.disturbances.channels_eci(samples)[:, 6:]
        return np.hstack([v_rel, pressure[:, None], samples.r_eci, samples.b_eci, solar,
                          term_weights.reshape(speed.size, -1)])

    def _end_on_drag(self, weights) -> float:
        from shiftmass.kernels.mesh_database import database_loads

        return -database_loads(1.0, 0.0, 0.0, self.database.coefficients, self.database.step, weights)[0]

    def truth_track(self, samples: EnvironmentSamples, interaction: SurfaceInteraction = DEFAULT_INTERACTION,
                    drag_coefficient=None) -> MeshTruthTrack:
        """:meth:`truth_values` splined on the environment grid: channels 0–13 for the loop, the term weights
        beside them (each channel is splined on its own, so the split changes no value)."""
        values = self.truth_values(samples, interaction, drag_coefficient)
        loop = spline_track(samples.t_s, values[:, :LOOP_CHANNELS])
        return MeshTruthTrack(loop.coefficients, loop.t0, loop.step, loop.exp_mask,
                              weights=spline_track(samples.t_s, values[:, LOOP_CHANNELS:]))


@dataclass(frozen=True)
class MeshTruthTrack(SplineTrack):
    """The mesh plant's truth track: the loop channels 0–13 (``kernels/plugins/mesh_plant.py``) and ``weights``,
    the spline of the database term weights on the same grid, which the plant kernel evaluates itself (in
    its parameters) instead of the loop."""

    weights: SplineTrack = None
