"""Circular sun-synchronous orbits (SSO) and their propagation.

Reference frame of the orbital elements: the CIRS of the epoch (equator of the Celestial Intermediate Pole,
x towards the CIO), frozen at the epoch. Its z axis is the Earth's rotation axis, about which J2 makes
the node precess; positions are converted to ECI (GCRS) with C2I(epoch)ᵀ. The pole moves < 0.1″ per day
relative to this frame.

Secular circular J2 solution (default): radius a constant, node and argument of latitude u advance at the
mean-element rates (e = 0)

    dΩ/dt = −(3/2) n J2 (R/a)² cos i,        du/dt = n [1 + (3/2) J2 (R/a)² (4 cos² i − 1)],

n = √(μ/a³). Short-period J2 terms (≈ ±7 km in radius at 300 km) are left out; ``NumericalOrbit`` has them.
Sun-synchronous: dΩ/dt = 2π / 365.2422 d, solved for i. "Altitude" of a circular orbit is a − R_E
(equatorial radius), so its WGS-84 geodetic height grows by up to 21 km over the poles.

LTAN: the local solar time of the ascending node, mean (default; the time NRLMSISE-00 and HWM14 use) or
true (apparent Sun, differs by the equation of time); see ``sun.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from shiftmass.models.validation import array_in_range, choice, finite_array
from shiftmass.models.environment.constants import (
    J2_EARTH,
    MU_EARTH,
    OMEGA_EARTH,
    R_EARTH,
    SUN_SYNCHRONOUS_NODAL_RATE,
)
from shiftmass.models.environment.frames import earth_rotation_angle, gcrs_to_cirs, rotate, transpose
from shiftmass.models.environment.sun import sun_position_eci, true_local_solar_time
from shiftmass.models.environment.time import after, ut_seconds, utc

LOCAL_TIME_KINDS = ("mean", "true")


def mean_motion(a: float) -> float:
    """Keplerian mean motion n = √(μ/a³) (rad/s) for semi-major axis ``a`` (m)."""
    return float(np.sqrt(MU_EARTH / a**3))


def nodal_rate(a: float, inclination: float) -> float:
    """Secular J2 drift of the ascending node of a circular orbit, dΩ/dt (rad/s)."""
    return -1.5 * mean_motion(a) * J2_EARTH * (R_EARTH / a) ** 2 * np.cos(inclination)


def argument_of_latitude_rate(a: float, inclination: float) -> float:
    """Secular rate du/dt = dω/dt + dM/dt of a circular orbit under J2 (rad/s)."""
    return mean_motion(a) * (1.0 + 1.5 * J2_EARTH * (R_EARTH / a) ** 2 * (4.0 * np.cos(inclination) ** 2 - 1.0))


def sun_synchronous_inclination(a: float) -> float:
    """Inclination (rad, > 90°) whose J2 nodal rate is 2π per tropical year, for a circular orbit of radius a (m).

    Raises ValueError when no inclination reaches that rate (a − R_E above ≈ 5,970 km).
    """
    cos_i = -SUN_SYNCHRONOUS_NODAL_RATE / (1.5 * mean_motion(a) * J2_EARTH * (R_EARTH / a) ** 2)
    if cos_i < -1.0:
        limit_km = _highest_sso_altitude_m() / 1e3
        raise ValueError(f"altitude = {(a - R_EARTH) / 1e3:g} km: no sun-synchronous inclination exists; "
                         f"allowed range is (0, {limit_km:.0f}] km")
    return float(np.arccos(cos_i))


def _highest_sso_altitude_m() -> float:
    """Altitude (m) where the sun-synchronous inclination reaches 180°: (1.5 J2 R² √μ / Ω̇_SSO)^(2/7) − R."""
    return (1.5 * J2_EARTH * R_EARTH**2 * np.sqrt(MU_EARTH) / SUN_SYNCHRONOUS_NODAL_RATE) ** (2.0 / 7.0) - R_EARTH


@dataclass(frozen=True)
class CircularOrbit:
    """Circular orbit propagated with the secular J2 rates.

    semi_major_axis (m), inclination (rad), raan_at_epoch and argument_of_latitude_at_epoch (rad, in the
    CIRS of the epoch), epoch (UTC ``datetime64[ns]``).
    """

    semi_major_axis: float
    inclination: float
    raan_at_epoch: float
    argument_of_latitude_at_epoch: float
    epoch: np.datetime64

    @property
    def raan_rate(self) -> float:
        """dΩ/dt (rad/s)."""
        return nodal_rate(self.semi_major_axis, self.inclination)

    @property
    def argument_of_latitude_rate(self) -> float:
        """du/dt (rad/s)."""
        return argument_of_latitude_rate(self.semi_major_axis, self.inclination)

    @property
    def period(self) -> float:
        """Nodal (draconitic) period 2π / (du/dt) (s)."""
        return 2.0 * np.pi / self.argument_of_latitude_rate

    @cached_property
    def eci_from_reference(self) -> np.ndarray:
        """R_ECI,REF (3, 3): CIRS of the epoch → GCRS (evaluated once per orbit)."""
        return transpose(gcrs_to_cirs(self.epoch))[0]

    def raan(self, t_s) -> np.ndarray:
        """Right ascension of the ascending node (rad, CIRS of the epoch) at ``t_s`` seconds after the epoch."""
        return self.raan_at_epoch + self.raan_rate * np.asarray(t_s, dtype=np.float64)

    def argument_of_latitude(self, t_s) -> np.ndarray:
        """Argument of latitude u (rad, not wrapped) at ``t_s`` seconds after the epoch."""
        return self.argument_of_latitude_at_epoch + self.argument_of_latitude_rate * np.asarray(t_s, dtype=float)

    def times(self, t_s) -> np.ndarray:
        """UTC instants of ``t_s`` seconds after the epoch."""
        return after(self.epoch, t_s, "t_s")

    def state_reference(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and velocity (m/s), shape (n, 3), in the CIRS of the epoch."""
        t = np.atleast_1d(finite_array("t_s", t_s, "s"))
        raan, u = self.raan(t), self.argument_of_latitude(t)
        ci, si = np.cos(self.inclination), np.sin(self.inclination)
        p = np.stack([np.cos(raan), np.sin(raan), np.zeros_like(raan)], axis=-1)
        q = np.stack([-np.sin(raan) * ci, np.cos(raan) * ci, np.full_like(raan, si)], axis=-1)
        a = self.semi_major_axis
        r = a * (np.cos(u)[:, None] * p + np.sin(u)[:, None] * q)
        v = a * self.argument_of_latitude_rate * (-np.sin(u)[:, None] * p + np.cos(u)[:, None] * q)
        v += self.raan_rate * np.stack([-r[:, 1], r[:, 0], np.zeros_like(raan)], axis=-1)
        return r, v

    def state_eci(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and inertial velocity (m/s) in ECI, shape (n, 3), at ``t_s`` seconds after the epoch."""
        r, v = self.state_reference(t_s)
        matrix = self.eci_from_reference
        return r @ matrix.T, v @ matrix.T


def sun_synchronous_orbit(altitude_m: float, ltan_h: float, epoch, argument_of_latitude: float = 0.0,
                          local_time: str = "mean") -> CircularOrbit:
    """Circular SSO of altitude a − R_E (m) whose ascending node is at local solar time ``ltan_h`` (h, [0, 24)).

    ``epoch`` is the UTC instant at which the spacecraft is at ``argument_of_latitude`` (rad, 0 = ascending
    node); ``local_time`` is "mean" (UT + λ/15°) or "true" (apparent Sun).
    """
    altitude = float(array_in_range("altitude_m", altitude_m, 1.0, np.inf, "m"))
    ltan = float(finite_array("ltan_h", ltan_h, "h"))
    if not 0.0 <= ltan < 24.0:
        raise ValueError(f"ltan_h = {ltan_h!r}: allowed range is [0, 24) h")
    choice("local_time", local_time, LOCAL_TIME_KINDS)
    t0 = utc(epoch, "epoch")
    a = R_EARTH + altitude
    inclination = sun_synchronous_inclination(a)
    if local_time == "mean":
        node_longitude = (ltan - ut_seconds(t0) / 3600.0) * np.pi / 12.0
        raan = float(earth_rotation_angle(t0)[0]) + node_longitude
    else:
        sun = rotate(gcrs_to_cirs(t0), sun_position_eci(t0))[0]
        raan = float(np.arctan2(sun[1], sun[0])) + (ltan - 12.0) * np.pi / 12.0
    return CircularOrbit(a, inclination, float(np.mod(raan, 2.0 * np.pi)), float(argument_of_latitude), t0)


def ascending_node_local_time(orbit: CircularOrbit, t_s, local_time: str = "mean") -> np.ndarray:
    """Local solar time (h, [0, 24)) of the ascending node at ``t_s`` seconds after the epoch."""
    t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    times = orbit.times(t)
    raan = orbit.raan(t)
    if choice("local_time", local_time, LOCAL_TIME_KINDS) == "mean":
        return np.mod(ut_seconds(times) / 3600.0 + (raan - earth_rotation_angle(times)) * 12.0 / np.pi, 24.0)
    node = np.stack([np.cos(raan), np.sin(raan), np.zeros_like(raan)], axis=-1) @ orbit.eci_from_reference.T
    return true_local_solar_time(times, node)


def j2_gravity(r: np.ndarray) -> np.ndarray:
    """Two-body + J2 gravitational acceleration (m/s²) at r (m, (..., 3)) in a frame whose z axis is the pole."""
    r_norm = np.linalg.norm(r, axis=-1, keepdims=True)
    z2 = (r[..., 2:3] / r_norm) ** 2
    factor = 1.5 * J2_EARTH * (R_EARTH / r_norm) ** 2
    scale = np.concatenate([1.0 + factor * (1.0 - 5.0 * z2)] * 2 + [1.0 + factor * (3.0 - 5.0 * z2)], axis=-1)
    return -MU_EARTH / r_norm**3 * r * scale


class NumericalOrbit:
    """Two-body + J2 (+ optional drag) trajectory integrated with scipy DOP853 (rtol 1e-11) in the CIRS of
    the epoch; ``state_eci`` uses the dense output.

    Initial state: the position and velocity direction of ``initial`` at its epoch, with the speed set to
    the local circular speed √(r g_r) of the J2 field, so the osculating orbit starts near-circular (the
    secular model's mean-element speed would start an e ≈ 0.004 ellipse). It is not the osculating
    equivalent of the secular mean elements, so its along-track phase departs from the secular solution
    (≈ 18 km after 4 orbits at 300 km).

    Drag (optional): a = −½ ρ B |v_rel| v_rel, v_rel = v − ω_E ẑ × r, with ballistic coefficient
    B = C_D A / m (m²/kg) and ``density(t_s, r_eci) -> kg/m³``.
    """

    def __init__(self, initial: CircularOrbit, duration_s: float,
                 ballistic_coefficient: float | None = None,
                 density: Callable[[float, np.ndarray], float] | None = None) -> None:
        duration = float(array_in_range("duration_s", duration_s, 0.0, np.inf, "s"))
        if (ballistic_coefficient is None) != (density is None):
            raise ValueError("ballistic_coefficient and density must be given together (drag) or both omitted")
        self.epoch = initial.epoch
        self.eci_from_reference = initial.eci_from_reference
        r0, v0 = (x[0] for x in initial.state_reference(0.0))
        v0 = v0 * np.sqrt(-j2_gravity(r0) @ r0) / np.linalg.norm(v0)
        omega = np.array([0.0, 0.0, OMEGA_EARTH])
        matrix = self.eci_from_reference

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            r, v = y[:3], y[3:]
            acceleration = j2_gravity(r)
            if density is not None:
                v_rel = v - np.cross(omega, r)
                rho = density(t, matrix @ r)
                acceleration = acceleration - 0.5 * rho * ballistic_coefficient * np.linalg.norm(v_rel) * v_rel
            return np.concatenate([v, acceleration])

        from scipy.integrate import solve_ivp

        self._solution = solve_ivp(rhs, (0.0, duration), np.concatenate([r0, v0]), method="DOP853",
                                   rtol=1e-11, atol=1e-6, dense_output=True)
        self.duration_s = duration

    def times(self, t_s) -> np.ndarray:
        """UTC instants of ``t_s`` seconds after the epoch."""
        return after(self.epoch, t_s, "t_s")

    def state_eci(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and inertial velocity (m/s) in ECI, shape (n, 3), for 0 ≤ t_s ≤ duration_s."""
        t = np.atleast_1d(array_in_range("t_s", t_s, 0.0, self.duration_s, "s"))
        y = self._solution.sol(t).T
        return y[:, :3] @ self.eci_from_reference.T, y[:, 3:] @ self.eci_from_reference.T
