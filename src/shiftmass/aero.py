"""Public aerodynamics API (paper section "Gas-Surface Interaction Model", Eqs. 23-28).

- ``sentman_sphere_cd(speed_ratio, vr_over_vinf)``: closed-form Sentman sphere drag coefficient.
- ``sphere_cd(speed, temperature, number_densities, accommodation, wall_temperature=300.0)``: sphere drag
  coefficient in a neutral gas mixture (NRLMSISE-00 composition).

Both use ``A_ref = pi R^2``, take SI inputs and broadcast like NumPy ufuncs. Models for the simulation
(bodies, truth and estimated aerodynamics) are in ``shiftmass.models.aero``; see docs/aerodynamics.md.
"""

from __future__ import annotations

import numpy as np

from shiftmass.kernels import sentman
from shiftmass.models.aero import gas
from shiftmass.models import validation as check

__all__ = ["load_mesh", "mesh_force_torque", "sentman_sphere_cd", "sphere_cd"]


def sentman_sphere_cd(speed_ratio, vr_over_vinf):
    """Sentman sphere drag coefficient, closed form (``A_ref = pi R^2``), broadcasting.

    ``C_D = e^{-s^2}(1 + 2 s^2)/(sqrt(pi) s^3) + (4 s^4 + 4 s^2 - 1) erf(s)/(2 s^4) + (2 sqrt(pi)/3) v_r/v_inf``

    Parameters
    ----------
    speed_ratio : molecular speed ratio ``s = v_inf / sqrt(2 k T / m)`` (> 0).
    vr_over_vinf : most probable speed of the re-emitted molecules over the bulk speed (>= 0), e.g.
        Eq. (28).

    Returns a float64 array (or scalar) of the broadcast shape. Raises ValueError for s <= 0 or
    vr_over_vinf < 0.
    """
    check.positive_array("speed_ratio", speed_ratio)
    check.non_negative_array("vr_over_vinf", vr_over_vinf)
    return sentman.sphere_drag_coefficient_ufunc(np.asarray(speed_ratio, dtype=float),
                                                 np.asarray(vr_over_vinf, dtype=float))


def sphere_cd(speed, temperature, number_densities, accommodation, wall_temperature=300.0, *,
              law: str = "koppenwallner", mixture: str = "mass_weighted"):
    """Sentman sphere drag coefficient of a neutral gas mixture (``A_ref = pi R^2``), broadcasting.

    Parameters
    ----------
    speed : relative bulk speed v_inf (m/s, > 0), shape (...).
    temperature : neutral gas temperature T_inf (K, > 0), shape (...).
    number_densities : species number densities (m^-3, >= 0), shape (..., 9), in the order of
        ``shiftmass.environment.atmosphere`` (N2, O2, O, He, H, Ar, N, anomalous O, NO); NaN = species
        not modelled (counts as absent).
    accommodation : energy accommodation coefficient sigma_a in [0, 1].
    wall_temperature : surface temperature T_w (K, > 0); the paper uses 300 K.
    law : re-emission law, "koppenwallner" (Eq. 28, default) or "reflected_temperature".
    mixture : "mass_weighted" (default: sum of species C_D weighted by mass fraction) or
        "mean_molar_mass" (one pseudo-species of the mean molar mass).

    Returns C_D of shape (...). Raises ValueError naming the bad argument.
    """
    interaction = gas.SurfaceInteraction(accommodation=accommodation, wall_temperature=wall_temperature,
                                         law=law, mixture=mixture)
    return gas.sphere_drag_coefficient(gas.flow_terms(speed, temperature, number_densities, interaction))


def load_mesh(path, unit: str = "m", materials=None, watertight: bool = True, resolution: int | None = None):
    """Read and check a spacecraft mesh (STL binary/ASCII or OBJ, via trimesh) in ``unit`` (m, mm, cm, km,
    in, ft), converted to metres; returns a ``shiftmass.models.aero.mesh.MeshBody``.

    ``materials``: side table ``{group: {"accommodation": a, "wall_temperature_k": T}}`` (groups: OBJ
    ``o``/``g`` names, else ``body0``, ``body1``, ... the connected bodies; ``"*"`` = all others).
    ``watertight=False`` admits open sheets. ``resolution``: shadow rasterisation pixels across the mesh
    (default ``mesh.DEFAULT_RESOLUTION``). Raises FileNotFoundError or ``MeshError`` (a ValueError) whose
    message names the file and the first bad facet.
    """
    from shiftmass.models.aero import mesh

    return mesh.load_mesh(path, unit, materials, watertight,
                          mesh.DEFAULT_RESOLUTION if resolution is None else int(resolution))


def mesh_force_torque(mesh, flow_direction_body, speed_m_s, density_kg_m3, temperature_k, accommodation=0.9,
                      point=(0.0, 0.0, 0.0), *, number_densities=None, wall_temperature=300.0,
                      law: str = "koppenwallner", shadowing: bool | None = None):
    """Sentman force (N) and torque about ``point`` (N m) on a mesh, body axes, with self-shadowing.

    Parameters
    ----------
    mesh : a ``MeshBody`` from :func:`load_mesh`.
    flow_direction_body : the direction the gas moves along, relative to the body, in body axes (the
        opposite of the spacecraft's velocity relative to the air); normalised here.
    speed_m_s, density_kg_m3, temperature_k : relative bulk speed (m/s), mass density (kg/m^3, sets the
        dynamic pressure) and gas temperature (K).
    accommodation : energy accommodation of facet groups without their own tag; ``wall_temperature`` (K)
        likewise.
    point : point (m, body axes) the torque is taken about.
    number_densities : optional species number densities (m^-3, 9 values in the order of
        ``shiftmass.environment.atmosphere``) giving the mixture's mass fractions; default pure atomic oxygen.
    law : re-emission law ("koppenwallner" or "reflected_temperature").
    shadowing : None (default) tests occlusion unless the mesh is convex; True/False force it.

    Returns ``(force, torque)``, two arrays of shape (3,).
    """

    interaction = gas.SurfaceInteraction(accommodation=accommodation, wall_temperature=wall_temperature, law=law)
    check.positive_array("speed_m_s", speed_m_s, "m/s")
    check.non_negative_array("density_kg_m3", density_kg_m3, "kg/m^3")
    check.positive_array("temperature_k", temperature_k, "K")
    direction = check.vector3("flow_direction_body", flow_direction_body)
    norm = float(np.linalg.norm(direction))
    check.positive_array("|flow_direction_body|", norm)
    point = check.vector3("point", point, "m")
    if number_densities is None:
        densities = np.zeros(len(gas.SPECIES))
        densities[list(gas.SPECIES).index("O")] = 1.0
    else:
        densities = np.asarray(number_densities, dtype=float)
    terms = gas.flow_terms(float(speed_m_s), float(temperature_k), densities, interaction)
    weights = np.atleast_1d(terms.weights).astype(float)
    keep = weights > 0.0
    gas_constants = gas.MOLAR_GAS_CONSTANT / gas.MOLAR_MASSES[keep]  # mass-weighted mixture terms
    vr = mesh.vr_table(float(speed_m_s), gas_constants, float(accommodation), float(wall_temperature),
                       interaction.law.code)
    q = 0.5 * float(density_kg_m3) * float(speed_m_s) ** 2
    return mesh.force_torque_groups(-direction / norm, q, np.atleast_1d(terms.speed_ratios)[keep], vr,
                                    weights[keep], point, shadowing)
