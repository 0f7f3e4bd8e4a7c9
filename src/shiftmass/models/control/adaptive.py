"""Adaptive attitude control by centre-of-mass shifting (in the line of Chesi, Gong & Romano 2017, JGCD): the
drag scale ρ C_D and the centre-of-pressure offset estimated on line with a Lyapunov-based update; kernel in
``kernels/plugins/adaptive.py``, derivation in docs/controllers.md ("Adaptive control").

Derivation (body axes; I the controller's inertia, constant; the masses' own motion neglected as in Eq. 43):

* (A1) aerodynamic torque about the host CoM, linear in θ = (r, η): τ_aero = k₀ Y θ, Y = [u, −[f]×],
  u = f × (S/M − c₀), f = −R_BI |v| v, r = k/k₀ (k = ½ ρ C_D A_ref, k₀ its mean-density estimate), η = r δc
  (δc the offset of the torque-wise centre of pressure from its nominal position c₀);
* (A2) s = ω_e + λ q_v;
* (A3) τ_req = ω × Iω + I ω̇_t − λ I q̇_v − κ I s − k_q q_v, realised as k₀ Y θ̂ + τ_c = τ_req;
* (A4) closed loop: I ṡ = −κ I s − k_q q_v + k₀ Y θ̃ (θ̃ = θ − θ̂; exact when the masses and the complement
  deliver τ_req);
* Lyapunov function (A5)
  V = ½ sᵀ I s + 2 k_q (1 − q₀) + ½ k₀ θ̃ᵀ Γ⁻¹ θ̃,   Γ = diag(γ_r, γ_η, γ_η, γ_η),
  with d(1 − q₀)/dt = ½ q_vᵀ ω_e = ½ q_vᵀ s − ½ λ |q_v|²:
  V̇ = −κ sᵀ I s − λ k_q |q_v|² + k₀ θ̃ᵀ (Yᵀ s − Γ⁻¹ dθ̂/dt);
* (A6) tracking update dθ̂/dt = Γ Yᵀ s (dr̂/dt = γ_r u · s, dη̂/dt = γ_η f × s) gives
  (A7) V̇ = −κ sᵀ I s − λ k_q |q_v|² ≤ 0: s and q_v → 0 (Barbalat), θ̂ bounded;
* (A8) projection onto the box Θ = [r_min, r_max] × [−η_max, η_max]³ (which holds the truth): a component
  whose update would leave Θ stops at the bound; since then θ̃_i and the dropped update have opposite
  signs, the dropped term only lowers V̇; r̂ ≥ r_min > 0 keeps ρ̂ C_D positive;
* (A9) gains: per axis of inertia J the linearised loop (q_v ≈ α/2) is
  α̈ + (κ + λ/2) α̇ + (κ λ/2 + k_q/(2J)) α = 0. Matching quaternion feedback (Eq. 44: ω_cl, ξ) on the
  transverse axes (J = max(I_yy, I_zz)): κ = λ/2 = ξ ω_cl and k_q = 2 J ω_cl² (1 − ξ²) for ξ ≤ 1;
  κ, λ/2 = ω_cl (ξ ∓ √(ξ² − 1)) and k_q = 0 for ξ > 1. From the quasi-static response s ≈ λ e/(2 J ω_cl²)
  to a torque error e: γ_η = 2 J ω_cl²/(λ k₀ |f₀|² T_a) (CoP-offset error decays with T_a), γ_r = γ_η/ℓ²
  (ratio error with T_a when the regressor lever |u|/|f| is ℓ);
* (A10) prediction error (composite adaptation): first-order filters [·]_f of time constant τ_f give the
  filtered aerodynamic torque [τ_aero]_f = (J ω_a − [J ω_a]_f)/τ_f + [ω × Jω − τ_c]_f (no differentiation)
  and W = [[u]_f, −[[f]_f]×]; ε = [τ_aero]_f/k₀ − W θ̂ = W θ̃ when the model is exact; J = J(s) is the
  inertia about the system CoM at the measured travels (nominal mass model): the estimate measures
  torque/inertia, so with the inertia at home r̂ would carry J(0)/J(s̄) ≈ 1 − m s̄²/J for masses held at s̄ (~1 %
  at 100 mm on the 25 cm sphere; J̇ω of the dither is ~5e-11 N·m, negligible);
* (A11) composite update dθ̂/dt = Γ (Yᵀ s + ϖ Wᵀ ε): (A7′) V̇ = −κ sᵀ I s − λ k_q |q_v|² − k₀ ϖ |W θ̃|² ≤ 0;
  on station the tracking term alone drags r̂ down (an error the masses correct gives u · s < 0 whatever
  the truth); the prediction term measures the torque the masses actually make;
* (A12) excitation: a known travel dither well above the loop bandwidth; without it the masses only hold the
  CoM on the flow line through the CoP, where any ρ C_D gives zero torque;
* (A13) ω_a is the star tracker's mean rate over the last period (its noise is independent of the gyro noise
  that moves the masses through s: a gyro-based torque would correlate with the noise-driven regressor and
  bias r̂ high) and the gyro bias b̂ = [ω_gyro − ω_a] low-passed with τ_b is removed from the gyro; the rate the
  law uses, [ω_gyro − b̂]_w, is low-passed with τ_w = :data:`RATE_FILTER_TIME`/ω_cl ≪ 1/ω_cl (``rate_filter``).

* (A14) instrument: the ratio's prediction term correlates ε with the filtered lever of the known dither
  alone, z = f × Σ m_n a_n δs_n/M, not with u: u also carries the masses' response to unmodelled torques (a
  lateral CoM offset, winds, the residual dipole), which biases r̂ in closed loop; (A7′) then holds for the
  gradient form only (``instrument=False``); the prediction rate is at most ω_d/:data:`SEPARATION`; with the
  instrument r̂ drops its tracking term γ_r u · s (η̂ keeps its own): u · s is biased by whatever makes s
  correlate with u — the masses correcting an unmodelled torque, the lag of the gyro low-pass (A13), which
  alone read the exact model 2.5 % low (1.95 for a truth of 2 after 3 orbits, 1.99 without the tracking term);
* (A15) residual dipole μ̂ (with magnetorquers, the magnetometer measures B): normalised gradient of the
  torque error, dμ̂/dt = ρ_μ [B]_f × ε_τ/|[B]_f|², fed forward as μ̂ × B;
* (A16) known disturbances from nominal models (``gravity_parameter``, ``solar_area``): the gravity gradient
  of the controller's inertia and the solar pressure on the nominal cross-section through c₀, removed from
  the measured torque and fed forward;
* (A17) reaction of the rails: masses accelerating on rails that miss the true host CoM by δ (the CoM offset
  of the truth: the structure, rails included, sits −δ from where the controller puts it) make the host
  rotate. The system's angular momentum about its CoM is J ω + h_rel with h_rel = Σ_i m_i (r_i − c) × (ṙ_i − ċ);
  translating the host's CoM by δ against the rails changes it by −M_h δ × ċ = −(M_h/M) δ × P,
  P = Σ m_n a_n ṡ_n, so the torque measured from J ω (A10) carries (M_h/M) δ × [Ṗ]_f. For the dither (A12)
  Ṗ = −ω_d² M Δc_d: along the flow, δ_x adds ω_d² M_h δ_x/(k₀ |f|) to the apparent r (exact model, 450 km,
  δ = 2 mm along the flow: r̂ 1.279 of the truth; 1.015 and 1.001 for 2 mm across the flow). The law estimates
  δ̂ (3, |δ̂_i| ≤ the CoP-offset bound) by the normalised gradient of ½|ε|² with the known filtered push of the
  dither D = (P − [P]_f)/τ_f (P from the dither's rate: noise-free, the measured travels are quantised), and a
  second dither tone (:data:`SECOND_TONE` at :data:`SECOND_TONE_RATIO` ω_d) separates δ from r (the reaction
  grows with ω², the lever torque does not). With it the same run reads 0.999.

Observability: attitude motion measures torque/inertia, so r̂ carries the error of the inertia the
controller assumes (a host 10 % lighter in inertia than assumed reads ρ C_D ~10 % high).

The discrete controller realises (A6) by forward Euler over its period (the closed-loop time constants are
~10³ s, the period ~1 s) with u at the measured travels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.kernels.plugins import adaptive as kernel
from shiftmass.kernels import steering
from shiftmass.kernels.steering import SHARE_FLOOR
from shiftmass.models import validation as check
from shiftmass.models.control.quaternion_feedback import check_actuators
from shiftmass.models.mass import MassSystem


PREDICTION_WEIGHT = 20.0
"""ϖ of (A11) relative to 1/(T_a γ_η |f₀|²) (which would make the prediction term alone pull the CoP-offset
error down with T_a): the prediction term dominates, the tracking term adds what V needs."""
FILTER_TIME = 1.0
"""τ_f of (A10) × the larger of ω_cl and the dither frequency, inverted: τ_f = FILTER_TIME / max(ω_cl, ω_d)."""
BIAS_TIME = 2.0
"""τ_b of (A13) in units of 1/ω_cl."""
RATE_FILTER_TIME = 0.1
"""τ_w of (A13), the low-pass of the gyro rate the law uses, in units of 1/ω_cl (phase lost at ω_cl: atan 0.1 =
5.7°). Without it the gyro's white noise (realistic: 0.0025°/s per 1 s sample) moves the masses through κ I s
by a travel ∝ 1/ρ every update, tens of mm at 400 km for a low-activity density, and that jitter biased r̂ low
by up to 17 % (400 km, sample 3 of examples/adaptive_sphere.toml: orbits 2–6 at 0.83–0.95 of the identifiable
value without the filter, 0.96–1.01 with it)."""
ADAPTATION_LEVER = 0.1
"""ℓ of (A9) as a fraction of the CoM–CoP distance d_c (at least R/100)."""
SEPARATION = 6.0
"""(A11) rule: the rate ϖ γ_η |f₀|² of the prediction term is at most ω_d / SEPARATION (and at most
PREDICTION_WEIGHT / T_a): an adaptation as fast as the dither (A12) absorbs the dither's torque into η̂ (a
CoP offset oscillating with it) and leaves r̂ unidentified; this binds above ~300 km for the sphere, where ω_cl
(∝ √ρ) and with it ω_d fall while T_a is fixed in orbits. It also sets how much star-tracker noise the estimate
averages: the torque measured from attitude differences carries that noise independently of ρ, while the
dither's torque falls with ρ, and a fast estimate wanders and comes out biased high, growing with the square
of the noise (450 km, sample 11 of examples/adaptive_sphere.toml, density 0.28 of the estimate, SEPARATION 3:
orbits 1–6 at 0.78–1.05 of the identifiable value with 0″, 1.00–1.20 with 5″, 1.30–1.49 with the profile's 10″
and 2.04–2.40 with 20″ of attitude noise; with 6: 0.95–1.09 at 10″; 10 drifted low, 0.90)."""
DIPOLE_RATE = 1.0
"""ρ_μ of (A15), the rate of the residual-dipole estimate, relative to the prediction term's rate."""
DIPOLE_BOUND = 0.05
"""(A15) projection bound of each component of the residual-dipole estimate, × the magnetorquer dipole."""
DITHER, DITHER_RATE = 0.25, 6.0
"""Excitation (A12): travel amplitude as a fraction of the smallest travel limit; frequency × ω_cl. The
amplitude sets the dither's aerodynamic torque against the torques the model leaves out (density-independent:
the errors of the residual-dipole estimate and of the nominal gravity-gradient and solar models): at 450 km 0.1
of the travel left the estimates 4–53 % off their identifiable values (docs/controllers.md); 0.4 identified no
better than 0.25 once the gyro rate is low-passed (A13) and pointed worse. Its cost is the dither's attitude
excursion (~ k₀ |f| m a/(M I ω_d²), constant with altitude while ω_d = 6 ω_cl) and the share of the travel spent
on it."""
DITHER_ORBIT_RATES = 8.0
"""(A12) floor of the dither frequency in orbit rates: ω_d = max(DITHER_RATE ω_cl, DITHER_ORBIT_RATES ω_o)."""
SECOND_TONE, SECOND_TONE_RATIO = 0.4, 3.0
"""(A17) the dither's second tone: amplitude × the first's, frequency × the first's (same phases n π/2). At one
frequency the reaction of the rails (∝ ω² δ along the flow) and the lever torque of ρ C_D have the same shape;
the second tone separates them. Tried on the exact model (truth 2, one orbit from 1): 0.4 at 2 ω_d ended at
1.975, 0.4 at 3 ω_d at 1.995 (prediction rate ω_d/3; 1.984 at the law's ω_d/6); with δ = 2 mm along the flow
0.25 at 3 ω_d converged slower than 0.4; 0.6 at 2 ω_d and 0.4 at 2.5 ω_d identified alike on the realistic
profile (samples 0–11 at 400–450 km)."""
RAILS_RATE = 1.0
"""(A17) rate of the rail-offset estimate δ̂, relative to the prediction term's rate (0.3 and 3 converged no
better on the exact model)."""


