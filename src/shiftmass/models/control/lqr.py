"""Gain-scheduled LQR for shifting masses plus magnetorquers (paper, "Practical implementation on a 3U
CubeSat"): the linear model about the orbit frame, the two designs with python-control, and the typed
controller object for the kernel ``kernels/plugins/lqr_magnetic.py``.

Linear model (state ``x = [α, ω_e]``, α the small rotation of B0 relative to O (rad, = 2 q_v of q_OB), ω_e
the rate relative to O (rad/s, B0); input the control torque τ (N·m) about the CoM). With ω_O = [0, −n, 0]
the orbit-frame rate in O (j = −h/|h|), W = [ω_O×], the body rate ω = R_BO ω_O + ω_e, and Euler's
equation I ω̇ + ω × I ω = τ + τ_gg + τ_aero linearised about x = 0:

    α̇   = ω_e
    I ω̇_e = (K_gg + K_aero − G W) α − (G + I W) ω_e + τ,       G = W I − [(I ω_O)×]

* gravity gradient 3n² ô × (I ô), ô = R_BO k ≈ k + k × α:  K_gg = 3n² ([k×] I − [(I k)×]) [k×];
* aerodynamics of the estimate, F̂ = −D̂ f with f = R_BO i ≈ i + i × α acting through the box centre
  (for a box the Sentman torque about its centre vanishes, so the centre is the torque-wise centre of
  pressure; see docs/engine.md): τ = d × F̂, d = box centre − system CoM, K_aero = −D̂ [d×][i×], with
  D̂ = ½ ρ̂ Ĉ_D A_i v² (v = √(μ/r), A_i the flow-facing face).

The constant part (``LinearAttitudeModel.bias``: the torque d × F̂₀ of a CoM off the roll axis, the gravity
gradient and ω_O × I ω_O of products of inertia) is fed forward on station, and the integral of the
attitude error removes what the estimate misses; the masses then settle at a bias (paper, Fig. 9). Without
them (``integral=False``) the state feedback leaves the static error −(A − BK)⁻¹ B bias (≈ −0.15°, −0.28°
in pitch and yaw for the Shift-Mass Sat at 300 km).

Weights (Bryson's rule): Q = diag(1/α_max², 1/ω_max², 1/z_max²), R = 1/τ_max² per axis, giving roughly
K_α ≈ τ_max/α_max and K_ω ≈ √(2 K_α I + (τ_max/ω_max)²). On station (``station_weights``) α_max = 1° and
τ_max = D̂ δ, the masses' authority for the estimated drag (300 km: ≈ 1.3e-5 N × 1.82 mm), with ω_max and
z_max from ω_a = √(τ_max/(α_max I_t)): the same rule at every altitude and density estimate. Attitude
errors of a fraction of a degree ask for torques the masses can deliver, and the magnetorquers only add
the roll share and what the masses cannot reach. (``NOMINAL_WEIGHTS``: the former fixed 300 km design.)
Detumbling α_max = 180° (the attitude is meaningless while tumbling), ω_max = 1°/s, τ_max = 1e-6 N·m: a
rate damper whose attitude gain is about a quarter of the on-station one and whose closed-loop poles, sorted
by magnitude, are each slower than the on-station ones (at 300 km: |λ| ≤ 0.011 rad/s against ≤ 0.016) —
the paper's "less aggressive gains". The detumbling time is set by the magnetorquers' geometry (no torque
along B) more than by these gains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from shiftmass.kernels.plugins import lqr_magnetic as kernel
from shiftmass.kernels import steering
from shiftmass.kernels.steering import MAX_MASSES
from shiftmass.models import validation as check
from shiftmass.models.environment.constants import MU_EARTH
from shiftmass.models.mass import MassSystem


def _skew(v) -> np.ndarray:
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class LqrWeights:
    """Bryson maxima: attitude error ``attitude`` (rad), rate error ``rate`` (rad/s), torque ``torque`` (N·m)
    and, for the design with integral action, the integrated attitude error ``integral`` (rad·s)."""

    attitude: float
    rate: float
    torque: float
    integral: float | None = None

    def __post_init__(self):
        check.positive("lqr.attitude", self.attitude, "rad")
        check.positive("lqr.rate", self.rate, "rad/s")
        check.positive("lqr.torque", self.torque, "N·m")
        if self.integral is not None:
            check.positive("lqr.integral", self.integral, "rad·s")

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """(Q, R): Q = diag(1/α², 1/α², 1/α², 1/ω², 1/ω², 1/ω²), R = 1₃/τ²."""
        q = np.diag([self.attitude**-2] * 3 + [self.rate**-2] * 3)
        return q, np.eye(3) * self.torque**-2


NOMINAL_WEIGHTS = LqrWeights(attitude=math.radians(1.0), rate=math.radians(0.05), torque=2e-8)
"""The former fixed on-station design for 300 km (``station_weights`` replaces it; kept for comparisons)."""
DETUMBLE_WEIGHTS = LqrWeights(attitude=math.pi, rate=math.radians(1.0), torque=1e-6)
"""Less aggressive detumbling design (paper: "less aggressive gains are employed during the detumbling phase")."""
RATE_ON = 1e-3
"""Rate error (rad/s) below which the on-station gains take over (≈ the orbital rate)."""
RATE_OFF = 5e-3
"""Rate error (rad/s) above which the schedule returns to detumbling."""
ANGLE_ON = math.radians(10.0)
"""Attitude error (rad) below which the on-station gains may take over."""
RATE_SCALE = 7.0
"""On-station rate maximum ω_max = RATE_SCALE α_max ω_a (≈ 0.05°/s at 300 km, the original design)."""
INTEGRAL_TIME = 5.0
"""On-station integral maximum z_max = α_max × INTEGRAL_TIME/ω_a (≈ 740 s × 1° at 300 km)."""
INTEGRAL_LIMIT = 3.0
"""The integral state is clamped to ± INTEGRAL_LIMIT z_max per axis (anti-windup)."""


def mass_authority(system: MassSystem) -> float:
    """δ (m): the smallest CoM displacement a mass moving across the flow (|u · i| < 0.7) makes from home to
    the nearer end of its travel, m_n min(|s_min|, s_max) / M_tot."""
    reach = [mass.mass * min(abs(mass.s_min), abs(mass.s_max)) for mass in system.masses if abs(mass.axis[0]) < 0.7]
    if not reach or min(reach) <= 0.0:
        raise ValueError("the magnetic LQR needs at least one shifting mass moving across the roll axis with travel "
                         "on both sides of home")
    return min(reach) / system.total_mass


def station_weights(drag: float, authority: float, inertia) -> LqrWeights:
    """The on-station design rule, the same at every altitude: α_max = 1°, τ_max = D̂ δ (the masses'
    authority for the estimated drag D̂ (N) and δ (m) of ``mass_authority``), ω_max = RATE_SCALE α_max ω_a and
    z_max = INTEGRAL_TIME α_max/ω_a with ω_a = √(τ_max / (α_max I_t)) (I_t the largest transverse inertia,
    kg·m²). K_α ≈ τ_max/α_max ∝ ρ̂, the closed-loop frequency ∝ √ρ̂ and the damping stays the same."""
    attitude = math.radians(1.0)
    torque = check.positive("drag", drag, "N") * check.positive("authority", authority, "m")
    inertia = np.asarray(inertia, dtype=float)
    omega = math.sqrt(torque / (attitude * max(inertia[1, 1], inertia[2, 2])))
    return LqrWeights(attitude, RATE_SCALE * attitude * omega, torque, INTEGRAL_TIME * attitude / omega)


@dataclass(frozen=True)
class LinearAttitudeModel:
    """ẋ = A x + B (τ + bias) about the orbit frame (see the module docstring); A (6, 6), B (6, 3) and the
    constant ``bias`` torque at x = 0 (N·m, B0): d × F̂₀ (the CoM-offset torque of the estimate, F̂₀ = −D̂ i)
    + 3n² k × I k (gravity gradient of products of inertia) − ω_O × I ω_O."""

    a: np.ndarray
    b: np.ndarray
    bias: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def about_orbit_frame(cls, inertia, orbit_rate: float, drag: float, lever) -> LinearAttitudeModel:
        """``inertia`` of the system about its CoM (kg·m², B0), ``orbit_rate`` n (rad/s), estimated ``drag``
        D̂ (N) and ``lever`` d = centre of pressure − system CoM (m, B0)."""
        inertia = check.inertia_tensor("inertia", inertia)
        n = check.positive("orbit_rate", orbit_rate, "rad/s")
        lever = check.vector3("lever", lever)
        w = np.array([0.0, -n, 0.0])
        big_w = _skew(w)
        i_axis, k_axis = np.eye(3)[0], np.eye(3)[2]
        k_gg = 3.0 * n**2 * (_skew(k_axis) @ inertia - _skew(inertia @ k_axis)) @ _skew(k_axis)
        k_aero = -float(drag) * _skew(lever) @ _skew(i_axis)
        g = big_w @ inertia - _skew(inertia @ w)
        inv = np.linalg.inv(inertia)
        a = np.block([[np.zeros((3, 3)), np.eye(3)],
                      [inv @ (k_gg + k_aero - g @ big_w), -inv @ (g + inertia @ big_w)]])
        bias = (np.cross(lever, -float(drag) * i_axis) + 3.0 * n**2 * np.cross(k_axis, inertia @ k_axis)
                - np.cross(w, inertia @ w))
        return cls(a, np.vstack([np.zeros((3, 3)), inv]), bias)

    def with_integral(self) -> LinearAttitudeModel:
        """The model augmented with z = ∫α dt: state [α, ω_e, z] (9), ż = α."""
        a = np.zeros((9, 9))
        a[:6, :6] = self.a
        a[6:, :3] = np.eye(3)
        return LinearAttitudeModel(a, np.vstack([self.b, np.zeros((3, 3))]), self.bias)

    def lqr(self, weights: LqrWeights) -> tuple[np.ndarray, np.ndarray]:
        """``control.lqr``: gain K (3, 6 or 9) of τ = −K x and the closed-loop poles (rad/s)."""
        import control  # heavy (scipy.signal, matplotlib): imported only when a gain is designed

        q, r = weights.matrices()
        if self.a.shape[0] == 9:
            if weights.integral is None:
                raise ValueError("lqr.integral: the model with integral states needs a Bryson maximum for ∫α dt")
            q = np.diag(np.concatenate([np.diag(q), [weights.integral**-2] * 3]))
        gain, _, poles = control.lqr(self.a, self.b, q, r)
        return np.asarray(gain), np.asarray(poles)

    def closed_loop_poles(self, gain) -> np.ndarray:
        """Eigenvalues of A − B K."""
        return np.linalg.eigvals(self.a - self.b @ np.asarray(gain))


@dataclass(frozen=True)
class MagneticLqr:
    """Controller parameters (SI, B0): gains ``k_detumble``/``k_nominal`` (3, 6) of τ = −K [α, ω_e],
    schedule thresholds ``rate_on`` < ``rate_off`` (rad/s) and ``angle_on`` (rad), the estimate
    ``drag_scale`` = ½ ρ̂ Ĉ_D (kg/m³) with the box ``face_areas`` (m², faces normal to i, j, k), the
    per-rod ``max_dipole`` (A·m²); on station also the integral gain ``k_integral`` (3, 3) on z = ∫α dt
    (advanced by α × ``period`` s per update, clamped to ± ``integral_limit`` rad·s) and the constant
    ``feedforward`` torque (N·m, B0) that cancels the model's bias: τ = −K [α, ω_e] − K_I z + τ_ff."""

    system: MassSystem
    k_detumble: np.ndarray
    k_nominal: np.ndarray
    rate_on: float
    rate_off: float
    angle_on: float
    drag_scale: float
    face_areas: np.ndarray
    max_dipole: float
    k_integral: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    feedforward: np.ndarray = field(default_factory=lambda: np.zeros(3))
    period: float = 1.0
    integral_limit: float = math.inf

    def __post_init__(self):
        for name, shape in (("k_detumble", (3, 6)), ("k_nominal", (3, 6)), ("k_integral", (3, 3))):
            gain = np.asarray(getattr(self, name), dtype=float)
            if gain.shape != shape or not np.all(np.isfinite(gain)):
                raise ValueError(f"controller.{name}: expected a finite {shape[0]}×{shape[1]} gain matrix, got shape "
                                 f"{gain.shape}")
            object.__setattr__(self, name, gain)
        object.__setattr__(self, "feedforward", check.vector3("controller.feedforward", self.feedforward))
        if len(self.system.masses) > MAX_MASSES:
            raise ValueError(f"masses: {len(self.system.masses)} shifting masses; the steering solves its bounded "
                             f"least squares exactly for at most {MAX_MASSES}")
        check.positive("controller.period", self.period, "s")
        if not self.integral_limit > 0.0:
            raise ValueError(f"controller.integral_limit = {self.integral_limit!r}: must be > 0 rad·s")
        check.positive("controller.rate_on", self.rate_on, "rad/s")
        if not self.rate_off > self.rate_on:
            raise ValueError(f"controller.rate_off = {self.rate_off!r} rad/s must exceed rate_on = {self.rate_on!r} "
                             "rad/s (hysteresis)")
        check.in_range("controller.angle_on", self.angle_on, 1e-6, math.pi, "rad")
        check.positive("controller.drag_scale", self.drag_scale, "kg/m³")
        check.positive("controller.max_dipole", self.max_dipole, "A·m²")
        areas = check.vector3("controller.face_areas", self.face_areas)
        if not np.all(areas > 0.0):
            raise ValueError(f"controller.face_areas = {areas.tolist()}: must all be > 0 m²")
        object.__setattr__(self, "face_areas", areas)

    environment_channels = frozenset({"magnetic_field"})
    """Optional environment channels needed: the magnetometer reads the IGRF field (navigation channels)."""
    kernel = staticmethod(kernel.step)

    def parameters(self) -> tuple:
        masses = self.system.masses
        _, _, m, axis, home, _ = self.system.kernel_arrays()
        influence = np.ascontiguousarray((m[:, None] * axis).T)
        inertia_inv = np.linalg.inv(self.system.inertia_about_com(np.zeros(len(masses))))
        return (np.ascontiguousarray(self.k_detumble), np.ascontiguousarray(self.k_nominal), float(self.rate_on),
                float(self.rate_off), math.sin(0.5 * self.angle_on), float(self.drag_scale), self.face_areas.copy(),
                float(self.system.total_mass), np.zeros(len(masses)), influence,
                np.array([mass.s_min for mass in masses], dtype=float),
                np.array([mass.s_max for mass in masses], dtype=float), float(self.max_dipole),
                np.ascontiguousarray(inertia_inv), m, home, axis, np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(4),
                np.zeros((5, 3)), np.ascontiguousarray(self.k_integral), self.feedforward.copy(), float(self.period),
                float(self.integral_limit), steering.workspace(len(masses)))

    def state(self) -> np.ndarray:
        """[schedule, z (3)]: starts detumbling with a zero integral."""
        return np.array([kernel.DETUMBLING, 0.0, 0.0, 0.0])


