"""Self-shadowing of a triangle mesh in free-molecular flow: which part of each facet the free stream reaches.

Pure numba kernels (SI units, no validation; the typed wrapper is ``shiftmass.models.aero.mesh``).

Method: rasterisation on the plane normal to the flow (a z-buffer "seen from upstream"). With ``i_F`` the
unit upstream flow direction (conventions: the gas streams along ``-i_F``) and ``(e1, e2)`` an orthonormal
basis of the plane normal to ``i_F``, every vertex ``x`` maps to ``(u, w) = ((x - c) . e1, (x - c) . e2)``
and to its upstream height ``h = (x - c) . i_F``. The square ``[-R, R]^2`` (``R`` the radius of the sphere
about ``c`` holding the mesh) is cut into ``N x N`` pixels of side ``dx = 2R/N``:

1. pass 1 keeps, per pixel, the largest height of any occluding facet whose projection covers the pixel
   centre (heights interpolated barycentrically, stable for facets seen edge-on);
2. pass 2 walks each windward facet (``gamma = i_F . n > 0``) over the pixel centres its projection covers
   (``n_cover``); a centre is *visible* when no facet lies upstream of it by more than ``depth_tolerance``.
   The facet's lit fraction is ``f = n_visible / n_cover`` and its lit part's centroid is the facet point of
   mean barycentric coordinates of the visible centres. A facet that no other facet covers keeps ``f = 1``
   and its exact centroid (so convex bodies are reproduced exactly, to round-off); a facet so small that no
   pixel centre falls inside it is point-tested at its centroid against the facet that won the centroid's
   pixel (wholly dark if that facet's projection holds the centroid and lies upstream of it, else lit).

Error of the lit area of a partially shadowed facet: sampling the shadow edge with pixel centres gives an
error bounded by about ``(projected shadow-edge length) x dx / gamma`` (each edge pixel is counted wholly lit
or wholly dark), i.e. first order in ``dx``; unshadowed facets are exact.

Leeward facets (``gamma <= 0``) receive only the thermal part of the Sentman flux. They are hidden only by
*other bodies* (connected components) lying upstream, never by their own body: a leeward facet's upstream
ray always crosses its own closed body, and counting that would remove the lee loads of every convex body
(the convex mesh stays identical to the panel model of ``kernels/sentman.py``). Testing them against the
other bodies keeps the loads continuous when a facet shadowed by another body turns from windward to
leeward (its grazing load ``q A / (s sqrt(pi))`` would otherwise switch on abruptly).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from shiftmass.kernels.sentman import panel_loads


INSIDE_MARGIN = 1e-9
"""Barycentric margin of the sub-pixel point test (a point this close to an outline is not covered)."""


@njit(cache=True, inline="always")
def plane_basis(ix, iy, iz):
    """Orthonormal ``(e1, e2)`` normal to the unit vector ``(ix, iy, iz)`` (right-handed: e1 x e2 = i_F)."""
    ax, ay, az = abs(ix), abs(iy), abs(iz)
    # cross i_F with the coordinate axis least aligned with it
    if ax <= ay and ax <= az:
        cx, cy, cz = 0.0, iz, -iy
    elif ay <= az:
        cx, cy, cz = -iz, 0.0, ix
    else:
        cx, cy, cz = iy, -ix, 0.0
    norm = math.sqrt(cx * cx + cy * cy + cz * cz)
    e1x, e1y, e1z = cx / norm, cy / norm, cz / norm
    # e2 = i_F x e1
    e2x = iy * e1z - iz * e1y
    e2y = iz * e1x - ix * e1z
    e2z = ix * e1y - iy * e1x
    return e1x, e1y, e1z, e2x, e2y, e2z


@njit(cache=True, inline="always")
def _covers(faces, g, pu, pw, ph, u, w, height):
    """True when facet g's projection holds the plane point (u, w) at an upstream height above ``height``."""
    v0, v1, v2 = faces[g, 0], faces[g, 1], faces[g, 2]
    u0, w0 = pu[v0], pw[v0]
    det = (pu[v1] - u0) * (pw[v2] - w0) - (pu[v2] - u0) * (pw[v1] - w0)
    if det == 0.0:
        return False
    b1 = ((u - u0) * (pw[v2] - w0) - (pu[v2] - u0) * (w - w0)) / det
    b2 = ((pu[v1] - u0) * (w - w0) - (u - u0) * (pw[v1] - w0)) / det
    b0 = 1.0 - b1 - b2
    # strictly inside: a point on g's outline (e.g. an edge-on facet seen along its own body's silhouette)
    # is not covered
    if b0 <= INSIDE_MARGIN or b1 <= INSIDE_MARGIN or b2 <= INSIDE_MARGIN:
        return False
    return b0 * ph[v0] + b1 * ph[v1] + b2 * ph[v2] > height


