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


SWEEP_BLOCK = 8
"""Flow directions per parallel task of :func:`sweep_lit` (each task allocates one depth buffer)."""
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
def raster_scratch(resolution, n_vertices, n_faces, n_bodies):
    """Scratch of :func:`rasterise` for a mesh: ``(zbuf (N*N,), winner (N*N,) int64, counts (2, F) int64,
    body_box (n_bodies, 4) int64, projected (3, V), touched (4,) int64)``, the depth buffer clean (-inf, no
    facet). Reuse it across calls (each call leaves only the pixels it wrote to clean up at the next)."""
    zbuf = np.full(resolution * resolution, -np.inf)
    winner = np.full(resolution * resolution, -1, dtype=np.int64)
    touched = np.array([0, -1, 0, -1], dtype=np.int64)
    return (zbuf, winner, np.zeros((2, n_faces), dtype=np.int64), np.zeros((n_bodies, 4), dtype=np.int64),
            np.empty((3, n_vertices)), touched)


@njit(cache=True, inline="always")
def _pixel_range(lo, hi, radius, inv_dx, n_px):
    """First and last pixel index (clipped to the buffer) whose centre lies in [lo, hi] (plane coordinate)."""
    return (max(0, int(math.ceil((lo + radius) * inv_dx - 0.5))),
            min(n_px - 1, int(math.floor((hi + radius) * inv_dx - 0.5))))


