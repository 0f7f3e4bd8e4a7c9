"""Registry of figure analyses: name -> module.

Each analysis module exposes ``run(out_dir: pathlib.Path, quick: bool = False) -> list[pathlib.Path]``
which writes its PNG figure(s) next to the netCDF data they plot and returns the written paths.
``quick`` makes a coarse version for tests.
"""

from __future__ import annotations

import importlib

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
}


def run_figure(name: str, out_dir, quick: bool = False):
    """Run one registered figure analysis; unknown names raise ValueError listing the choices."""
    if name not in FIGURES:
        raise ValueError(f"figure {name!r} unknown; choose one of {sorted(FIGURES)}")
    return importlib.import_module(FIGURES[name]).run(out_dir, quick=quick)