@njit(cache=True)
def _rasterise(flow, vertices, faces, bodies, normals, centre, radius, resolution, occluders_all, depth_tolerance,
               zbuf, winner, fraction, lit_centroid, centroids):
    """Both passes for one flow direction ``flow`` (unit i_F): writes ``fraction`` (F,) and ``lit_centroid``
    (F, 3); ``zbuf`` (N*N,) and ``winner`` (N*N,) are scratch (upstream-most height and its facet per pixel)."""
    ix, iy, iz = flow[0], flow[1], flow[2]
    e1x, e1y, e1z, e2x, e2y, e2z = plane_basis(ix, iy, iz)
    n_px = resolution
    dx = 2.0 * radius / n_px
    inv_dx = 1.0 / dx
    for k in range(n_px * n_px):
        zbuf[k] = -np.inf
        winner[k] = -1
    n_vertices = vertices.shape[0]
    pu = np.empty(n_vertices)
    pw = np.empty(n_vertices)
    ph = np.empty(n_vertices)
    for v in range(n_vertices):
        x = vertices[v, 0] - centre[0]
        y = vertices[v, 1] - centre[1]
        z = vertices[v, 2] - centre[2]
        pu[v] = x * e1x + y * e1y + z * e1z
        pw[v] = x * e2x + y * e2y + z * e2z
        ph[v] = x * ix + y * iy + z * iz
    n_faces = faces.shape[0]
    several_bodies = False
    for f in range(n_faces):
        if bodies[f] != bodies[0]:
            several_bodies = True
            break
    for p in range(2):
        for f in range(n_faces):
            gamma = ix * normals[f, 0] + iy * normals[f, 1] + iz * normals[f, 2]
            windward = gamma > 0.0
            if p == 0 and not (occluders_all or windward):
                continue
            if p == 1:
                fraction[f] = 1.0
                lit_centroid[f, 0] = centroids[f, 0]
                lit_centroid[f, 1] = centroids[f, 1]
                lit_centroid[f, 2] = centroids[f, 2]
                if not (windward or several_bodies):
                    continue
            v0, v1, v2 = faces[f, 0], faces[f, 1], faces[f, 2]
            u0, u1, u2 = pu[v0], pu[v1], pu[v2]
            w0, w1, w2 = pw[v0], pw[v1], pw[v2]
            h0, h1, h2 = ph[v0], ph[v1], ph[v2]
            det = (u1 - u0) * (w2 - w0) - (u2 - u0) * (w1 - w0)
            n_cover = 0
            n_visible = 0
            s1 = 0.0
            s2 = 0.0
            if det != 0.0:
                inv = 1.0 / det
                a_lo = max(0, int(math.ceil((min(u0, min(u1, u2)) + radius) * inv_dx - 0.5)))
                a_hi = min(n_px - 1, int(math.floor((max(u0, max(u1, u2)) + radius) * inv_dx - 0.5)))
                b_lo = max(0, int(math.ceil((min(w0, min(w1, w2)) + radius) * inv_dx - 0.5)))
                b_hi = min(n_px - 1, int(math.floor((max(w0, max(w1, w2)) + radius) * inv_dx - 0.5)))
                # barycentrics are affine in the pixel centre: b = c + du * a + dw * b
                c1u, c1w = (w2 - w0) * inv, -(u2 - u0) * inv
                c2u, c2w = -(w1 - w0) * inv, (u1 - u0) * inv
                for a in range(a_lo, a_hi + 1):
                    du = -radius + (a + 0.5) * dx - u0
                    row1 = du * c1u
                    row2 = du * c2u
                    for b in range(b_lo, b_hi + 1):
                        dw = -radius + (b + 0.5) * dx - w0
                        b1 = row1 + dw * c1w
                        b2 = row2 + dw * c2w
                        b0 = 1.0 - b1 - b2
                        if b0 < 0.0 or b1 < 0.0 or b2 < 0.0:
                            continue
                        h = b0 * h0 + b1 * h1 + b2 * h2
                        k = a * n_px + b
                        if p == 0:
                            if h > zbuf[k]:
                                zbuf[k] = h
                                winner[k] = f
                        else:
                            n_cover += 1
                            # leeward facets are hidden by other bodies only (module docstring)
                            if zbuf[k] <= h + depth_tolerance or not (windward or bodies[winner[k]] != bodies[f]):
                                n_visible += 1
                                s1 += b1
                                s2 += b2
            if p == 0:
                continue
            if n_cover == 0:
                # sub-pixel facet: point test of its centroid against the facet that won the centroid's pixel
                uc = (u0 + u1 + u2) / 3.0
                wc = (w0 + w1 + w2) / 3.0
                a = min(n_px - 1, max(0, int(math.floor((uc + radius) * inv_dx))))
                b = min(n_px - 1, max(0, int(math.floor((wc + radius) * inv_dx))))
                g = winner[a * n_px + b]
                if g >= 0 and g != f and (windward or bodies[g] != bodies[f]) and _covers(faces, g, pu, pw, ph, uc, wc,
                                                 (h0 + h1 + h2) / 3.0 + depth_tolerance):
                    fraction[f] = 0.0
            elif n_visible < n_cover:
                fraction[f] = n_visible / n_cover
                if n_visible > 0:
                    m1 = s1 / n_visible
                    m2 = s2 / n_visible
                    m0 = 1.0 - m1 - m2
                    for c in range(3):
                        lit_centroid[f, c] = m0 * vertices[v0, c] + m1 * vertices[v1, c] + m2 * vertices[v2, c]


