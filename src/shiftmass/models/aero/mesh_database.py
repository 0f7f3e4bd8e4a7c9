"""Aerodynamic database of a mesh: shadowed Sentman loads tabulated over the flow angles and speed ratio.

What is stored. For every flow direction of a grid in the angles (a, b) of ``kernels/mesh_database.py``
(``step_deg`` in both, b from -90 to 90 deg) and every speed ratio s of a geometric grid, the force and the
torque about the mesh origin **per unit dynamic pressure** (m^2 and m^3) of a single-species gas, split
exactly into

    load = I(a, b, s) + sum_p (v_r / v_inf)_p  R_p(a, b, s)

because every Sentman panel load is affine in the re-emission ratio ``v_r / v_inf`` (Eqs. 23-24: C_d and
C_l/l are ``A + vr B``). ``p`` runs over the distinct materials of the mesh (groups with the same tags share
one part). So accommodation, wall temperature, bulk speed and species enter *exactly* through
``(v_r/v_inf)_p`` (Eq. 28) -- no accommodation axis is needed -- and a mixture is the mass-fraction-weighted
sum over species ``k`` with their own ``s_k`` and ``(v_r/v_inf)_{p,k}``. Force and torque coefficients
``C_F = F / (q A_ref)``, ``C_M = T / (q A_ref L_ref)`` follow with the stored ``A_ref``, ``L_ref``.

Interpolation. Angles: periodic bicubic B-splines on the torus (C^2, kernel ``kernels/mesh_database.py``),
the b > 90 deg half filled from ``(a + 180, 180 - b)``; speed ratio: a cubic B-spline in ln s
(not-a-knot, scipy). In the loop the speed-ratio basis is contracted with the mixture weights per
environment sample (attitude-independent), so the compiled evaluation is a 4 x 4 stencil in the angles.
Error vs direct evaluation: cubic in the grid step where the loads are smooth, larger where a shadow
edge crosses a facet (the loads are only C^0 there) -- measured and tested for the example mesh.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels import mesh_database as kernel
from shiftmass.kernels import mesh_shadow
from shiftmass.models.aero.mesh import MeshBody

DEFAULT_SPEED_RATIOS = tuple(float(s) for s in np.geomspace(1.5, 20.0, 10))
"""Default speed-ratio grid: H at 1,000 K and 7.5 km/s is s ~ 1.8, N2 at 600 K is ~ 13."""
FORMAT_VERSION = 1


def direction(alpha, beta):
    """Unit upstream direction i_F (..., 3) for flow angles ``alpha``, ``beta`` (rad)."""
    alpha, beta = np.broadcast_arrays(np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float))
    return np.stack([np.cos(alpha) * np.cos(beta), np.sin(beta), np.sin(alpha) * np.cos(beta)], axis=-1)


def material_parts(mesh: MeshBody):
    """Distinct materials of the mesh and, per group, the index of its part."""
    parts, index = [], []
    for material in mesh.materials:
        if material not in parts:
            parts.append(material)
        index.append(parts.index(material))
    return parts, np.array(index, dtype=np.int64)


def _periodic_prefilter(values, axis):
    """Uniform periodic cubic B-spline coefficients of samples along ``axis`` (solves (c[i-1] + 4 c[i] +
    c[i+1]) / 6 = f[i] with an FFT)."""
    n = values.shape[axis]
    symbol = (4.0 + 2.0 * np.cos(2.0 * np.pi * np.fft.fftfreq(n))) / 6.0
    shape = [1] * values.ndim
    shape[axis] = n
    return np.real(np.fft.ifft(np.fft.fft(values, axis=axis) / symbol.reshape(shape), axis=axis))


@dataclass(frozen=True)
class MeshDatabase:
    """Tabulated loads (see module docstring). ``values`` (n_s, n_a, n_b, 1 + P, 6): speed ratio, angle a
    (``-180 + i step`` deg), angle b (``-90 + j step`` deg), part (0 incident, 1 + p re-emitted by material
    p per unit v_r/v_inf), channel (F/q m^2, T/q about the mesh origin m^3)."""

    values: np.ndarray
    step_deg: float
    speed_ratios: np.ndarray
    part_materials: tuple
    group_part: np.ndarray
    settings: dict

    def __post_init__(self):
        n_s, n_a, n_b = self.values.shape[:3]
        if n_a * self.step_deg != 360.0 or (n_b - 1) * self.step_deg != 180.0 or n_a % 2:
            raise ValueError(f"database grid {n_a} x {n_b} does not match step_deg = {self.step_deg!r}")
        from scipy.interpolate import make_interp_spline

        # torus in b: nodes -180 + j step; b in (90, 180) and [-180, -90) come from (a + 180, 180 - b)
        half = n_a // 2
        full = np.empty((n_s, n_a, n_a) + self.values.shape[3:])
        b_index = np.arange(n_a) * self.step_deg - 180.0
        for j, b in enumerate(b_index):
            if -90.0 <= b <= 90.0:
                full[:, :, j] = self.values[:, :, int(round((b + 90.0) / self.step_deg))]
            else:
                mirror = 180.0 - b if b > 90.0 else -180.0 - b
                full[:, :, j] = np.roll(self.values[:, :, int(round((mirror + 90.0) / self.step_deg))], -half, axis=1)
        spline = make_interp_spline(np.log(self.speed_ratios), full, k=3, axis=0)
        coeffs = _periodic_prefilter(_periodic_prefilter(spline.c, 1), 2)
        # kernel layout: (a, b, m = (s term, part), channel)
        n_terms = coeffs.shape[0] * coeffs.shape[3]
        layout = np.ascontiguousarray(np.moveaxis(coeffs, 0, 2).reshape(n_a, n_a, n_terms, 6))
        object.__setattr__(self, "coefficients", layout)
        object.__setattr__(self, "knots", spline.t)
        object.__setattr__(self, "n_parts", self.values.shape[3])

    @property
    def step(self) -> float:
        return math.radians(self.step_deg)

    def speed_basis(self, speed_ratios) -> np.ndarray:
        """Cubic B-spline basis in ln s at ``speed_ratios`` (n,): (n, n_s). Values outside the grid raise."""
        from scipy.interpolate import BSpline

        s = np.atleast_1d(np.asarray(speed_ratios, dtype=float))
        lo, hi = float(self.speed_ratios[0]), float(self.speed_ratios[-1])
        if not np.all((s >= lo * (1 - 1e-12)) & (s <= hi * (1 + 1e-12))):
            raise ValueError(f"speed ratio {s[(s < lo) | (s > hi)][0]:.4g} outside the database range [{lo:.4g}, "
                             f"{hi:.4g}]; rebuild it with wider --speed-ratios")
        x = np.clip(np.log(s), self.knots[3], self.knots[-4])
        return BSpline.design_matrix(x, self.knots, 3).toarray()

    def term_weights(self, speed_ratios, mass_fractions, vr_by_part) -> np.ndarray:
        """Kernel weights (n_s * (1 + P),) of one gas state: species speed ratios (K,), mass fractions (K,)
        and re-emission ratios (P, K) of every material part."""
        basis = self.speed_basis(speed_ratios)  # (K, n_s)
        w = np.asarray(mass_fractions, dtype=float)
        vr = np.atleast_2d(np.asarray(vr_by_part, dtype=float))
        parts = np.vstack([np.ones((1, w.size)), vr])  # (1 + P, K)
        return np.einsum("k,ks,pk->sp", w, basis, parts).reshape(-1)

    def loads(self, flow_dir, dynamic_pressure, speed_ratios, mass_fractions, vr_by_part, about=(0.0, 0.0, 0.0)):
        """Interpolated force (N) and torque about ``about`` (N m), body axes, for unit upstream ``flow_dir``."""
        flow = np.asarray(flow_dir, dtype=float)
        flow = flow / np.linalg.norm(flow)
        out = np.array(kernel.database_loads(flow[0], flow[1], flow[2], self.coefficients, self.step,
                                             self.term_weights(speed_ratios, mass_fractions, vr_by_part)))
        force = dynamic_pressure * out[:3]
        torque = dynamic_pressure * out[3:] - np.cross(np.asarray(about, dtype=float), force)
        return force, torque

    def to_dataset(self):
        """The database as an xarray Dataset (netCDF-ready)."""
        import xarray as xr

        n_s, n_a, n_b, n_p = self.values.shape[:4]
        part_names = ["incident"] + [f"reemitted_{p}" for p in range(n_p - 1)]
        data = xr.Dataset(
            {"loads": (("speed_ratio", "alpha", "beta", "part", "channel"), self.values,
                       {"long_name": "force (m2) and torque about the mesh origin (m3) per unit dynamic pressure, "
                                     "body axes; part 'reemitted_p' per unit v_r/v_inf of material p",
                        "units": "m2 (force), m3 (torque)"}),
             "group_part": (("group",), self.group_part, {"long_name": "material part of each mesh group"}),
             "part_accommodation": (("material",), np.array([np.nan if m.accommodation is None else m.accommodation
                                                             for m in self.part_materials])),
             "part_wall_temperature": (("material",), np.array([np.nan if m.wall_temperature is None
                                                                else m.wall_temperature for m in self.part_materials]),
                                       {"units": "K"})},
            coords={"speed_ratio": self.speed_ratios,
                    "alpha": ("alpha", np.arange(n_a) * self.step_deg - 180.0, {"units": "deg"}),
                    "beta": ("beta", np.arange(n_b) * self.step_deg - 90.0, {"units": "deg"}),
                    "part": part_names, "channel": ["fx", "fy", "fz", "tx", "ty", "tz"]},
            attrs={"format_version": FORMAT_VERSION, "step_deg": self.step_deg,
                   "angle_convention": "i_F = (cos a cos b, sin b, sin a cos b), i_F = v_rel/|v_rel| in body axes",
                   **{k: v for k, v in self.settings.items()}})
        return data

    def save(self, path) -> None:
        self.to_dataset().to_netcdf(path, engine="h5netcdf")

    @classmethod
    def load(cls, path) -> MeshDatabase:
        import xarray as xr

        from shiftmass.models.aero.mesh import Material

        with xr.open_dataset(path, engine="h5netcdf") as data:
            if data.attrs.get("format_version") != FORMAT_VERSION or "loads" not in data:
                raise ValueError(f"{path}: not a shiftmass mesh aerodynamic database (format {FORMAT_VERSION})")
            acc = data["part_accommodation"].values
            wall = data["part_wall_temperature"].values
            materials = tuple(Material(None if np.isnan(a) else float(a), None if np.isnan(t) else float(t))
                              for a, t in zip(acc, wall))
            settings = {k: v for k, v in data.attrs.items() if k not in ("format_version", "step_deg",
                                                                        "angle_convention")}
            return cls(values=np.array(data["loads"].values), step_deg=float(data.attrs["step_deg"]),
                       speed_ratios=np.array(data["speed_ratio"].values), part_materials=materials,
                       group_part=np.array(data["group_part"].values), settings=settings)


def build(mesh: MeshBody, step_deg: float = 5.0, speed_ratios=DEFAULT_SPEED_RATIOS, chunk: int = 96,
          progress=None) -> MeshDatabase:
    """Tabulate the shadowed loads of ``mesh`` (module docstring) on a ``step_deg`` grid (must divide 180)."""
    step_deg = float(step_deg)
    if not (0.5 <= step_deg <= 30.0 and abs(180.0 / step_deg - round(180.0 / step_deg)) < 1e-9):
        raise ValueError(f"step_deg = {step_deg!r} must divide 180 and lie in [0.5, 30] deg")
    speeds = np.sort(np.asarray(speed_ratios, dtype=float))
    if speeds.size < 4 or not np.all(speeds > 0.0) or np.any(np.diff(speeds) <= 0.0):
        raise ValueError(f"speed_ratios = {speeds.tolist()} needs at least 4 distinct values > 0")
    n_a, n_b = int(round(360.0 / step_deg)), int(round(180.0 / step_deg)) + 1
    alpha = np.radians(np.arange(n_a) * step_deg - 180.0)
    beta = np.radians(np.arange(n_b) * step_deg - 90.0)
    flows = direction(alpha[:, None], beta[None, :]).reshape(-1, 3)
    parts, group_part = material_parts(mesh)
    n_p = len(parts)
    # conditions: (speed ratio, part) with vr = 0 (incident) or vr = 1 on one part's groups
    n_c = speeds.size * (1 + n_p)
    cond_s = np.repeat(speeds, 1 + n_p)[:, None]
    cond_vr = np.zeros((n_c, len(mesh.materials), 1))
    for i in range(speeds.size):
        for p in range(n_p):
            cond_vr[i * (1 + n_p) + 1 + p, group_part == p, 0] = 1.0
    cond_w = np.ones((n_c, 1))
    out = np.empty((flows.shape[0], n_c, 6))
    n_f = mesh.faces.shape[0]
    geometry = mesh.kernel_geometry
    for lo in range(0, flows.shape[0], chunk):
        block = np.ascontiguousarray(flows[lo:lo + chunk])
        lit_areas = np.empty((block.shape[0], n_f))
        lit_centroid = np.empty((block.shape[0], n_f, 3))
        if mesh.convex:
            lit_areas[:] = mesh.areas
            lit_centroid[:] = mesh.centroids
        else:
            mesh_shadow.sweep_lit(block, geometry, lit_areas, lit_centroid)
        mesh_shadow.sweep_loads(block, geometry, lit_areas, lit_centroid, np.zeros(3), cond_s, cond_vr, cond_w,
                                out[lo:lo + chunk])
        if progress is not None:
            progress(min(lo + chunk, flows.shape[0]), flows.shape[0])
    out = out.reshape(n_a, n_b, speeds.size, 1 + n_p, 6)
    out[:, :, :, 1:, :] -= out[:, :, :, :1, :]  # re-emitted part per unit vr (loads are affine in vr)
    values = np.ascontiguousarray(np.moveaxis(out, 2, 0))
    settings = {"mesh_sha256": mesh.hash, "mesh_source": mesh.source, "mesh_facets": int(n_f),
                "shadow_resolution": int(mesh.resolution), "mesh_convex": int(mesh.convex),
                "mesh_closed": int(mesh.closed), "reference_area_m2": float(mesh.areas.sum() / 4.0),
                "reference_length_m": float(mesh.extent), "group_names": ",".join(mesh.group_names),
                "torque_reference_point": "mesh origin (0, 0, 0)"}
    return MeshDatabase(values=values, step_deg=step_deg, speed_ratios=speeds, part_materials=tuple(parts),
                        group_part=group_part, settings=settings)