@njit(cache=True)
def rasterise(flow, vertices, faces, bodies, normals, centre, radius, resolution, occluders_all, depth_tolerance,
              scratch, fraction, lit_centroid, centroids):
    """Both passes for one flow direction ``flow`` (unit i_F): writes ``fraction`` (F,) and ``lit_centroid``
    (F, 3); ``scratch`` from :func:`raster_scratch` (depth buffer = upstream-most height and its facet per
    pixel, the per-facet pixel counts, the per-body pixel boxes, the projected vertices).

    Pass 1 also counts, per occluding facet, the pixel centres it covers and those it wins (is upstream-most
    at). Pass 2 skips, as wholly lit, every facet that wins all the pixel centres it covers (the test of pass
    2 would find each visible: the same height against itself) and every leeward facet whose pixel box meets
    no other body's occluders (only other bodies hide it); both shortcuts give the bits of the full test."""
    zbuf, winner, counts, body_box, projected, touched = scratch
    ix, iy, iz = flow[0], flow[1], flow[2]
    e1x, e1y, e1z, e2x, e2y, e2z = plane_basis(ix, iy, iz)
    n_px = resolution
    dx = 2.0 * radius / n_px
    inv_dx = 1.0 / dx
    # clean what the previous call wrote
    for a in range(touched[0], touched[1] + 1):
        for k in range(a * n_px + touched[2], a * n_px + touched[3] + 1):
            zbuf[k] = -np.inf
            winner[k] = -1
    touched[0], touched[1], touched[2], touched[3] = n_px, -1, n_px, -1
    for g in range(body_box.shape[0]):
        body_box[g, 0], body_box[g, 1], body_box[g, 2], body_box[g, 3] = n_px, -1, n_px, -1
    pu, pw, ph = projected[0], projected[1], projected[2]
    for v in range(vertices.shape[0]):
        x = vertices[v, 0] - centre[0]
        y = vertices[v, 1] - centre[1]
        z = vertices[v, 2] - centre[2]
        pu[v] = x * e1x + y * e1y + z * e1z
        pw[v] = x * e2x + y * e2y + z * e2z
        ph[v] = x * ix + y * iy + z * iz
    n_faces = faces.shape[0]
    n_cover_of, n_win_of = counts[0], counts[1]
    several_bodies = False
    for f in range(n_faces):
        n_cover_of[f] = 0
        n_win_of[f] = 0
        if bodies[f] != bodies[0]:
            several_bodies = True
    for p in range(2):
        for f in range(n_faces):
            gamma = ix * normals[f, 0] + iy * normals[f, 1] + iz * normals[f, 2]
            windward = gamma > 0.0
            occluder = occluders_all or windward
            if p == 0 and not occluder:
                continue
            if p == 1:
                fraction[f] = 1.0
                lit_centroid[f, 0] = centroids[f, 0]
                lit_centroid[f, 1] = centroids[f, 1]
                lit_centroid[f, 2] = centroids[f, 2]
                if not (windward or several_bodies):
                    continue
                if n_cover_of[f] > 0 and n_win_of[f] == n_cover_of[f]:
                    continue  # wins every pixel centre it covers: wholly lit
            v0, v1, v2 = faces[f, 0], faces[f, 1], faces[f, 2]
            u0, u1, u2 = pu[v0], pu[v1], pu[v2]
            w0, w1, w2 = pw[v0], pw[v1], pw[v2]
            a_lo, a_hi = _pixel_range(min(u0, min(u1, u2)), max(u0, max(u1, u2)), radius, inv_dx, n_px)
            b_lo, b_hi = _pixel_range(min(w0, min(w1, w2)), max(w0, max(w1, w2)), radius, inv_dx, n_px)
            if p == 1:
                if not windward:
                    # hidden by other bodies only: lit unless another body's occluders reach its pixel box
                    # (widened by a pixel for the centroid test of a sub-pixel facet)
                    reached = False
                    for g in range(body_box.shape[0]):
                        if (g != bodies[f] and body_box[g, 1] >= 0 and body_box[g, 0] <= a_hi + 1
                                and a_lo - 1 <= body_box[g, 1]
                                and body_box[g, 2] <= b_hi + 1 and b_lo - 1 <= body_box[g, 3]):
                            reached = True
                            break
                    if not reached:
                        continue
            h0, h1, h2 = ph[v0], ph[v1], ph[v2]
            det = (u1 - u0) * (w2 - w0) - (u2 - u0) * (w1 - w0)
            n_cover = 0
            n_visible = 0
            s1 = 0.0
            s2 = 0.0
            if det != 0.0:
                if p == 0 and a_lo <= a_hi and b_lo <= b_hi:
                    touched[0], touched[1] = min(touched[0], a_lo), max(touched[1], a_hi)
                    touched[2], touched[3] = min(touched[2], b_lo), max(touched[3], b_hi)
                    box = body_box[bodies[f]]
                    box[0], box[1] = min(box[0], a_lo), max(box[1], a_hi)
                    box[2], box[3] = min(box[2], b_lo), max(box[3], b_hi)
                inv = 1.0 / det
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
                            n_cover += 1
                            if h > zbuf[k]:
                                if winner[k] >= 0:
                                    n_win_of[winner[k]] -= 1
                                zbuf[k] = h
                                winner[k] = f
                                n_win_of[f] += 1
                        else:
                            n_cover += 1
                            # leeward facets are hidden by other bodies only (module docstring)
                            if zbuf[k] <= h + depth_tolerance or not (windward or bodies[winner[k]] != bodies[f]):
                                n_visible += 1
                                s1 += b1
                                s2 += b2
            if p == 0:
                n_cover_of[f] = n_cover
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


GEOMETRY = ("vertices", "faces", "bodies", "normals", "areas", "centroids", "centre", "radius", "resolution",
            "occluders_all", "depth_tolerance", "facet_panel", "panel_normals", "panel_group_start")
"""Fields of the ``geometry`` tuple the kernels below take (``MeshBody.kernel_geometry``): the mesh (m, body
axes), its bounding sphere, the rasterisation settings, and its *panels*: facets of one material group with
the same normal (to 1e-12) merged, ``facet_panel`` (F,) the panel of each facet, ``panel_normals`` (P, 3),
``panel_group_start`` (G + 1,) the panel offsets of the groups. A flat face cut into many triangles carries
one uniform Sentman load per unit area, so the load of its lit triangles is exactly the load of one panel of
their summed lit area at their area-weighted lit centroid: the panel sum evaluates the Sentman
coefficients once per panel instead of once per facet."""


