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
from shiftmass.models.aero.validation import require_nonnegative, require_positive

__all__ = ["sentman_sphere_cd", "sphere_cd"]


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
    require_positive("speed_ratio", speed_ratio, "(dimensionless)")
    require_nonnegative("vr_over_vinf", vr_over_vinf, "(dimensionless)")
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