@njit(cache=True)
def lit_fractions(flow, vertices, faces, bodies, normals, centroids, centre, radius, resolution, occluders_all,
                  depth_tolerance, fraction, lit_centroid):
    """Lit fraction (F,) and lit-part centroid (F, 3, m) of every facet for unit upstream direction ``flow``."""
    zbuf = np.empty(resolution * resolution)
    winner = np.empty(resolution * resolution, dtype=np.int64)
    _rasterise(flow, vertices, faces, bodies, normals, centre, radius, resolution, occluders_all, depth_tolerance,
               zbuf, winner, fraction, lit_centroid, centroids)


@njit(cache=True, error_model="numpy")
def group_loads(ix, iy, iz, normals, lit_areas, lit_centroid, group_start, ax, ay, az, dynamic_pressure,
                speed_ratios, vr_ratios, weights):
    """Force and torque (fx, fy, fz, tx, ty, tz) summed over material groups, each through the shared
    Sentman panel sum ``kernels.sentman.panel_loads`` on the lit areas and lit centroids.

    Facets ``group_start[g] : group_start[g + 1]`` form material group g; ``vr_ratios`` (G, K) holds the
    re-emission ratio of mixture term k on group g (its accommodation and wall temperature);
    ``speed_ratios`` (K,) and ``weights`` (K,) are shared by all groups.
    """
    fx = fy = fz = tx = ty = tz = 0.0
    n_terms = speed_ratios.shape[0]
    for g in range(group_start.shape[0] - 1):
        lo, hi = group_start[g], group_start[g + 1]
        loads = panel_loads(ix, iy, iz, normals[lo:hi], lit_areas[lo:hi], lit_centroid[lo:hi], ax, ay, az,
                            dynamic_pressure, speed_ratios, 0, vr_ratios[g], 0, weights, 0, n_terms)
        fx += loads[0]
        fy += loads[1]
        fz += loads[2]
        tx += loads[3]
        ty += loads[4]
        tz += loads[5]
    return fx, fy, fz, tx, ty, tz