def dither_design(closed_loop_frequency: float, orbit_rate: float, travel: float) -> tuple[float, float]:
    """(amplitude (m), frequency (rad/s)) of the travel dither (A12) for the loop ``closed_loop_frequency`` ω_cl,
    the orbit rate ω_o (rad/s; 0: no floor) and the smallest travel limit ``travel`` (m).

    Rule: amplitude :data:`DITHER` × travel, ω_d = max(:data:`DITHER_RATE` ω_cl, :data:`DITHER_ORBIT_RATES` ω_o).
    ω_cl ∝ √ρ falls with the density while the adaptation time is fixed in orbits; the floor keeps the
    dither, and with it the prediction rate (≤ ω_d/:data:`SEPARATION`), at least 8 orbit rates: it binds above
    ~360 km for the 25 cm sphere (450 km: 8 instead of 3.7 ω_o). Cost in pointing: above the loop bandwidth
    the dither's attitude excursion ~ k₀ |f| m a/(M I ω_d²) falls with ω_d² (measured RMS error at 400–450 km
    within −0.2°/+0.1° of the unfloored law's, below quaternion feedback's). Tried and not kept
    (docs/controllers.md): an amplitude growing as (ω_d/(DITHER_RATE ω_cl))² from 0.1 to at most 0.4 of the
    travel (the dither torque held as the density falls); with J(s) in (A10) it left the low-activity sample 3
    at 400 km at 0.53–0.89 of its identifiable value per orbit, against 0.82–0.95 with 0.4 at every altitude
    (both before the gyro-rate low-pass of (A13))."""
    return DITHER * travel, max(DITHER_RATE * closed_loop_frequency, DITHER_ORBIT_RATES * orbit_rate)