@njit(cache=True)
def evaluation_scratch(geometry):
    """Scratch of :func:`shadowed_force_torque_scratch` for ``geometry``: (raster scratch, fraction (F,),
    lit areas (F,), lit centroids (F, 3), panel areas (P,), panel centroids (P, 3))."""
    vertices, faces, bodies, resolution, panel_normals = geometry[0], geometry[1], geometry[2], geometry[8], geometry[12]
    n_bodies = 1
    for f in range(bodies.shape[0]):
        n_bodies = max(n_bodies, bodies[f] + 1)
    n, n_panels = faces.shape[0], panel_normals.shape[0]
    return (raster_scratch(resolution, vertices.shape[0], n, n_bodies), np.empty(n), np.empty(n), np.empty((n, 3)),
            np.empty(n_panels), np.empty((n_panels, 3)))


@njit(cache=True)
def lit_geometry(flow, geometry, shadowing, raster, fraction, lit_areas, lit):
    """Lit area (F,) and lit-part centroid (F, 3) of every facet for unit upstream direction ``flow``
    (``shadowing`` False: every facet wholly lit)."""
    vertices, faces, bodies, normals, areas, centroids, centre, radius, resolution, occluders_all, tolerance = (
        geometry[0], geometry[1], geometry[2], geometry[3], geometry[4], geometry[5], geometry[6], geometry[7],
        geometry[8], geometry[9], geometry[10])
    n = areas.shape[0]
    if shadowing:
        rasterise(flow, vertices, faces, bodies, normals, centre, radius, resolution, occluders_all, tolerance,
                  raster, fraction, lit, centroids)
        for f in range(n):
            lit_areas[f] = areas[f] * fraction[f]
    else:
        for f in range(n):
            lit_areas[f] = areas[f]
            lit[f, 0] = centroids[f, 0]
            lit[f, 1] = centroids[f, 1]
            lit[f, 2] = centroids[f, 2]


@njit(cache=True)
def lit_fractions(flow, geometry, fraction, lit_centroid):
    """Lit fraction (F,) and lit-part centroid (F, 3, m) of every facet for unit upstream direction ``flow``."""
    vertices, faces, bodies, normals, centroids, centre, radius, resolution, occluders_all, tolerance = (
        geometry[0], geometry[1], geometry[2], geometry[3], geometry[5], geometry[6], geometry[7], geometry[8],
        geometry[9], geometry[10])
    rasterise(flow, vertices, faces, bodies, normals, centre, radius, resolution, occluders_all, tolerance,
              evaluation_scratch(geometry)[0], fraction, lit_centroid, centroids)


@njit(cache=True, inline="always")
def merge_panels(facet_panel, lit_areas, lit_centroid, panel_areas, panel_centroids):
    """Summed lit area (P,) and area-weighted lit centroid (P, 3) of every panel (module ``GEOMETRY``); a
    wholly dark panel keeps a zero area (its centroid is then irrelevant)."""
    for i in range(panel_areas.shape[0]):
        panel_areas[i] = 0.0
        panel_centroids[i, 0] = panel_centroids[i, 1] = panel_centroids[i, 2] = 0.0
    for f in range(facet_panel.shape[0]):
        i = facet_panel[f]
        area = lit_areas[f]
        panel_areas[i] += area
        panel_centroids[i, 0] += area * lit_centroid[f, 0]
        panel_centroids[i, 1] += area * lit_centroid[f, 1]
        panel_centroids[i, 2] += area * lit_centroid[f, 2]
    for i in range(panel_areas.shape[0]):
        if panel_areas[i] > 0.0:
            inverse = 1.0 / panel_areas[i]
            panel_centroids[i, 0] *= inverse
            panel_centroids[i, 1] *= inverse
            panel_centroids[i, 2] *= inverse