@njit(cache=True)
def shadowed_force_torque_scratch(flow, vertices, faces, bodies, normals, areas, centroids, group_start, centre,
                                  radius, resolution, shadowing, occluders_all, depth_tolerance, about,
                                  dynamic_pressure, speed_ratios, vr_ratios, weights, force_out, torque_out, zbuf,
                                  winner, fraction, lit_areas, lit):
    """:func:`shadowed_force_torque` with caller-owned scratch: ``zbuf`` (N*N,), ``winner`` (N*N,) int64,
    ``fraction``, ``lit_areas`` (F,), ``lit`` (F, 3) (no allocation per call)."""
    n = areas.shape[0]
    if shadowing:
        _rasterise(flow, vertices, faces, bodies, normals, centre, radius, resolution, occluders_all,
                   depth_tolerance, zbuf, winner, fraction, lit, centroids)
        for f in range(n):
            lit_areas[f] = areas[f] * fraction[f]
    else:
        for f in range(n):
            lit_areas[f] = areas[f]
            lit[f, 0] = centroids[f, 0]
            lit[f, 1] = centroids[f, 1]
            lit[f, 2] = centroids[f, 2]
    loads = group_loads(flow[0], flow[1], flow[2], normals, lit_areas, lit, group_start, about[0], about[1],
                        about[2], dynamic_pressure, speed_ratios, vr_ratios, weights)
    for c in range(3):
        force_out[c] = loads[c]
        torque_out[c] = loads[3 + c]


@njit(cache=True)
def shadowed_force_torque(flow, vertices, faces, bodies, normals, areas, centroids, group_start, centre, radius,
                          resolution, shadowing, occluders_all, depth_tolerance, about,
                          dynamic_pressure, speed_ratios, vr_ratios, weights, force_out, torque_out):
    """Force (N) and torque about ``about`` (N m), body axes, of the shadowed mesh for unit upstream
    direction ``flow``; ``shadowing = False`` skips the occlusion test (exact for convex meshes)."""
    n = areas.shape[0]
    shadowed_force_torque_scratch(flow, vertices, faces, bodies, normals, areas, centroids, group_start, centre,
                                  radius, resolution, shadowing, occluders_all, depth_tolerance, about,
                                  dynamic_pressure, speed_ratios, vr_ratios, weights, force_out, torque_out,
                                  np.empty(resolution * resolution), np.empty(resolution * resolution, dtype=np.int64),
                                  np.empty(n), np.empty(n), np.empty((n, 3)))


@njit(cache=True, parallel=True)
def sweep_lit(flows, vertices, faces, bodies, normals, centroids, centre, radius, resolution, occluders_all,
              depth_tolerance, lit_areas_out, lit_centroid_out, areas):
    """Lit areas (D, F) and lit centroids (D, F, 3) for D flow directions, in parallel over directions."""
    for d in prange(flows.shape[0]):
        zbuf = np.empty(resolution * resolution)
        winner = np.empty(resolution * resolution, dtype=np.int64)
        fraction = np.empty(faces.shape[0])
        _rasterise(flows[d], vertices, faces, bodies, normals, centre, radius, resolution, occluders_all,
                   depth_tolerance, zbuf, winner, fraction, lit_centroid_out[d], centroids)
        for f in range(faces.shape[0]):
            lit_areas_out[d, f] = areas[f] * fraction[f]


@njit(cache=True, parallel=True)
def sweep_loads(flows, normals, lit_areas, lit_centroid, group_start, about, speed_ratios, vr_ratios, weights,
                out):
    """Force and torque coefficients per unit dynamic pressure, ``out`` (D, C, 6): direction d, condition c
    (``speed_ratios`` (C, K), ``vr_ratios`` (C, G, K), ``weights`` (C, K)), on precomputed lit geometry."""
    for d in prange(flows.shape[0]):
        for c in range(speed_ratios.shape[0]):
            loads = group_loads(flows[d, 0], flows[d, 1], flows[d, 2], normals, lit_areas[d], lit_centroid[d],
                                group_start, about[0], about[1], about[2], 1.0, speed_ratios[c], vr_ratios[c],
                                weights[c])
            for j in range(6):
                out[d, c, j] = loads[j]
