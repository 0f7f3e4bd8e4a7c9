"""Fig. 5: required shifting range (a) and attitude error (b), 3σ, for different shifting-mass fractions
m/M, CoM leading the CoP by 3 % of R (paper's 1-DOF study; conditions in ``analyses/pid_study.py``), with the uncertainty ``profile`` "paper"
(Table 1 as written) or "realistic" (default; docs/uncertainty.md), whose runs include the travel spent on
compensating the gravity gradient, the residual dipole, solar pressure and the host CoM offset."""

from __future__ import annotations

from pathlib import Path

from shiftmass.analyses.common import write_figure
from shiftmass.analyses.pid_study import plot, profile_caption, sweep

MASS_FRACTIONS = (0.01, 0.02, 0.03, 0.05)


def sweep_spec(quick: bool = False) -> tuple:
    """(parameter, values, fixed) of the figure's sweep (``pid_study.sweep``; ``pid_study.joint_sweeps``)."""
    return "mass_fraction", MASS_FRACTIONS[1::2] if quick else MASS_FRACTIONS, {"d_p_over_radius": 0.03}


def run(out_dir: Path, quick: bool = False, profile: str = "realistic") -> list[Path]:
    """Write ``fig5_mass_fraction.png`` and ``fig5_mass_fraction.nc`` into ``out_dir``."""
    data = sweep(*sweep_spec(quick), quick, profile=profile)
    data.attrs["caption"] = data.attrs["caption"] + "\n" + profile_caption(data)
    return write_figure(out_dir, "fig5_mass_fraction", data, lambda d, path: plot(
        d, "mass_fraction", lambda v: f"m/M = {100 * v:g} %", f"10 cm sphere, d_p = 3 % R, yaw PID [{profile} profile]", path))
