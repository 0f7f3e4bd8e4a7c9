"""Mesh aerodynamics with self-shadowing: flat-plate closed form, cube = convex box path, sphere convergence,
tandem plates, concave L-bracket shadow area, mesh checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from scipy.special import erf

from shiftmass import aero
from shiftmass.kernels import sentman
from shiftmass.models.aero.gas import FlowTerms
from shiftmass.models.aero.mesh import MeshBody, MeshError
from shiftmass.models.aero.panels import box

SQRT_PI = math.sqrt(math.pi)


def _terms(s, vr):
    return FlowTerms(np.array([s]), np.array([vr]), np.array([1.0]))


def sheet(corner, edge_u, edge_v, two_sided=True):
    """Vertices and facets of a parallelogram sheet (normal edge_u x edge_v; plus its back when two-sided,
    on its own copy of the vertices so that each side is an orientable surface)."""
    c, u, v = (np.asarray(x, dtype=float) for x in (corner, edge_u, edge_v))
    vertices = np.array([c, c + u, c + u + v, c + v])
    faces = [[0, 1, 2], [0, 2, 3]]
    if two_sided:
        vertices = np.vstack([vertices, vertices])
        faces += [[4, 6, 5], [4, 7, 6]]
    return vertices, np.array(faces)


def combine(*parts):
    vertices, faces, offset = [], [], 0
    for v, f in parts:
        vertices.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.vstack(vertices), np.vstack(faces)


def sheets(*parts, resolution=512):
    vertices, faces = combine(*parts)
    return MeshBody.from_arrays(vertices, faces, watertight=False, resolution=resolution)


@pytest.mark.parametrize("attack_deg", [0.0, 5.0, 30.0, 45.0, 60.0, 89.0, 90.0])
def test_flat_plate_matches_sentman_closed_form(attack_deg):
    # two-sided plate, diffuse re-emission (Schaaf & Chambre / Sentman), per unit area and q:
    #   C_D = 2 exp(-s^2 sin^2 a)/(sqrt(pi) s) + 2 sin a (1 + 1/(2 s^2)) erf(s sin a) + sqrt(pi) sin^2 a vr
    #   C_L = cos a [erf(s sin a)/s^2 + sqrt(pi) sin a vr]
    s, vr, side = 7.5, 0.12, 0.4
    a = math.radians(attack_deg)
    sin_a, cos_a = math.sin(a), math.cos(a)
    normal = np.array([sin_a, 0.0, cos_a])
    u = np.array([0.0, side, 0.0])
    v = side * np.cross(normal, [0.0, 1.0, 0.0])  # in-plane, so that u x v is along +normal
    corner = np.array([0.3, -0.2, 0.1]) - 0.5 * (u + v)
    plate = sheets(sheet(corner, u, v))
    about = np.array([-0.1, 0.05, 0.2])
    force, torque = plate.force_torque((1.0, 0.0, 0.0), 2.0, _terms(s, vr), about=about, shadowing=True)
    c_d = (2 * math.exp(-(s * sin_a) ** 2) / (SQRT_PI * s) + 2 * sin_a * (1 + 0.5 / s**2) * erf(s * sin_a)
           + SQRT_PI * sin_a**2 * vr)
    c_l = cos_a * (erf(s * sin_a) / s**2 + SQRT_PI * sin_a * vr)
    expected = 2.0 * side**2 * np.array([-c_d, 0.0, -c_l])
    np.testing.assert_allclose(force, expected, rtol=1e-12, atol=1e-15)
    # a uniform load on a flat plate acts at its centre
    np.testing.assert_allclose(torque, np.cross(np.array([0.3, -0.2, 0.1]) - about, expected), rtol=1e-11,
                               atol=1e-15)


def test_cube_mesh_equals_convex_box_path_at_500_attitudes():
    size = (0.34, 0.1, 0.2)
    body = box(size, centre=(0.01, -0.02, 0.005))
    shape = trimesh.creation.box(size)
    mesh = MeshBody.from_arrays(shape.vertices + [0.01, -0.02, 0.005], shape.faces, resolution=256)
    assert mesh.convex and mesh.closed
    rng = np.random.default_rng(13)
    terms = FlowTerms(np.array([7.6, 5.4, 12.0]), np.array([0.13, 0.2, 0.09]), np.array([0.7, 0.2, 0.1]))
    about = np.array([0.02, 0.01, -0.03])
    for _ in range(500):
        flow = rng.normal(size=3)
        flow /= np.linalg.norm(flow)
        ref_force, ref_torque = body.force_torque(flow, 1.3, terms, about)
        scale = np.linalg.norm(ref_force)
        for shadowing in (True, False):  # the occlusion test finds no false shadow on the convex cube
            force, torque = mesh.force_torque(flow, 1.3, terms, about, shadowing=shadowing)
            assert np.max(np.abs(force - ref_force)) <= 1e-10 * scale
            assert np.max(np.abs(torque - ref_torque)) <= 1e-10 * scale * 0.34


def test_icosphere_converges_to_sphere_closed_form():
    s, vr, radius = 7.5, 0.12, 0.5
    exact = sentman.sphere_drag_coefficient(s, vr)
    sizes, errors = [], []
    for level in range(1, 6):
        sphere = trimesh.creation.icosphere(subdivisions=level, radius=radius)
        mesh = MeshBody.from_arrays(sphere.vertices, sphere.faces, resolution=256)
        force, torque = mesh.force_torque((0.3, -0.5, 0.8), 1.0, _terms(s, vr), shadowing=True)
        # convex: the occlusion test must not darken any facet
        np.testing.assert_allclose(force, mesh.force_torque((0.3, -0.5, 0.8), 1.0, _terms(s, vr),
                                                            shadowing=False)[0], rtol=1e-12)
        cd = np.linalg.norm(force) / (math.pi * radius**2)
        sizes.append(math.sqrt(4 * math.pi / len(sphere.faces)))
        errors.append(abs(cd - exact) / exact)
    order = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    print(f"icosphere C_D relative errors {['%.2e' % e for e in errors]}, fitted order {order:.3f}")
    # a polyhedron inscribed in the sphere: area defect O(h^2), so second order
    assert 1.8 < order < 2.2
    assert errors[-1] < 4e-4  # 3.0e-4 at level 5 (5120 facets)


def _plate(x, side=0.3, y0=0.0):
    """Two-sided square plate normal to x at abscissa x, spanning y in [y0, y0 + side], z in [0, side]."""
    return sheet((x, y0, 0.0), (0.0, side, 0.0), (0.0, 0.0, side))


def _sentman_force(mesh, flow):
    return mesh.force_torque(flow, 1.0, _terms(7.5, 0.12), shadowing=True)[0]


def test_tandem_plates_drag_one_plate_and_two_when_turned():
    side, gap = 0.3, 0.2
    one = sheets(_plate(0.0, side))
    tandem = sheets(_plate(0.0, side), _plate(-gap, side))
    axial = np.array([1.0, 0.0, 0.0])  # flow from +x: the plate at -gap lies in the wake of the first
    np.testing.assert_allclose(_sentman_force(tandem, axial), _sentman_force(one, axial), rtol=1e-12)
    turned = np.array([0.0, 1.0, 0.0])  # flow turned 90 deg: both plates edge-on, none shadows the other
    np.testing.assert_allclose(_sentman_force(tandem, turned), 2 * _sentman_force(one, turned), rtol=1e-12)
    side_by_side = sheets(_plate(0.0, side), _plate(0.0, side, y0=side + 0.05))
    np.testing.assert_allclose(_sentman_force(side_by_side, axial), 2 * _sentman_force(one, axial), rtol=1e-12)
    # oblique flow: the rear plate is lit over the strip of width gap tan(theta) beside the front one's shadow
    for theta_deg in (5.0, 15.0, 30.0):
        theta = math.radians(theta_deg)
        flow = np.array([math.cos(theta), math.sin(theta), 0.0])
        lit, _ = tandem.lit_areas(flow)
        windward_rear = (tandem.normals @ flow > 0) & (tandem.centroids[:, 0] < -0.5 * gap)
        expected = side * min(side, gap * math.tan(theta))
        # pixel-centre sampling of the shadow edge (length `side`, projected) errs by < one pixel per row
        tolerance = side * tandem.pixel_size / (flow @ [1.0, 0.0, 0.0])
        assert abs(lit[windward_rear].sum() - expected) <= tolerance


def test_l_bracket_shadowed_area_at_20_flow_directions():
    # floor z = 0 (x in [0, a], y in [0, w]) and wall x = 0 (z in [0, b]), both two-sided sheets
    a, w, b = 0.4, 0.3, 0.25
    bracket = sheets(sheet((0.0, 0.0, 0.0), (a, 0.0, 0.0), (0.0, w, 0.0)),
                     sheet((0.0, 0.0, 0.0), (0.0, w, 0.0), (0.0, 0.0, b)), resolution=1024)
    rng = np.random.default_rng(20)
    floor_up = (np.abs(bracket.centroids[:, 2]) < 1e-12) & (bracket.normals[:, 2] > 0.5)
    worst = 0.0
    for _ in range(20):
        # flow from the wall's far side (i_F with ix < 0, iz > 0): the wall shades the floor near it
        ix, iy, iz = -rng.uniform(0.2, 1.0), rng.uniform(-0.6, 0.6), rng.uniform(0.4, 1.0)
        flow = np.array([ix, iy, iz]) / math.sqrt(ix * ix + iy * iy + iz * iz)
        ix, iy, iz = flow
        # the wall's shadow on z = 0: parallelogram x in [0, L], L = b |ix|/iz, sheared in y by -iy/iz z
        length, shear = b * abs(ix) / iz, abs(iy) / abs(ix)
        extent = min(length, a, w / shear if shear > 0 else math.inf)
        shadow = w * extent - 0.5 * shear * extent**2
        lit, _ = bracket.lit_areas(flow)
        error = abs(lit[floor_up].sum() - (a * w - shadow))
        # shadow boundary inside the floor: at most the projected top edge plus two slanted sides
        boundary = w + 2 * math.hypot(length, length * shear)
        tolerance = boundary * bracket.pixel_size / iz
        worst = max(worst, error / tolerance)
        assert error <= tolerance
    print(f"L bracket: worst lit-area error {worst:.2f} of the stated pixel bound")


def test_mesh_force_torque_api_matches_panel_model_for_atomic_oxygen(tmp_path):
    shape = trimesh.creation.box((0.3, 0.1, 0.1))
    path = tmp_path / "bus.stl"
    shape.export(path)
    mesh = aero.load_mesh(path)
    speed, rho, temp = 7700.0, 2e-11, 900.0
    force, torque = aero.mesh_force_torque(mesh, (-1.0, 0.1, 0.0), speed, rho, temp, accommodation=0.9,
                                           point=(0.05, 0.0, 0.0))
    # independent: pure O speed ratio and Koppenwallner re-emission ratio on the convex box panel model
    r_o = 8.314462618 / 15.9994e-3
    s = speed / math.sqrt(2 * r_o * temp)
    vr = math.sqrt(0.5 * (1 + 0.9 * (4 * r_o * 300.0 / speed**2 - 1)))
    ref_force, ref_torque = box((0.3, 0.1, 0.1)).force_torque(np.array([1.0, -0.1, 0.0]) / math.sqrt(1.01),
                                                              0.5 * rho * speed**2, _terms(s, vr), (0.05, 0, 0))
    # binary STL stores float32 vertices: relative geometry error ~1e-7
    np.testing.assert_allclose(force, ref_force, rtol=3e-7)
    np.testing.assert_allclose(torque, ref_torque, rtol=3e-7, atol=1e-12 * np.linalg.norm(ref_force))


def test_material_side_table_sets_group_accommodation(tmp_path):
    path = tmp_path / "two.obj"
    a = trimesh.creation.box((0.1, 0.1, 0.1))
    b = trimesh.creation.box((0.1, 0.1, 0.1))
    b.apply_translation((0.0, 0.5, 0.0))
    lines = [f"v {x} {y} {z}" for x, y, z in np.vstack([a.vertices, b.vertices])]
    lines += ["o bus"] + [f"f {i + 1} {j + 1} {k + 1}" for i, j, k in a.faces]
    lines += ["o panel"] + [f"f {i + 9} {j + 9} {k + 9}" for i, j, k in b.faces]
    path.write_text("\n".join(lines) + "\n")
    mesh = aero.load_mesh(path, materials={"panel": {"accommodation": 0.5, "wall_temperature_k": 350.0}})
    assert mesh.group_names == ("bus", "panel")
    flow = (-1.0, 0.0, 0.0)
    both, _ = aero.mesh_force_torque(mesh, flow, 7700.0, 1e-11, 900.0, accommodation=0.9)
    plain = aero.load_mesh(path)
    bus_only = aero.mesh_force_torque(plain, flow, 7700.0, 1e-11, 900.0, accommodation=0.9)[0] / 2
    panel_only = aero.mesh_force_torque(plain, flow, 7700.0, 1e-11, 900.0, accommodation=0.5,
                                        wall_temperature=350.0)[0] / 2
    np.testing.assert_allclose(both, bus_only + panel_only, rtol=1e-12)
    assert not np.allclose(bus_only, panel_only)


def _write(tmp_path, name, vertices, faces):
    path = tmp_path / name
    trimesh.Trimesh(vertices, faces, process=False).export(path)
    return path


def _bad_meshes(tmp_path):
    cube = trimesh.creation.box((0.2, 0.2, 0.2))
    v, f = np.asarray(cube.vertices), np.asarray(cube.faces)
    one_flipped = f.copy()
    one_flipped[4] = one_flipped[4][::-1]
    fin = np.vstack([f, [[0, 1, len(v)]]])  # a third facet on edge (0, 1)
    zero = np.vstack([f, [[0, 1, 1]]])
    return {
        "flipped normals": (_write(tmp_path, "flipped.stl", v, f[:, ::-1]), "inward normals", "facet 0"),
        "inconsistent winding": (_write(tmp_path, "wound.stl", v, one_flipped), "inconsistent normals", "facet"),
        "non-manifold": (_write(tmp_path, "fin.obj", np.vstack([v, [[0.0, 0.5, 0.5]]]), fin), "non-manifold",
                         "facet"),
        "open": (_write(tmp_path, "open.stl", v, f[:-1]), "open boundary", "facet"),
        "zero-area facet": (_write(tmp_path, "zero.obj", v, zero), "zero area", "facet 12"),
        "wrong units": (_write(tmp_path, "huge.stl", v * 1500.0, f), "spans 519.6 m", "unit="),
    }


def test_bad_meshes_each_give_one_clear_message(tmp_path):
    for label, (path, phrase, where) in _bad_meshes(tmp_path).items():
        with pytest.raises(MeshError) as info:
            aero.load_mesh(path)
        message = str(info.value)
        assert str(path) in message and phrase in message and where in message, (label, message)
    with pytest.raises(FileNotFoundError, match="nothere.stl does not exist"):
        aero.load_mesh(tmp_path / "nothere.stl")
    with pytest.raises(MeshError, match="unit = 'furlong'"):
        aero.load_mesh(tmp_path / "huge.stl", unit="furlong")
    # the right unit fixes the 300 m spacecraft
    assert aero.load_mesh(tmp_path / "huge.stl", unit="mm").extent == pytest.approx(0.3 * math.sqrt(3) * 1.0, rel=1e-12)