def design_magnetic_lqr(system: MassSystem, centre, face_areas, density: float, drag_coefficient: float,
                        orbit_radius: float, max_dipole: float, rate_on: float = RATE_ON, rate_off: float = RATE_OFF,
                        angle_on: float = ANGLE_ON, nominal: LqrWeights | None = None,
                        detumble: LqrWeights = DETUMBLE_WEIGHTS, mu: float = MU_EARTH, integral: bool = True,
                        period: float = 1.0) -> tuple[MagneticLqr, LinearAttitudeModel]:
    """Design both schedules for a box host from the on-board estimate only.

    ``centre``: box centre in B0 (m); ``face_areas`` (m², faces normal to i, j, k); ``density`` ρ̂ (kg/m³)
    and ``drag_coefficient`` Ĉ_D of the estimate; ``orbit_radius`` |r| (m) of the circular orbit;
    ``max_dipole`` per rod (A·m²); ``rate_on``/``rate_off`` (rad/s) and ``angle_on`` (rad) the schedule
    thresholds; ``nominal`` the on-station Bryson weights (None: ``station_weights``, the rule scaled with
    the density estimate), ``detumble`` the detumbling ones; ``mu`` (m³/s²); ``integral``: on-station
    integral action and feed-forward of the model's bias torque (False: the plain state feedback);
    ``period`` the controller period (s). Returns the controller and the linear model it was designed on.
    """
    radius = check.positive("orbit_radius", orbit_radius, "m")
    areas = check.vector3("face_areas", face_areas)
    drag_scale = 0.5 * check.positive("density", density, "kg/m³") * check.positive("drag_coefficient",
                                                                                   drag_coefficient)
    home = np.zeros(len(system.masses))
    drag = drag_scale * areas[0] * mu / radius  # D̂ = ½ ρ̂ Ĉ_D A_i v², v² = μ/r
    inertia = system.inertia_about_com(home)
    model = LinearAttitudeModel.about_orbit_frame(inertia, math.sqrt(mu / radius**3), drag,
                                                  check.vector3("centre", centre) - system.center_of_mass(home))
    if nominal is None:
        nominal = station_weights(drag, mass_authority(system), inertia)
    k_detumble, _ = model.lqr(detumble)
    if integral and nominal.integral is not None:
        gain, _ = model.with_integral().lqr(nominal)
        extra = dict(k_integral=gain[:, 6:], feedforward=-model.bias, period=period,
                     integral_limit=INTEGRAL_LIMIT * nominal.integral)
        k_nominal = gain[:, :6]
    else:
        k_nominal, _ = model.lqr(nominal)
        extra = dict(period=period)
    controller = MagneticLqr(system, k_detumble, k_nominal, rate_on, rate_off, angle_on, drag_scale, areas,
                             max_dipole, **extra)
    return controller, model
