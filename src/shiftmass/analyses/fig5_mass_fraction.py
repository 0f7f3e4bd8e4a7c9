"""Fig. 5: required shifting range (a) and attitude error (b), 3σ, for different shifting-mass fractions
m/M, CoM leading the CoP by 3 % of R (paper's 1-DOF study; conditions in ``analyses/pid_study.py``)."""

from __future__ import annotations

from pathlib import Path

from shiftmass.analyses.common import write_figure
from shiftmass.analyses.pid_study import plot, sweep

MASS_FRACTIONS = (0.01, 0.02, 0.03, 0.05)


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Write ``fig5_mass_fraction.png`` and ``fig5_mass_fraction.nc`` into ``out_dir``."""
    fractions = MASS_FRACTIONS[1::2] if quick else MASS_FRACTIONS
    data = sweep("mass_fraction", fractions, {"d_p_over_radius": 0.03}, quick)
    return write_figure(out_dir, "fig5_mass_fraction", data, lambda d, path: plot(
        d, "mass_fraction", lambda v: f"m/M = {100 * v:g} %", "10 cm sphere, d_p = 3 % R, yaw PID", path))