def sliding_gains(closed_loop_frequency: float, damping: float, inertia: float) -> tuple[float, float, float]:
    """(κ (1/s), λ (1/s), k_q (N·m)) of (A9): the linearised loop of inertia ``inertia`` has the natural
    frequency ``closed_loop_frequency`` (rad/s) and the damping ratio ``damping`` of quaternion feedback."""
    omega, xi = closed_loop_frequency, damping
    if xi <= 1.0:
        return xi * omega, 2.0 * xi * omega, 2.0 * inertia * omega**2 * (1.0 - xi * xi)
    root = math.sqrt(xi * xi - 1.0)
    return omega * (xi - root), 2.0 * omega * (xi + root), 0.0


@dataclass(frozen=True)
class AdaptiveFeedback:
    """Controller parameters (SI, body frame B0).

    ``closed_loop_frequency`` ω_cl (rad/s) and ``damping`` ξ as quaternion feedback (Eq. 44); ``centre`` c₀
    (nominal sphere centre, m); ``drag_scale`` k₀ = ½ ρ̂ Ĉ_D A_ref (kg/m), the initial estimate; ``speed`` |v|
    (m/s) for the gain normalisation; ``adaptation_time`` T_a (s) and ``lever`` ℓ (m) of (A9);
    ``ratio_bounds`` (r_min, r_max) of ρ C_D/(ρ̂ Ĉ_D); ``max_offset`` (m) the bound of each component of the
    CoP offset (η_max = r_max × max_offset); ``roll_limit`` (N·m; 0 = no roll actuator) or ``max_dipole``
    (A·m² per rod, magnetorquers); ``period`` (s) of the controller; the estimate is logged every
    ``log_every`` updates into ``log_rows`` rows; ``share_floor`` φ of the steering's complement share;
    ``earth_rate`` Ω (rad/s, ECI) of the co-rotating atmosphere of the flow model (zeros: inertial flow);
    ``rate_filter`` the gyro-rate low-pass of (A13); ``instrument`` the dither instrument of (A14) (False: the
    gradient of (A11)); ``rail_offset_estimate`` the rail-offset estimate and the second dither tone of (A17);
    ``dipole_estimate`` (A15)
    (with magnetorquers only); ``gravity_parameter`` μ (m³/s², 0: off) and ``solar_area`` (m², 0: off) of the
    known-disturbance feed-forward (A16).
    """

    system: MassSystem
    closed_loop_frequency: float
    damping: float
    centre: np.ndarray
    drag_scale: float
    speed: float
    adaptation_time: float
    lever: float
    ratio_bounds: tuple[float, float]
    max_offset: float
    roll_limit: float
    max_dipole: float
    period: float
    log_every: int = 1
    log_rows: int = 0
    share_floor: float = SHARE_FLOOR
    earth_rate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    dither: float = 0.0
    dither_rate: float = 0.0
    rail_offset_estimate: bool = True
    gyro_bias: bool = True
    rate_filter: bool = True
    instrument: bool = True
    dipole_estimate: bool = True
    gravity_parameter: float = 0.0
    solar_area: float = 0.0

    def __post_init__(self):
        for name, value, unit in (("controller.closed_loop_frequency", self.closed_loop_frequency, "rad/s"),
                                  ("controller.damping", self.damping, ""),
                                  ("controller.drag_scale", self.drag_scale, "kg/m"),
                                  ("controller.speed", self.speed, "m/s"),
                                  ("controller.adaptation_time", self.adaptation_time, "s"),
                                  ("controller.lever", self.lever, "m"),
                                  ("controller.max_offset", self.max_offset, "m"),
                                  ("controller.period", self.period, "s")):
            check.positive(name, value, unit)
        low, high = (float(b) for b in self.ratio_bounds)
        if not (0.0 < low <= 1.0 <= high < math.inf):
            raise ValueError(f"controller.rho_cd_range = {list(self.ratio_bounds)!r}: expected [low, high] with "
                             "0 < low ≤ 1 ≤ high (factors on the mean-density estimate ρ̂ Ĉ_D)")
        object.__setattr__(self, "ratio_bounds", (low, high))
        check_actuators(self.system, self.roll_limit, self.max_dipole)
        if not 0.0 < self.share_floor <= 1.0:
            raise ValueError(f"controller.share_floor = {self.share_floor!r}: must be in (0, 1]")
        if int(self.log_every) < 1 or int(self.log_rows) < 0:
            raise ValueError(f"controller log: log_every = {self.log_every!r} must be ≥ 1, log_rows = "
                             f"{self.log_rows!r} ≥ 0")
        object.__setattr__(self, "centre", check.vector3("controller.centre", self.centre))
        object.__setattr__(self, "earth_rate", check.vector3("controller.earth_rate", self.earth_rate))

    @classmethod
    def design(cls, system: MassSystem, radius: float, closed_loop_frequency: float, damping: float,
               drag_scale: float, speed: float, adaptation_time: float, ratio_bounds, max_offset: float,
               roll_limit: float, max_dipole: float, period: float, log_every: int, log_rows: int,
               earth_rate, orbit_rate: float = 0.0) -> AdaptiveFeedback:
        """The controller of a sphere host of ``radius`` (m) with the design rules of (A9) and (A12): lever
        ℓ = :data:`ADAPTATION_LEVER` × max(|d_c|, R/100), the dither of :func:`dither_design` for the orbit
        rate ``orbit_rate`` (rad/s)."""
        host = system.host
        lever = ADAPTATION_LEVER * max(abs(host.d_c), 0.01 * radius)
        dither, dither_rate = dither_design(closed_loop_frequency, orbit_rate,
                                            min(min(-mass.s_min, mass.s_max) for mass in system.masses))
        return cls(system, closed_loop_frequency, damping, host.reference_point, drag_scale, speed, adaptation_time,
                   lever, ratio_bounds, max_offset, roll_limit, max_dipole, period, log_every, log_rows,
                   earth_rate=tuple(float(c) for c in earth_rate), dither=dither,
                   dither_rate=dither_rate)

    environment_channels = frozenset()
    """Optional environment channels (``track.OPTIONAL_CHANNELS``) the controller's navigation needs."""
    kernel = staticmethod(kernel.step)

    @property
    def inertia(self) -> np.ndarray:
        """The controller's inertia about the system CoM with the masses at home (kg·m²)."""
        return self.system.inertia_about_com(np.zeros(len(self.system.masses)))

    def identifiable(self, truth: MassSystem) -> float:
        """The factor on the truth r a torque-based estimate converges to when the host is ``truth``: the
        controller's over the truth's transverse moment of inertia (mean of pitch and yaw, masses at home); the
        attitude motion measures torque/inertia (tests/test_adaptive.py, inertia error)."""
        home = np.zeros(len(truth.masses))
        return float(np.mean(np.diag(self.inertia)[1:] / np.diag(truth.inertia_about_com(home))[1:]))

    def gains(self) -> dict:
        """κ, λ, k_q (A9) and the adaptation gains γ_r, γ_η (A9), SI."""
        inertia = self.inertia
        transverse = float(max(inertia[1, 1], inertia[2, 2]))
        kappa, lam, k_q = sliding_gains(self.closed_loop_frequency, self.damping, transverse)
        f2 = self.speed**4  # |f|² = |v|⁴
        gamma_eta = 2.0 * transverse * self.closed_loop_frequency**2 / (lam * self.drag_scale * f2 * self.adaptation_time)
        rate = PREDICTION_WEIGHT / self.adaptation_time
        if SEPARATION > 0.0 and self.dither_rate > 0.0:
            rate = min(rate, self.dither_rate / SEPARATION)
        weight = rate / (gamma_eta * f2)
        return {"kappa": kappa, "lam": lam, "k_q": k_q, "gamma_r": gamma_eta / self.lever**2, "gamma_eta": gamma_eta,
                "weight": weight, "prediction_rate": rate, "dipole_rate": DIPOLE_RATE * rate,
                "filter_time": FILTER_TIME / max(self.closed_loop_frequency, self.dither_rate)}

    def parameters(self) -> tuple:
        masses = self.system.masses
        n = len(masses)
        gains = self.gains()
        influence = np.ascontiguousarray(np.array([mass.mass * mass.axis for mass in masses]).T.reshape(3, n))
        low, high = self.ratio_bounds
        return (np.ascontiguousarray(self.inertia), float(gains["k_q"]), float(gains["kappa"]), float(gains["lam"]),
                self.centre.copy(), float(self.drag_scale), float(self.system.total_mass), influence,
                self.system.first_moment(np.zeros(n)), np.array([mass.s_min for mass in masses], dtype=float),
                np.array([mass.s_max for mass in masses], dtype=float), float(self.roll_limit), np.zeros((3, 3)),
                np.zeros((3, 3)), np.zeros(4), np.zeros((5, max(n, 3))), float(self.max_dipole),
                float(gains["gamma_r"]), float(gains["gamma_eta"]), float(low), float(high),
                float(high * self.max_offset), float(self.share_floor), float(self.period), int(self.log_every),
                self.earth_rate.copy(), float(gains["weight"]), float(self.period / gains["filter_time"]),
                float(self.dither), float(self.dither_rate),
                float(self.period / (BIAS_TIME / self.closed_loop_frequency)) if self.gyro_bias else 0.0,
                1.0 if self.instrument else 0.0,
                float(gains["dipole_rate"]) if self.dipole_estimate and self.max_dipole > 0.0 else 0.0,
                float(DIPOLE_BOUND * self.max_dipole), float(self.gravity_parameter), float(self.solar_area),
                steering.workspace(n), *self.system.kernel_arrays(),
                float(self.period / (RATE_FILTER_TIME / self.closed_loop_frequency)) if self.rate_filter else 0.0,
                *self._rails(gains))

    def rail_tone(self) -> tuple[float, float]:
        """(A17) the dither's second tone: (amplitude (m), frequency (rad/s)); zeros without the rail-offset
        estimate or without a dither."""
        if not (self.rail_offset_estimate and self.dither > 0.0 and self.dither_rate > 0.0):
            return 0.0, 0.0
        return SECOND_TONE * self.dither, SECOND_TONE_RATIO * self.dither_rate

    def _rails(self, gains) -> tuple:
        """(A17) kernel parameters: second-tone amplitude (m) and frequency (rad/s), γ_δ, δ_max (m), M_h/M.

        γ_δ normalises the gradient: δ̂ moves at :data:`RAILS_RATE` × the prediction rate for the mean power
        E|D|² of the filtered dither push D (both tones through the first-order filter τ_f; masses n, n' in phase
        quadrature (n − n') π/2 contribute ½ m_n m_n' a_n·a_n' cos((n − n') π/2) per unit amplitude²)."""
        amplitude_2, rate_2 = self.rail_tone()
        if amplitude_2 == 0.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0
        masses = self.system.masses
        total = float(self.system.total_mass)
        fraction = (total - sum(mass.mass for mass in masses)) / total  # M_h / M
        tau = gains["filter_time"]
        spread = sum(masses[i].mass * masses[j].mass * float(np.dot(masses[i].axis, masses[j].axis))
                     * math.cos(0.5 * math.pi * (i - j)) for i in range(len(masses)) for j in range(len(masses))) / 2.0
        power = spread * sum(a * a * w**4 / (1.0 + (w * tau) ** 2)
                             for a, w in ((self.dither, self.dither_rate), (amplitude_2, rate_2)))
        scale = fraction / self.drag_scale
        gamma = RAILS_RATE * gains["prediction_rate"] / (scale * scale * power) if power > 0.0 else 0.0
        return amplitude_2, rate_2, gamma, float(self.max_offset), fraction

    def state(self) -> np.ndarray:
        """[r̂ = 1, η̂ = 0, updates = 0, no shortfall, log (NaN)]: the estimate starts from the mean-density one."""
        state = np.full(kernel.HEADER + kernel.LOG_WIDTH * int(self.log_rows), np.nan)
        state[:kernel.HEADER] = 0.0
        state[0] = 1.0
        return state

    @staticmethod
    def rail_offset(state: np.ndarray) -> np.ndarray:
        """The rail-offset estimate δ̂ (m, B0) of (A17) in a controller state: the truth host CoM's offset from
        where the controller puts it, as seen by the reaction of the dithering masses."""
        return np.array(state[kernel.RAILS:kernel.RAILS + 3], dtype=float)

    def estimates_at(self, state: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """From a final controller state: the ρ C_D ratio r̂ and the CoP-offset estimate δĉ = η̂/r̂ ((n, 3), m)
        in force at ``times`` (s after the start; from the last logged update at or before each time, NaN
        where the log ended before it)."""
        rows = np.asarray(state[kernel.HEADER:], dtype=float).reshape(-1, kernel.LOG_WIDTH)
        update = np.floor(np.asarray(times, dtype=float) / self.period + 1e-9)
        index = (np.minimum(update, state[4] - 1.0) // self.log_every).astype(int)  # last logged update ≤ t
        valid = (index >= 0) & (index < rows.shape[0])
        picked = np.full((index.shape[0], kernel.LOG_WIDTH), np.nan)
        picked[valid] = rows[index[valid]]
        return picked[:, 0], picked[:, 1:] / picked[:, :1]
