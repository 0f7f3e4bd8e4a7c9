"""Rarefied-gas state seen by the Sentman model: species, thermal speeds, speed ratios, mixture rule.

A mixture is described per species k by the speed ratio ``s_k = v / v_th,k`` with the most probable
thermal speed ``v_th,k = sqrt(2 R T / M_k)``, the re-emission ratio ``(v_r/v_inf)_k`` (specific gas
constant ``R / M_k``) and the mass fraction ``w_k = rho_k / rho``. Any Sentman coefficient of the mixture
is then ``C = sum_k w_k C(s_k, (v_r/v_inf)_k)`` -- the momentum flux of each species is proportional to
its mass density (``MixtureRule.MASS_WEIGHTED``, default). ``MixtureRule.MEAN_MOLAR_MASS`` instead treats
the gas as one species of the number-weighted mean molar mass. SI units throughout.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from shiftmass.models import validation as check
from shiftmass.models.environment.atmosphere import SPECIES

AVOGADRO = 6.02214076e23
"""Avogadro constant (1/mol), exact in the SI since 2019 (CODATA, as scipy.constants.Avogadro)."""
BOLTZMANN = 1.380649e-23
"""Boltzmann constant (J/K), exact in the SI since 2019."""
MOLAR_GAS_CONSTANT = AVOGADRO * BOLTZMANN
"""R = N_A k (J/(mol K)), the value of scipy.constants.R."""

_MOLAR_MASS_G = {"N2": 28.0134, "O2": 31.9988, "O": 15.9994, "He": 4.002602, "H": 1.00794,
                 "Ar": 39.948, "N": 14.0067, "O_anomalous": 15.9994, "NO": 30.0061}
MOLAR_MASSES = np.array([_MOLAR_MASS_G[name] for name in SPECIES]) * 1e-3
"""Molar masses (kg/mol) in ``SPECIES`` order. Anomalous (hot) oxygen is treated as O at the ambient
temperature; its mass fraction is below 1e-3 up to 500 km."""


class ReemissionLaw(enum.Enum):
    """Law giving ``v_r / v_inf`` of the diffusely re-emitted molecules (see ``kernels.sentman``)."""

    KOPPENWALLNER = "koppenwallner"
    REFLECTED_TEMPERATURE = "reflected_temperature"

    @property
    def code(self) -> int:
        """Integer code of the law for ``kernels.sentman.reemission_speed_ratio``."""
        from shiftmass.kernels import sentman  # numba: imported when a load is computed, not by scenario checks

        return sentman.KOPPENWALLNER if self is ReemissionLaw.KOPPENWALLNER else sentman.REFLECTED_TEMPERATURE


class MixtureRule(enum.Enum):
    """How species coefficients combine into the mixture coefficient."""

    MASS_WEIGHTED = "mass_weighted"
    MEAN_MOLAR_MASS = "mean_molar_mass"


def _member(enum_type, name: str, value):
    """``enum_type(value)`` with a ValueError naming the argument, the value and the allowed choices."""
    try:
        return enum_type(value)
    except ValueError:
        choices = [member.value for member in enum_type]
        raise ValueError(f"{name} = {value!r} is not allowed; choose one of {choices}") from None


@dataclass(frozen=True)
class SurfaceInteraction:
    """Gas-surface interaction parameters: energy accommodation sigma_a in [0, 1], wall temperature
    T_w (K, > 0), re-emission law and mixture rule (enum members or their string values)."""

    accommodation: float
    wall_temperature: float = 300.0
    law: ReemissionLaw = ReemissionLaw.KOPPENWALLNER
    mixture: MixtureRule = MixtureRule.MASS_WEIGHTED

    def __post_init__(self):
        check.array_in_range("accommodation", self.accommodation, 0.0, 1.0)
        check.positive_array("wall_temperature", self.wall_temperature, "K")
        object.__setattr__(self, "law", _member(ReemissionLaw, "law", self.law))
        object.__setattr__(self, "mixture", _member(MixtureRule, "mixture", self.mixture))


@dataclass(frozen=True)
class FlowTerms:
    """Per-term Sentman inputs of a mixture, arrays of shape (..., n_terms): speed ratios s, re-emission
    ratios v_r/v_inf and mass fractions (summing to 1 over the last axis)."""

    speed_ratios: np.ndarray
    vr_ratios: np.ndarray
    weights: np.ndarray


def most_probable_speed(temperature, molar_mass):
    """Most probable thermal speed ``sqrt(2 R T / M)`` (m/s) for temperature (K) and molar mass (kg/mol)."""
    return np.sqrt(2.0 * MOLAR_GAS_CONSTANT * np.asarray(temperature, dtype=float) / molar_mass)


def speed_ratio(speed, temperature, molar_mass):
    """Molecular speed ratio ``s = v / v_th`` (dimensionless) for bulk speed v (m/s)."""
    return np.asarray(speed, dtype=float) / most_probable_speed(temperature, molar_mass)


def flow_terms(speed, temperature, number_densities, interaction: SurfaceInteraction) -> FlowTerms:
    """Sentman inputs of the gas mixture (broadcasting over leading axes).

    ``speed``: relative bulk speed (m/s, > 0), shape (...); ``temperature``: neutral temperature (K, > 0),
    shape (...); ``number_densities``: m^-3 (>= 0), shape (..., len(SPECIES)) in the order of
    ``shiftmass.environment.atmosphere`` (``SPECIES``). NaN marks a species the atmosphere model does not
    provide (NO in NRLMSISE-00) and counts as absent.
    """
    check.positive_array("speed", speed, "m/s")
    check.positive_array("temperature", temperature, "K")
    densities = np.asarray(number_densities, dtype=float)
    densities = np.where(np.isnan(densities), 0.0, densities)
    check.non_negative_array("number_densities", densities, "m^-3")
    if densities.shape[-1:] != (len(SPECIES),):
        raise ValueError(f"number_densities has shape {densities.shape}; the last axis must hold the "
                         f"{len(SPECIES)} species {SPECIES}")
    speed = np.asarray(speed, dtype=float)[..., None]
    temperature = np.asarray(temperature, dtype=float)[..., None]
    mass = densities * (MOLAR_MASSES / AVOGADRO)
    total = np.sum(mass, axis=-1, keepdims=True)
    check.positive_array("mass density from number_densities", total, "kg/m^3")
    if interaction.mixture is MixtureRule.MASS_WEIGHTED:
        molar_masses = MOLAR_MASSES
        weights = mass / total
    else:
        molar_masses = total * AVOGADRO / np.sum(densities, axis=-1, keepdims=True)
        weights = np.ones_like(total)
    from shiftmass.kernels import sentman

    vr = sentman.reemission_speed_ratio_ufunc(speed, MOLAR_GAS_CONSTANT / molar_masses,
                                              interaction.wall_temperature, interaction.accommodation,
                                              interaction.law.code)
    return FlowTerms(speed_ratios=speed_ratio(speed, temperature, molar_masses),
                     vr_ratios=vr, weights=weights)


def sphere_drag_coefficient(terms: FlowTerms):
    """Mixture sphere C_D (A_ref = pi R^2) = sum of mass-fraction-weighted species closed forms."""
    from shiftmass.kernels import sentman

    species_cd = sentman.sphere_drag_coefficient_ufunc(terms.speed_ratios, terms.vr_ratios)
    return np.sum(terms.weights * species_cd, axis=-1)
