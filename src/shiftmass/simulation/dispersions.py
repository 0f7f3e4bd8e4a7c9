"""Per-sample dispersions of a Monte Carlo campaign (the ``[dispersions]`` section of a scenario).

Sample ``i`` draws from ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))``, the same
generator as ``SeedSequence(seed).spawn(n)[i]`` for any ``n > i``: sample i depends only on (seed, i),
not on the number of samples. Every sample consumes one block of ``DRAW_SLOTS`` uniform variates in
[0, 1), laid out in the fixed order ``DRAW_ORDER`` whatever is dispersed, and each quantity is a
deterministic function of its own slots only (inverse CDF). So enabling, disabling or changing one
dispersion never changes the others, and the design points of a sweep, which share the seed, see
identical draws (common random numbers). New quantities are appended at the end of the block, so the
earlier slots of every existing sample keep their values bit for bit (PCG64 draws its doubles in order).
Time series (sensor noise) come from a second stream, ``SeedSequence(seed, spawn_key=(i, 0))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shiftmass.models.environment.activity import SolarActivity
from shiftmass.simulation.scenario import Scenario
from shiftmass.simulation.scenario.sections import ndtri

DRAW_ORDER: tuple[tuple[str, int, str], ...] = (
    ("cd / accommodation", 1, "truth C_D (aerodynamics.model = \"fixed_cd\") or σ_a (\"sentman\"), inverse CDF"),
    ("epoch_offset_days", 1, "inverse CDF"),
    ("orbit_phase_deg", 1, "inverse CDF"),
    ("f107", 1, "inverse CDF"),
    ("ap", 1, "inverse CDF"),
    ("initial_attitude", 3, "Shoemake's uniform quaternion from (u1, u2, u3); used only for \"uniform_so3\""),
    ("initial_rate_deg_s magnitude", 1, "inverse CDF (signed)"),
    ("initial_rate_deg_s direction", 2, "z = 1 − 2u₁, φ = 2π u₂: uniform on the unit sphere"),
    ("density_scale", 1, "inverse CDF"),
    ("alternative_atmosphere_fraction", 1, "the other MSIS model when u < fraction"),
    ("f107a", 1, "inverse CDF"),
    ("f107_ratio", 1, "inverse CDF; F10.7 = ratio × F10.7a"),
    ("wind_scale", 1, "inverse CDF"),
    ("com_offset_m", 3, "inverse CDF per B0 axis"),
    ("inertia_error", 3, "inverse CDF per B0 axis"),
    ("axis_misalignment_deg", 6, "per mass 1–3: tilt (inverse CDF) and azimuth 2π u"),
    ("residual_dipole_am2", 3, "inverse CDF per B0 axis"),
    ("sensor biases", 9, "standard normals (Φ⁻¹ u) × σ: star tracker (3), gyro (3), magnetometer (3)"),
)
"""(quantity, number of uniform variates, how they are used), in slot order."""

DRAW_SLOTS = sum(count for _, count, _ in DRAW_ORDER)
"""Uniform variates consumed by every sample."""

MISALIGNED_MASSES = 3
"""Masses whose rail misalignment has variate slots."""

NOISE_STREAM = 0
"""``spawn_key = (index, NOISE_STREAM)``: the sample's stream of sensor-noise time series."""


@dataclass(frozen=True)
class SampleDraw:
    """The concrete dispersed values of one sample (SI).

    ``cd`` is the truth C_D (None with Sentman truth), ``accommodation`` the truth σ_a (None with a fixed
    C_D); ``epoch_offset_s`` shifts the scenario epoch (LTAN kept); ``argument_of_latitude_rad`` is the
    spacecraft's position at the shifted epoch; F10.7, F10.7a (sfu) and Ap feed the truth environment;
    ``q_OB`` (scalar-first) is the initial attitude of B0 relative to the orbit frame and
    ``initial_rate_rad_s`` the initial angular velocity of B0 relative to the orbit frame, B0 components.
    ``density_scale`` and ``wind_scale`` scale the truth density and HWM14 wind; ``atmosphere`` is the truth
    atmosphere model (None: the scenario's); ``com_offset_m`` the truth host CoM offset (m, B0),
    ``inertia_error`` the relative host inertia errors per axis, ``axis_misalignment`` (tilt, azimuth) (rad)
    per mass, ``residual_dipole_am2`` the dispersed part of the residual dipole (A·m², B0) and
    ``sensor_normals`` the nine standard normals of the sensor biases (star tracker, gyro, magnetometer).
    """

    index: int
    cd: float | None
    accommodation: float | None
    epoch_offset_s: float
    argument_of_latitude_rad: float
    f107: float
    f107a: float
    ap: float
    q_OB: tuple[float, float, float, float]
    initial_rate_rad_s: tuple[float, float, float]
    density_scale: float = 1.0
    atmosphere: str | None = None
    wind_scale: float = 1.0
    com_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia_error: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis_misalignment: tuple[tuple[float, float], ...] = ()
    residual_dipole_am2: tuple[float, float, float] = (0.0, 0.0, 0.0)
    sensor_normals: tuple[float, ...] = (0.0,) * 9

    @property
    def activity(self) -> SolarActivity:
        """The sample's solar and geomagnetic activity."""
        return SolarActivity(self.f107, self.f107a, self.ap)