@njit(cache=True, error_model="numpy")
def group_loads(ix, iy, iz, normals, lit_areas, lit_centroid, group_start, ax, ay, az, dynamic_pressure,
                speed_ratios, vr_ratios, weights):
    """Force and torque (fx, fy, fz, tx, ty, tz) summed over material groups, each through the shared
    Sentman panel sum ``kernels.sentman.panel_loads`` on the lit areas and lit centroids.

    Panels ``group_start[g] : group_start[g + 1]`` form material group g; ``vr_ratios`` (G, K) holds the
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
def shadowed_force_torque_scratch(flow, geometry, shadowing, about, dynamic_pressure, speed_ratios, vr_ratios,
                                  weights, force_out, torque_out, scratch):
    """:func:`shadowed_force_torque` with caller-owned ``scratch`` (:func:`evaluation_scratch`; no allocation
    per call)."""
    raster, fraction, lit_areas, lit, panel_areas, panel_centroids = scratch
    lit_geometry(flow, geometry, shadowing, raster, fraction, lit_areas, lit)
    merge_panels(geometry[11], lit_areas, lit, panel_areas, panel_centroids)
    loads = group_loads(flow[0], flow[1], flow[2], geometry[12], panel_areas, panel_centroids, geometry[13],
                        about[0], about[1], about[2], dynamic_pressure, speed_ratios, vr_ratios, weights)
    for c in range(3):
        force_out[c] = loads[c]
        torque_out[c] = loads[3 + c]


@njit(cache=True)
def shadowed_force_torque(flow, geometry, shadowing, about, dynamic_pressure, speed_ratios, vr_ratios, weights,
                          force_out, torque_out):
    """Force (N) and torque about ``about`` (N m), body axes, of the shadowed mesh for unit upstream
    direction ``flow``; ``shadowing = False`` skips the occlusion test (exact for convex meshes)."""
    shadowed_force_torque_scratch(flow, geometry, shadowing, about, dynamic_pressure, speed_ratios, vr_ratios,
                                  weights, force_out, torque_out, evaluation_scratch(geometry))


@njit(cache=True, parallel=True)
def sweep_lit(flows, geometry, lit_areas_out, lit_centroid_out):
    """Lit areas (D, F) and lit centroids (D, F, 3) for D flow directions, in parallel over blocks of
    ``SWEEP_BLOCK`` directions (one scratch per block)."""
    n_blocks = (flows.shape[0] + SWEEP_BLOCK - 1) // SWEEP_BLOCK
    for block in prange(n_blocks):
        scratch = evaluation_scratch(geometry)
        for d in range(block * SWEEP_BLOCK, min(flows.shape[0], (block + 1) * SWEEP_BLOCK)):
            lit_geometry(flows[d], geometry, True, scratch[0], scratch[1], lit_areas_out[d], lit_centroid_out[d])


@njit(cache=True, parallel=True)
def sweep_loads(flows, geometry, lit_areas, lit_centroid, about, speed_ratios, vr_ratios, weights, out):
    """Force and torque coefficients per unit dynamic pressure, ``out`` (D, C, 6): direction d, condition c
    (``speed_ratios`` (C, K), ``vr_ratios`` (C, G, K), ``weights`` (C, K)), on precomputed lit geometry."""
    n_panels = geometry[12].shape[0]
    for d in prange(flows.shape[0]):
        panel_areas = np.empty(n_panels)
        panel_centroids = np.empty((n_panels, 3))
        merge_panels(geometry[11], lit_areas[d], lit_centroid[d], panel_areas, panel_centroids)
        for c in range(speed_ratios.shape[0]):
            loads = group_loads(flows[d, 0], flows[d, 1], flows[d, 2], geometry[12], panel_areas, panel_centroids,
                                geometry[13], about[0], about[1], about[2], 1.0, speed_ratios[c], vr_ratios[c],
                                weights[c])
            for j in range(6):
                out[d, c, j] = loads[j]
