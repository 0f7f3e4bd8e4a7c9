"""PID yaw controller of the paper's 1-DOF study (Eqs. 38–42), tuned for a loop crossover and a phase margin
(``design_pid``) or for a closed-loop −3 dB bandwidth and a phase margin (``design_pid_for_bandwidth``), with
back-calculation anti-windup; kernel in ``kernels/plugins/pid_yaw.py``.

Crossover and bandwidth are different things: with the paper's rule (crossover at 4 ω_n, 30° phase margin)
the closed-loop −3 dB bandwidth of ψ/ψ_ref = CT/(1 + CT) is ≈ 6 ω_n, because the low phase margin peaks
the closed loop above the crossover.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.models import validation as check

INTEGRAL_RATIO = 10.0
"""Design rule: k_i = k_d ω_c² / 10 (the integral corner a decade below the crossover)."""
MINUS_3DB = 10.0 ** (-3.0 / 20.0)
"""|T_cl| at the −3 dB bandwidth, 0.7079 (relative to its DC value 1, the integrator removing any static
error; python-control's ``bandwidth`` uses the same level)."""


@dataclass(frozen=True)
class YawModel:
    """The linear model of Eqs. (38)–(42): ``I' ψ̈ = −k ψ + b y`` with I' (kg·m²), k (N·m/rad), b (N)."""

    inertia: float
    stiffness: float
    gain: float

    @classmethod
    def from_paper(cls, iz: float, host_mass: float, mass: float, x0: float, y0: float, drag: float, d_c: float):
        """Eqs. (40)–(42) with the reduced mass μ of Eq. (19); ``drag`` D (N), ``d_c`` (m), positions (m)."""
        mu = mass * host_mass / (host_mass + mass)
        return cls(inertia=iz + mu * (x0**2 + y0**2),  # Eq. (40)
                   stiffness=drag * (mu / host_mass * x0 + d_c),  # Eq. (41)
                   gain=-drag * mu / host_mass)  # Eq. (42)

    @property
    def natural_frequency(self) -> float:
        """ω_n = √(|k| / I') (rad/s)."""
        return math.sqrt(abs(self.stiffness) / self.inertia)

    def response(self, omega: float) -> float:
        """T(jω) = b / (k − I' ω²), Eq. (39) (real)."""
        return self.gain / (self.stiffness - self.inertia * omega**2)


def design_pid(model: YawModel, crossover: float, phase_margin: float) -> tuple[float, float, float]:
    """(k_p, k_i, k_d) of C(s) = k_p + k_i/s + k_d s acting on −ψ so that the loop C T crosses 0 dB at
    ``crossover`` (rad/s) with ``phase_margin`` (rad)."""
    check.positive("crossover", crossover, "rad/s")
    check.in_range("phase_margin", phase_margin, 1e-6, math.pi / 2, "rad")
    plant = model.response(crossover)
    if plant == 0.0 or not math.isfinite(plant):
        raise ValueError(f"crossover = {crossover!r} rad/s sits on the plant resonance; choose another bandwidth")
    phase = -math.pi + phase_margin if plant > 0 else phase_margin  # arg C needed for arg(C T) = −π + PM
    magnitude = 1.0 / abs(plant)
    kp = magnitude * math.cos(phase)
    kd = magnitude * math.sin(phase) / (crossover * (1.0 - 1.0 / INTEGRAL_RATIO))
    ki = kd * crossover**2 / INTEGRAL_RATIO
    return kp, ki, kd


def closed_loop_response(model: YawModel, gains, omega) -> np.ndarray:
    """|T_cl(jω)| = |L/(1 + L)| with L = C T, C(s) = k_p + k_i/s + k_d s (Eq. 39 for T)."""
    kp, ki, kd = gains
    s = 1j * np.asarray(omega, dtype=float)
    loop = (kp + ki / s + kd * s) * model.gain / (model.stiffness + model.inertia * s**2)
    return np.abs(loop / (1.0 + loop))


def closed_loop_bandwidth(model: YawModel, gains, crossover: float) -> float:
    """The −3 dB bandwidth (rad/s): the lowest frequency at which |T_cl| falls to −3 dB, searched on a log
    grid from crossover/100 to 100 × crossover and refined by Brent's method."""
    from scipy.optimize import brentq  # imported only when a PID is designed

    grid = np.geomspace(crossover / 100.0, 100.0 * crossover, 4001)
    below = np.nonzero(closed_loop_response(model, gains, grid) < MINUS_3DB)[0]
    if below.size == 0 or below[0] == 0:
        raise ValueError(f"no −3 dB crossing of the closed loop between {grid[0]:.3g} and {grid[-1]:.3g} rad/s")
    k = below[0]
    return brentq(lambda w: closed_loop_response(model, gains, w) - MINUS_3DB, grid[k - 1], grid[k],
                  xtol=1e-14 * grid[k], rtol=1e-14)


def design_pid_for_bandwidth(model: YawModel, bandwidth: float, phase_margin: float) -> tuple[float, float, float]:
    """(k_p, k_i, k_d) of ``design_pid`` with the crossover chosen so that the closed-loop −3 dB bandwidth is
    ``bandwidth`` (rad/s): the crossover is scanned from bandwidth/10 to bandwidth (crossovers near the plant
    resonance give closed loops that dip below −3 dB far below the crossover and are skipped by taking the
    highest bracket) and refined by Brent's method."""
    from scipy.optimize import brentq  # imported only when a PID is designed

    target = check.positive("bandwidth", bandwidth, "rad/s")

    def mismatch(crossover):
        try:
            return closed_loop_bandwidth(model, design_pid(model, crossover, phase_margin), crossover) - target
        except ValueError:
            return math.nan

    grid = np.geomspace(target / 10.0, target, 61)
    values = np.array([mismatch(w) for w in grid])
    brackets = [k for k in range(len(grid) - 1) if values[k] < 0.0 < values[k + 1]]
    if not brackets:
        raise ValueError(f"controller.closed_loop_bandwidth_factor: no crossover in [{grid[0]:.3g}, {grid[-1]:.3g}] "
                         f"rad/s gives a −3 dB bandwidth of {target:.3g} rad/s with a phase margin of "
                         f"{math.degrees(phase_margin):g}°; choose another bandwidth")
    k = brackets[-1]
    crossover = brentq(mismatch, grid[k], grid[k + 1], xtol=1e-13 * target)
    return design_pid(model, crossover, phase_margin)


def tracking_time(ki: float, kd: float) -> float:
    """Back-calculation time constant T_t = √(T_i T_d) = √|k_d / k_i| (s) (Åström & Hägglund's rule)."""
    return math.sqrt(abs(kd / ki))


@dataclass(frozen=True)
class PidYaw:
    """Gains (m/rad, m/(rad s), m s/rad), controller ``period`` (s), the mass travel limits (m) and the
    anti-windup ``tracking_time`` T_t (s; None: √|k_d/k_i|; math.inf disables the anti-windup)."""

    kp: float
    ki: float
    kd: float
    period: float
    s_min: float
    s_max: float
    tracking_time: float | None = None

    def __post_init__(self):
        for name in ("kp", "ki", "kd"):
            check.finite(f"controller.{name}", getattr(self, name))
        check.positive("controller.period", self.period, "s")
        if self.tracking_time is not None and not self.tracking_time > 0.0:
            raise ValueError(f"controller.tracking_time = {self.tracking_time!r}: must be > 0 s (math.inf: off)")

    environment_channels = frozenset()
    """Optional environment channels (``track.OPTIONAL_CHANNELS``) the controller's navigation needs."""
    @property
    def kernel(self):
        """The compiled controller step (imported on first use: the yaw design needs no numba)."""
        from shiftmass.kernels.plugins import pid_yaw

        return pid_yaw.step

    def tracking(self) -> float:
        """Back-calculation share per update, period / T_t, at most 1 (0 without integral action)."""
        if self.ki == 0.0:
            return 0.0
        time = tracking_time(self.ki, self.kd) if self.tracking_time is None else self.tracking_time
        if math.isinf(time):
            return 0.0
        return min(1.0, self.period / time) if time > 0.0 else 1.0

    def parameters(self) -> tuple:
        return (float(self.kp), float(self.ki), float(self.kd), float(self.period),
                np.array([self.s_min]), np.array([self.s_max]), float(self.tracking()))

    def state(self) -> np.ndarray:
        return np.zeros(1)
