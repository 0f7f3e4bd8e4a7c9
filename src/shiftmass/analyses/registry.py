"""Registry of figure analyses: name -> module.

Each analysis module exposes ``run(out_dir: pathlib.Path, quick: bool = False) -> list[pathlib.Path]``
which writes its PNG figure(s) next to the netCDF data they plot and returns the written paths.
``quick`` makes a coarse version for tests.
"""

from __future__ import annotations

import importlib
import inspect

FIGURES: dict[str, str] = {
    "fig2": "shiftmass.analyses.fig2_density",
    "fig3": "shiftmass.analyses.fig3_winds",
    "fig4": "shiftmass.analyses.fig4_sphere_cd",
    "fig5": "shiftmass.analyses.fig5_mass_fraction",
    "fig6": "shiftmass.analyses.fig6_com_offset",
    "fig7": "shiftmass.analyses.fig7_stabilisation",
    "fig8": "shiftmass.analyses.fig8_cubesat_model",
    "fig9": "shiftmass.analyses.fig9_cubesat",
    "size": "shiftmass.analyses.size_study",
    "savings": "shiftmass.analyses.savings",
}


def run_figure(name: str, out_dir, quick: bool = False, profile: str | None = None):
    """Run one registered figure analysis; unknown names raise ValueError listing the choices. ``profile``
    ("paper" | "realistic") goes to the analyses that take one (Figs. 5–6); None keeps their default."""
    if name not in FIGURES:
        raise ValueError(f"figure {name!r} unknown; choose one of {sorted(FIGURES)}")
    module = importlib.import_module(FIGURES[name])
    if profile is None:
        return module.run(out_dir, quick=quick)
    if "profile" not in inspect.signature(module.run).parameters:
        raise ValueError(f"figure {name!r} has no uncertainty profile; --profile applies to "
                         f"{sorted(n for n, m in FIGURES.items() if 'profile' in _parameters(m))}")
    return module.run(out_dir, quick=quick, profile=profile)


def _parameters(module_name: str):
    return inspect.signature(importlib.import_module(module_name).run).parameters
