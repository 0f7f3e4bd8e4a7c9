"""Fig. 6: required shifting range (a) and attitude error (b), 3σ, for different CoM-to-CoP distances d_p
(negative: CoM trailing, aerodynamically unstable), mass fraction 3 % (paper's 1-DOF study; conditions in
``analyses/pid_study.py``), with the uncertainty ``profile`` "paper" (Table 1 as written) or "realistic"
(default; docs/uncertainty.md), whose runs include the travel spent on compensating the gravity gradient, the
residual dipole, solar pressure and the host CoM offset."""

from __future__ import annotations

from pathlib import Path

from shiftmass.analyses.common import write_figure
from shiftmass.analyses.pid_study import plot, profile_caption, sweep

COM_OFFSETS = (-0.03, -0.01, 0.01, 0.03)
"""d_p / R (d_p = 0 has no aerodynamic spring to tune the PID against)."""


def sweep_spec(quick: bool = False) -> tuple:
    """(parameter, values, fixed) of the figure's sweep (``pid_study.sweep``; ``pid_study.joint_sweeps``)."""
    return "d_p_over_radius", COM_OFFSETS[::3] if quick else COM_OFFSETS, {"mass_fraction": 0.03}


def run(out_dir: Path, quick: bool = False, profile: str = "realistic") -> list[Path]:
    """Write ``fig6_com_offset.png`` and ``fig6_com_offset.nc`` into ``out_dir``."""
    data = sweep(*sweep_spec(quick), quick, profile=profile)
    data.attrs["caption"] = data.attrs["caption"] + "\n" + profile_caption(data)
    return write_figure(out_dir, "fig6_com_offset", data, lambda d, path: plot(
        d, "d_p_over_radius", lambda v: f"d_p = {100 * v:+g} % R", f"10 cm sphere, m/M = 3 %, yaw PID [{profile} profile]", path))
