"""Figures of a mesh aerodynamic database: coefficient maps over the flow angles, static stability
derivatives about the CoM, and the trim CoM offset a shifting mass must supply.

Conditions (stated on the figure): pure atomic oxygen at speed ratio ``s`` (default 7.9: 7.7 km/s, 950 K)
with ``v_r/v_inf`` from Eq. (28) for the given accommodation, wall temperature 300 K unless the material
tags say otherwise. Coefficients ``C_F = F/(q A_ref)``, ``C_M = T_CoM/(q A_ref L_ref)`` with the database's
``A_ref`` (a quarter of the wetted area: the mean projected area of a convex body) and ``L_ref`` (mesh
bounding diagonal). Angles (kernels/mesh_database.py): ``i_F = (cos a cos b, sin b, sin a cos b)``.

Stability: a body rotation +theta about **j** raises a, about **k** lowers b; so pitch is statically stable
when ``C_m_a = dC_My/da < 0`` and yaw when ``C_n_b = dC_Mz/db > 0`` (per rad, central differences of the
interpolated database at a = b = 0). Trim offset: the CoM displacement c (perpendicular to F) that zeroes
the torque at attitude (a, b), ``c = F x T_CoM / |F|^2`` (from ``T_CoM - c x F = 0``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from shiftmass.analyses.common import write_figure
from shiftmass.models.aero.mesh_database import MeshDatabase, direction

MOLAR_GAS_CONSTANT = 8.314462618
O_MOLAR_MASS = 15.9994e-3


def oxygen_vr(speed: float, accommodation: float, wall_temperature: float) -> float:
    """Koppenwallner re-emission ratio (Eq. 28) of atomic oxygen."""
    from shiftmass.kernels.sentman import KOPPENWALLNER, reemission_speed_ratio

    return float(reemission_speed_ratio(speed, MOLAR_GAS_CONSTANT / O_MOLAR_MASS, wall_temperature, accommodation,
                                        KOPPENWALLNER))


def compute(db: MeshDatabase, com=(0.0, 0.0, 0.0), speed_ratio: float = 7.9, accommodation: float = 0.9,
            speed: float = 7700.0, wall_temperature: float = 300.0, trim_range_deg: float = 20.0) -> xr.Dataset:
    """Coefficient maps (a, b over the whole sphere), stability derivatives and trim offsets about ``com``."""
    com = np.asarray(com, dtype=float)
    area = float(db.settings["reference_area_m2"])
    length = float(db.settings["reference_length_m"])
    vr = []
    for material in db.part_materials:
        acc = accommodation if material.accommodation is None else material.accommodation
        wall = wall_temperature if material.wall_temperature is None else material.wall_temperature
        vr.append([oxygen_vr(speed, acc, wall)])
    weights = db.term_weights([speed_ratio], [1.0], vr)
    from shiftmass.kernels.mesh_database import database_loads

    def loads(a, b):
        i_f = direction(a, b)
        out = np.array(database_loads(i_f[0], i_f[1], i_f[2], db.coefficients, db.step, weights))
        force = out[:3]
        torque = out[3:] - np.cross(com, force)
        return force, torque

    alpha = np.radians(np.arange(-180.0, 180.1, 2.5))
    beta = np.radians(np.arange(-90.0, 90.1, 2.5))
    cf = np.empty((alpha.size, beta.size, 3))
    cm = np.empty((alpha.size, beta.size, 3))
    cd = np.empty((alpha.size, beta.size))
    for i, a in enumerate(alpha):
        for j, b in enumerate(beta):
            force, torque = loads(a, b)
            cf[i, j] = force / area
            cm[i, j] = torque / (area * length)
            cd[i, j] = -force @ direction(a, b) / area
    h = math.radians(0.5)
    c_m_alpha = (loads(h, 0.0)[1][1] - loads(-h, 0.0)[1][1]) / (2 * h) / (area * length)
    c_n_beta = (loads(0.0, h)[1][2] - loads(0.0, -h)[1][2]) / (2 * h) / (area * length)
    trim_angles = np.radians(np.arange(-trim_range_deg, trim_range_deg + 0.01, 1.0))
    trim = np.empty((trim_angles.size, trim_angles.size, 3))
    for i, a in enumerate(trim_angles):
        for j, b in enumerate(trim_angles):
            force, torque = loads(a, b)
            trim[i, j] = np.cross(force, torque) / (force @ force)
    axis = ("axis", ["x", "y", "z"])
    return xr.Dataset(
        {"force_coefficient": (("alpha", "beta", "axis"), cf, {"long_name": "C_F = F/(q A_ref), body axes"}),
         "moment_coefficient": (("alpha", "beta", "axis"), cm,
                                {"long_name": "C_M = T_CoM/(q A_ref L_ref), body axes"}),
         "drag_coefficient": (("alpha", "beta"), cd, {"long_name": "C_D = -F.i_F/(q A_ref)"}),
         "trim_com_offset": (("trim_alpha", "trim_beta", "axis"), trim,
                             {"units": "m", "long_name": "CoM shift (perpendicular to F) that trims the attitude"}),
         "c_m_alpha": ((), c_m_alpha, {"units": "rad-1", "long_name": "dC_My/da at a = b = 0 (stable < 0)"}),
         "c_n_beta": ((), c_n_beta, {"units": "rad-1", "long_name": "dC_Mz/db at a = b = 0 (stable > 0)"})},
        coords={"alpha": ("alpha", np.degrees(alpha), {"units": "deg"}),
                "beta": ("beta", np.degrees(beta), {"units": "deg"}),
                "trim_alpha": ("trim_alpha", np.degrees(trim_angles), {"units": "deg"}),
                "trim_beta": ("trim_beta", np.degrees(trim_angles), {"units": "deg"}), "axis": axis[1]},
        attrs={"title": "mesh aerodynamic database: coefficients, stability, trim", "com_m": com.tolist(),
               "speed_ratio": speed_ratio, "accommodation": accommodation, "speed_m_s": speed,
               "wall_temperature_k": wall_temperature, "gas": "atomic oxygen",
               "reference_area_m2": area, "reference_length_m": length,
               "mesh_sha256": str(db.settings.get("mesh_sha256", "")),
               "mesh_source": str(db.settings.get("mesh_source", ""))})


def _plot(data: xr.Dataset, path: Path) -> None:
    figure = Figure(figsize=(13.0, 8.0), layout="constrained")
    grid = figure.subplots(2, 3)
    a, b = data.alpha.values, data.beta.values
    panels = [(data.drag_coefficient.values, "C_D"), (data.moment_coefficient.values[..., 1], "C_My (pitch)"),
              (data.moment_coefficient.values[..., 2], "C_Mz (yaw)"),
              (data.force_coefficient.values[..., 2], "C_Fz")]
    for axes, (values, label) in zip(grid.ravel()[:4], panels):
        mesh = axes.pcolormesh(a, b, values.T, shading="auto", cmap="viridis" if label == "C_D" else "RdBu_r")
        figure.colorbar(mesh, ax=axes, label=label)
        axes.set(xlabel="a (deg)", ylabel="b (deg)", title=label)
    ta, tb = data.trim_alpha.values, data.trim_beta.values
    offset = np.linalg.norm(data.trim_com_offset.values, axis=-1) * 1e3
    axes = grid.ravel()[4]
    mesh = axes.pcolormesh(ta, tb, offset.T, shading="auto", cmap="magma")
    figure.colorbar(mesh, ax=axes, label="|trim CoM offset| (mm)")
    axes.set(xlabel="a (deg)", ylabel="b (deg)", title="CoM shift that trims attitude (a, b)")
    axes = grid.ravel()[5]
    axes.axis("off")
    attrs = data.attrs
    axes.text(0.0, 1.0, "\n".join([
        f"mesh {Path(attrs['mesh_source']).name}, sha256 {attrs['mesh_sha256'][:12]}",
        f"{attrs['gas']}, s = {attrs['speed_ratio']:g}, sigma = {attrs['accommodation']:g}, "
        f"T_w = {attrs['wall_temperature_k']:g} K",
        f"A_ref = {attrs['reference_area_m2']:.4g} m^2, L_ref = {attrs['reference_length_m']:.4g} m",
        f"CoM {np.round(attrs['com_m'], 4).tolist()} m (mesh axes)",
        f"C_m_a = {float(data.c_m_alpha):.4g} /rad ({'stable' if data.c_m_alpha < 0 else 'unstable'} in pitch)",
        f"C_n_b = {float(data.c_n_beta):.4g} /rad ({'stable' if data.c_n_beta > 0 else 'unstable'} in yaw)",
        "i_F = (cos a cos b, sin b, sin a cos b), body axes",
        "interpolated from the database (periodic bicubic)"]), va="top", family="monospace", fontsize=9)
    figure.savefig(path, dpi=120)


def run(db_path: Path, out_dir: Path, com=(0.0, 0.0, 0.0), **conditions) -> list[Path]:
    """Write ``<db>_figures.png`` and its data ``.nc`` into ``out_dir``."""
    db = MeshDatabase.load(db_path)
    return write_figure(out_dir, f"{Path(db_path).stem}_figures", compute(db, com, **conditions), _plot)
