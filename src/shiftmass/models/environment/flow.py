"""Flow relative to the spacecraft and the flow angles (docs/conventions.md, "Flow angles").

v_rel = v_inertial − ω_E × r − wind is the spacecraft velocity relative to the local air (the gas streams
along −i_F). In the orbit frame O, i_F = [cos θ cos ψ, cos θ sin ψ, −sin θ] with θ = θ_flow (flow pitch)
and ψ = ψ_flow (flow yaw; the sideslip of the paper's Fig. 3b).
"""

from __future__ import annotations

import numpy as np

from shiftmass.models.environment.frames import orbit_frame, rotate, transpose


def relative_velocity_orbit(r_eci: np.ndarray, v_eci: np.ndarray, air_velocity_eci: np.ndarray) -> np.ndarray:
    """v_rel = v − v_air (m/s) in orbit-frame components (n, 3)."""
    return rotate(transpose(orbit_frame(r_eci, v_eci)), v_eci - air_velocity_eci)


def flow_angles(v_rel_orbit: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speed |v_rel| (m/s), θ_flow (rad, [−π/2, π/2]) and ψ_flow (rad, (−π, π]) of orbit-frame v_rel."""
    speed = np.linalg.norm(v_rel_orbit, axis=-1)
    theta = np.arcsin(np.clip(-v_rel_orbit[..., 2] / speed, -1.0, 1.0))
    psi = np.arctan2(v_rel_orbit[..., 1], v_rel_orbit[..., 0])
    return speed, theta, psi


def flow_direction_orbit(theta_flow: np.ndarray, psi_flow: np.ndarray) -> np.ndarray:
    """Unit vector i_F in orbit-frame components from the flow angles (rad)."""
    ct = np.cos(theta_flow)
    return np.stack([ct * np.cos(psi_flow), ct * np.sin(psi_flow), -np.sin(theta_flow)], axis=-1)
