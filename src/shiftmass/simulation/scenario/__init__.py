"""Scenario files: schema (``schema``), section dataclasses and distributions (``sections``), value checks and
unit conversion (``values``), loading, cross-key checks, overrides and builders (``loader``), and the
generator of docs/scenario.md (``docs``). The public names are re-exported here."""

from shiftmass.simulation.scenario.loader import *  # noqa: F401,F403
from shiftmass.simulation.scenario.loader import CROSS_KEY_RULES, __all__ as _loader_all

__all__ = [*_loader_all, "CROSS_KEY_RULES"]
