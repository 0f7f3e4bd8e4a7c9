"""Write the example spacecraft mesh ``six_u.stl`` (6U-like bus with two swept, canted panels; geometry in
``shiftmass.models.aero.mesh_examples``) and print its host mass properties from components and the CoM
height that puts the CoM on the end-on drag line (so the masses trim about zero flow angles).

Run from the repository: ``.venv/bin/python examples/mesh_6u/make_mesh.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from shiftmass.models.aero import mesh_database
from shiftmass.models.aero.mesh import MeshBody
from shiftmass.models.aero.mesh_examples import BUS_SIZE, six_u_with_panels_arrays
from shiftmass.models.mass_components import Component, combine

HERE = Path(__file__).resolve().parent

vertices, faces = six_u_with_panels_arrays()
path = HERE / "six_u.stl"
trimesh.Trimesh(vertices, faces, process=False).export(path)
mesh = MeshBody.from_arrays(vertices, faces)
print(f"wrote {path}: {faces.shape[0]} facets, sha256 {mesh.hash[:12]}")

# host budget: bus 7.0 kg (uniform box), panels 0.35 kg each (uniform plates), from the mesh bodies
panels = [MeshBody.from_arrays(vertices, faces[mesh.face_index[mesh.bodies == body]]) for body in (1, 2)]
props = combine([Component("box", name="bus", size=BUS_SIZE, mass=7.0)]
                + [Component("mesh", name=f"panel{k}", mesh=panel, mass=0.35) for k, panel in enumerate(panels)])
print(f"host mass {props.mass:.6g} kg, CoM {np.round(props.com, 6).tolist()} m, inertia about CoM:")
print(np.array2string(props.inertia, precision=6, separator=", "))

# end-on drag line (atomic oxygen, s = 7.9, sigma = 0.9): the CoM height that trims a = b = 0
db = mesh_database.build(mesh, step_deg=5.0)
force, torque = db.loads((1.0, 0.0, 0.0), 1.0, [7.9], [1.0], np.full((db.n_parts - 1, 1), 0.234))
line = np.cross(force, torque) / (force @ force)
print(f"end-on drag line passes through {np.round(line, 5).tolist()} m (mesh axes)")
