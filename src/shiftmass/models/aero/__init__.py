"""Aerodynamics: Sentman gas-surface interaction, sphere and panel bodies, truth and on-board estimate models.

Modules: ``gas`` (species, speed ratios, mixture rule, surface interaction), ``sphere`` (sphere C_D,
CoP ratio, sphere body), ``panels`` (convex flat-faced bodies), ``small_angle`` (Eqs. 33-34), ``models``
(``TruthAero`` for the plant, ``EstimatedAero`` for the controller). See docs/aerodynamics.md.
"""
