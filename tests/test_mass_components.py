"""Host mass properties from components: closed forms of the primitives against trimesh's volume integrals
of meshed solids, parallel-axis composition against trimesh on the assembled mesh."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from shiftmass.models.aero.mesh import MeshBody
from shiftmass.models.mass_components import Component, combine, euler_321_matrix


def _transform(rotation, position):
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = position
    return matrix


def _mesh_properties(shape, density):
    shape = shape.copy()
    shape.density = density
    return shape.mass, shape.center_mass, shape.moment_inertia


@pytest.mark.parametrize("orientation", [(0.0, 0.0, 0.0), (30.0, -20.0, 50.0)])
def test_box_closed_form_matches_trimesh(orientation):
    size, density, position = (0.34, 0.226, 0.1), 700.0, (0.01, -0.02, 0.03)
    rotation = euler_321_matrix(*orientation)
    shape = trimesh.creation.box(size, transform=_transform(rotation, position))
    mass, com, inertia = _mesh_properties(shape, density)
    props = combine([Component("box", size=size, density=density, position=position, orientation_deg=orientation)])
    assert props.mass == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(props.com, com, atol=1e-14)
    np.testing.assert_allclose(props.inertia, inertia, rtol=1e-10, atol=1e-14)


def test_cylinder_and_sphere_closed_forms_match_meshed_solids_as_they_are_refined():
    r, h, density = 0.05, 0.3, 2700.0
    props = combine([Component("cylinder", radius=r, length=h, density=density)])
    errors = []
    for sections in (32, 128, 512):
        mass, _, inertia = _mesh_properties(trimesh.creation.cylinder(r, h, sections=sections), density)
        errors.append(np.abs(inertia - props.inertia).max() / props.inertia.max())
        # the inscribed polygon loses area (1 - sin(2 pi/n) n / (2 pi)) ~ (2 pi/n)^2 / 6
        area_ratio = np.sin(2 * np.pi / sections) * sections / (2 * np.pi)
        assert mass == pytest.approx(props.mass * area_ratio, rel=1e-10)
    assert errors[-1] < 1e-4 and errors[0] / errors[1] == pytest.approx(16.0, rel=0.02)  # second order
    sphere = combine([Component("sphere", radius=0.2, mass=3.0)])
    shape = trimesh.creation.icosphere(subdivisions=6, radius=0.2)
    _, _, inertia = _mesh_properties(shape, 3.0 / shape.volume)
    np.testing.assert_allclose(sphere.inertia, inertia, rtol=2e-4, atol=1e-15)


def test_mesh_component_and_assembly_match_trimesh_on_the_assembled_solid():
    bus = trimesh.creation.box((0.34, 0.226, 0.1))
    panel = trimesh.creation.box((0.004, 0.3, 0.2))
    rotation = euler_321_matrix(25.0, 0.0, 10.0)
    placed = panel.copy()
    placed.apply_transform(_transform(rotation, (-0.25, 0.3, 0.02)))
    density_bus, density_panel = 600.0, 2000.0
    mass_a, com_a, _ = _mesh_properties(bus, density_bus)
    mass_b, com_b, _ = _mesh_properties(placed, density_panel)
    panel_mesh = MeshBody.from_arrays(panel.vertices, panel.faces)
    components = [Component("mesh", mesh=MeshBody.from_arrays(bus.vertices, bus.faces), density=density_bus),
                  Component("mesh", mesh=panel_mesh, mass=mass_b, position=(-0.25, 0.3, 0.02),
                            orientation_deg=(25.0, 0.0, 10.0)),
                  Component("point", mass=0.15, position=(0.02, 0.0, -0.025))]
    props = combine(components)
    # second formulation: trimesh on the assembly (a point mass adds m (|d|^2 E - d d^T) about the CoM)
    total = mass_a + mass_b + 0.15
    com = (mass_a * com_a + mass_b * com_b + 0.15 * np.array([0.02, 0.0, -0.025])) / total
    inertia = np.zeros((3, 3))
    for shape, density in ((bus, density_bus), (placed, density_panel)):
        shape = shape.copy()
        shape.density = density
        inertia += shape.moment_inertia_frame(_transform(np.eye(3), com))
    d = np.array([0.02, 0.0, -0.025]) - com
    inertia += 0.15 * (d @ d * np.eye(3) - np.outer(d, d))
    assert props.mass == pytest.approx(total, rel=1e-12)
    np.testing.assert_allclose(props.com, com, atol=1e-14)
    np.testing.assert_allclose(props.inertia, inertia, rtol=1e-9, atol=1e-14)


def test_bad_components_name_the_component():
    with pytest.raises(ValueError, match="component 'rail' \\(box\\): give exactly one of mass_kg and density"):
        Component("box", name="rail", size=(0.1, 0.1, 0.1))
    with pytest.raises(ValueError, match="radius_m = -1"):
        Component("sphere", radius=-1.0, mass=1.0)
    with pytest.raises(ValueError, match="kind must be one of"):
        Component("cone", mass=1.0)
    with pytest.raises(ValueError, match="host.components is empty"):
        combine([])