def sample_seed(seed: int, index: int) -> np.random.SeedSequence:
    """Seed sequence of sample ``index``: the ``index``-th child of ``SeedSequence(seed)``."""
    for name, value in (("seed", seed), ("index", index)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 0:
            raise ValueError(f"{name} = {value!r}: expected an integer ≥ 0")
    return np.random.SeedSequence(int(seed), spawn_key=(int(index),))


def uniform_quaternion(u1: float, u2: float, u3: float) -> tuple[float, float, float, float]:
    """Shoemake's map of three uniform variates to a quaternion uniform on SO(3), scalar-first, q0 ≥ 0."""
    r1, r2 = math.sqrt(1.0 - u1), math.sqrt(u1)
    t1, t2 = 2.0 * math.pi * u2, 2.0 * math.pi * u3
    q = (r2 * math.cos(t2), r1 * math.sin(t1), r1 * math.cos(t1), r2 * math.sin(t2))
    return tuple(-c for c in q) if q[0] < 0.0 else q


def uniform_direction(u1: float, u2: float) -> tuple[float, float, float]:
    """A unit vector uniform on the sphere from two uniform variates (Archimedes: z uniform in [−1, 1])."""
    z = 1.0 - 2.0 * u1
    rho = math.sqrt(max(0.0, 1.0 - z * z))
    phi = 2.0 * math.pi * u2
    return (rho * math.cos(phi), rho * math.sin(phi), z)


def draw_sample(scenario: Scenario, index: int) -> SampleDraw:
    """The dispersed values of sample ``index`` (≥ 0) of ``scenario``'s campaign."""
    rng = np.random.default_rng(sample_seed(scenario.campaign.seed, index))
    u = rng.random(DRAW_SLOTS).tolist()
    d = scenario.dispersions
    aero = scenario.aerodynamics
    nominal = scenario.environment.activity
    cd = accommodation = None
    if aero.model == "fixed_cd":
        cd = d.cd.quantile(u[0]) if d.cd is not None else aero.cd
    else:
        accommodation = (d.accommodation.quantile(u[0]) if d.accommodation is not None
                         else aero.interaction.accommodation)
    phase = d.orbit_phase.quantile(u[2]) if d.orbit_phase is not None else scenario.orbit.argument_of_latitude
    f107 = d.f107.quantile(u[3]) if d.f107 is not None else nominal.f107
    ap = d.ap.quantile(u[4]) if d.ap is not None else nominal.ap
    q_ob = uniform_quaternion(*u[5:8]) if d.initial_attitude == "uniform_so3" else (1.0, 0.0, 0.0, 0.0)
    magnitude = d.initial_rate.quantile(u[8])
    rate = tuple(magnitude * c for c in uniform_direction(u[9], u[10]))
    f107a = d.f107a.quantile(u[13]) if d.f107a is not None else nominal.f107a
    if d.f107_ratio is not None:
        f107 = f107a * d.f107_ratio.quantile(u[14])
    atmosphere = scenario.environment.atmosphere
    if u[12] < d.alternative_atmosphere_fraction:
        atmosphere = "nrlmsis2.1" if atmosphere == "nrlmsise00" else "nrlmsise00"

    def axes(distribution, first: int) -> tuple[float, float, float]:
        if distribution is None:
            return (0.0, 0.0, 0.0)
        return tuple(float(distribution.quantile(u[first + k])) for k in range(3))

    misalignment = ()
    if d.axis_misalignment is not None:
        misalignment = tuple((float(d.axis_misalignment.quantile(u[22 + 2 * n])), 2.0 * math.pi * u[23 + 2 * n])
                             for n in range(min(len(scenario.masses), MISALIGNED_MASSES)))
    return SampleDraw(index=int(index), cd=cd, accommodation=accommodation,
                      epoch_offset_s=d.epoch_offset.quantile(u[1]), argument_of_latitude_rad=phase, f107=f107,
                      f107a=f107a, ap=ap, q_OB=tuple(float(c) for c in q_ob),
                      initial_rate_rad_s=tuple(float(c) for c in rate),
                      density_scale=d.density_scale.quantile(u[11]) if d.density_scale is not None else 1.0,
                      atmosphere=atmosphere,
                      wind_scale=d.wind_scale.quantile(u[15]) if d.wind_scale is not None else 1.0,
                      com_offset_m=axes(d.com_offset, 16), inertia_error=axes(d.inertia_error, 19),
                      axis_misalignment=misalignment, residual_dipole_am2=axes(d.residual_dipole, 28),
                      sensor_normals=tuple(float(ndtri(min(max(x, 2.0**-53), 1.0 - 2.0**-53))) for x in u[31:40]))
