"""Convex flat-faced bodies under Sentman free-molecular flow.

A body is a set of flat faces, each with area (m^2), unit outward normal and centroid (m), in body
axes B0. Every face carries the uniform Sentman load of its incidence, applied at its centroid (exact for
a flat face). **Shadowing is ignored**, which is exact because the body must be convex: no face can hide
another from the free stream. Convexity is checked on construction -- every face centroid must lie on
the inner side of every face plane -- and non-convex sets are rejected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shiftmass.kernels import sentman
from shiftmass.models.aero.gas import FlowTerms

NORMAL_TOLERANCE = 1e-9
"""Allowed | |n| - 1 | of a face normal."""
CONVEXITY_TOLERANCE = 1e-9
"""Allowed protrusion of a centroid beyond a face plane, relative to the body size."""


def _frozen(array) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class PanelBody:
    """Convex flat-faced body: ``areas`` (n,) m^2, ``normals`` (n, 3) unit outward, ``centroids`` (n, 3) m."""

    areas: np.ndarray
    normals: np.ndarray
    centroids: np.ndarray

    def __post_init__(self):
        areas, normals, centroids = _frozen(self.areas), _frozen(self.normals), _frozen(self.centroids)
        n = areas.shape[0] if areas.ndim == 1 else -1
        if n < 1 or normals.shape != (n, 3) or centroids.shape != (n, 3):
            raise ValueError(f"areas {areas.shape}, normals {normals.shape} and centroids {centroids.shape} "
                             "must have shapes (n,), (n, 3), (n, 3) with n >= 1")
        for i in range(n):
            if not (np.isfinite(areas[i]) and areas[i] > 0.0):
                raise ValueError(f"areas[{i}] = {float(areas[i])!r} m^2 is degenerate; face areas must be finite and > 0")
            norm = float(np.linalg.norm(normals[i]))
            if not abs(norm - 1.0) <= NORMAL_TOLERANCE:
                raise ValueError(f"normals[{i}] = {normals[i].tolist()} has norm {norm!r}; outward normals "
                                 f"must be unit vectors (|n| = 1 within {NORMAL_TOLERANCE})")
        if not np.all(np.isfinite(centroids)):
            raise ValueError(f"centroids = {centroids.tolist()} must be finite (m)")
        size = max(float(np.ptp(centroids, axis=0).max()), float(np.sqrt(areas.max())))
        # protrusion[i, j]: height of centroid j above the plane of face i
        protrusion = np.einsum("ik,ijk->ij", normals, centroids[None, :, :] - centroids[:, None, :])
        i, j = np.unravel_index(np.argmax(protrusion), protrusion.shape)
        if protrusion[i, j] > CONVEXITY_TOLERANCE * size:
            raise ValueError(f"faces are not convex: centroid of face {j} lies {float(protrusion[i, j])!r} m outside "
                             f"the plane of face {i} (allowed range: <= {CONVEXITY_TOLERANCE * size:.3g} m); "
                             "only convex bodies are supported because shadowing is ignored")
        object.__setattr__(self, "areas", areas)
        object.__setattr__(self, "normals", normals)
        object.__setattr__(self, "centroids", centroids)

    def force_torque(self, flow_dir, dynamic_pressure: float, terms: FlowTerms, about=(0.0, 0.0, 0.0)):
        """Force (N) and torque (N m) about ``about`` (m), body axes, for unit flow direction ``i_F`` (body
        axes), ``dynamic_pressure`` rho v^2/2 (Pa) and the mixture ``terms`` of one gas state."""
        force = np.empty(3)
        torque = np.empty(3)
        sentman.panel_force_torque(np.asarray(flow_dir, dtype=float), self.normals, self.areas, self.centroids,
                                   np.asarray(about, dtype=float), float(dynamic_pressure),
                                   np.atleast_1d(terms.speed_ratios).astype(float),
                                   np.atleast_1d(terms.vr_ratios).astype(float),
                                   np.broadcast_to(terms.weights, np.shape(terms.speed_ratios)).astype(float),
                                   force, torque)
        return force, torque


def box(lengths, centre=(0.0, 0.0, 0.0)) -> PanelBody:
    """Rectangular box with edge ``lengths`` (lx, ly, lz) in m along the body axes, centred at ``centre``."""
    lengths = np.asarray(lengths, dtype=float)
    centre = np.asarray(centre, dtype=float)
    areas, normals, centroids = [], [], []
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        for sign in (1.0, -1.0):
            normal = np.zeros(3)
            normal[axis] = sign
            areas.append(lengths[others[0]] * lengths[others[1]])
            normals.append(normal)
            centroids.append(centre + 0.5 * lengths[axis] * normal)
    return PanelBody(areas=np.array(areas), normals=np.array(normals), centroids=np.array(centroids))


def cubesat_3u(centre=(0.0, 0.0, 0.0)) -> PanelBody:
    """3U CubeSat 0.34 x 0.1 x 0.1 m, long axis along the roll axis i (flying end-on at zero attitude)."""
    return box((0.34, 0.1, 0.1), centre)


def flat_plate(area: float, normal, centroid=(0.0, 0.0, 0.0), two_sided: bool = False) -> PanelBody:
    """Flat plate of ``area`` (m^2) with unit ``normal``; ``two_sided`` adds the back face (normal -n)."""
    normal = np.asarray(normal, dtype=float)
    normals = [normal, -normal] if two_sided else [normal]
    return PanelBody(areas=np.full(len(normals), area), normals=np.array(normals),
                     centroids=np.tile(np.asarray(centroid, dtype=float), (len(normals), 1)))
