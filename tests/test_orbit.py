"""Sun-synchronous circular orbits: J2 nodal-rate condition, LTAN keeping, propagation, bad inputs."""

from __future__ import annotations

import numpy as np
import pytest

from shiftmass.models.environment.constants import MU_EARTH, R_EARTH, SUN_SYNCHRONOUS_NODAL_RATE
from shiftmass.models.environment.frames import ecef_from_eci_matrix, geodetic_from_ecef, rotate
from shiftmass.models.environment.orbit import (
    NumericalOrbit,
    ascending_node_local_time,
    j2_gravity,
    nodal_rate,
    sun_synchronous_inclination,
    sun_synchronous_orbit,
)
from shiftmass.models.environment.sun import mean_local_solar_time, true_local_solar_time

EPOCH = "2024-06-21T00:00:00"


@pytest.mark.parametrize("altitude_km", [200.0, 250.0, 300.0, 450.0, 800.0, 3000.0, 5900.0])
def test_inclination_solves_nodal_rate_condition(altitude_km):
    a = R_EARTH + altitude_km * 1e3
    inclination = sun_synchronous_inclination(a)
    assert abs(nodal_rate(a, inclination) / SUN_SYNCHRONOUS_NODAL_RATE - 1.0) < 1e-9
    assert np.pi / 2 < inclination < np.pi


def test_known_inclinations():
    """Textbook values: 96.67° at 300 km, 97.40° at 500 km, 98.60° at 800 km (J2 only)."""
    for altitude_km, expected in ((300.0, 96.67), (500.0, 97.40), (800.0, 98.60)):
        assert np.degrees(sun_synchronous_inclination(R_EARTH + altitude_km * 1e3)) == pytest.approx(expected,
                                                                                                     abs=0.01)


def _node_crossings(orbit, orbits: int = 4, step_s: float = 1.0):
    """Times (s) and ECI positions of the ascending-node crossings found from the ECEF track (geodetic z)."""
    t = np.arange(60.0, orbits * orbit.period + 60.0, step_s)  # after the epoch node
    r, _ = orbit.state_eci(t)
    lat, _, _ = geodetic_from_ecef(rotate(ecef_from_eci_matrix(orbit.times(t)), r))
    up = np.flatnonzero((lat[:-1] < 0.0) & (lat[1:] >= 0.0))
    fraction = -lat[up] / (lat[up + 1] - lat[up])
    crossing_t = t[up] + fraction * step_s
    return np.concatenate([[0.0], crossing_t])


@pytest.mark.parametrize("local_time", ["mean", "true"])
def test_ltan_is_kept_over_four_orbits(local_time):
    """At each ascending-node crossing (found from the geodetic latitude), the local solar time of the
    sub-satellite point is the LTAN within 1 minute."""
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH, local_time=local_time)
    crossings = _node_crossings(orbit)
    assert len(crossings) == 5  # the epoch node and four more
    r, _ = orbit.state_eci(crossings)
    times = orbit.times(crossings)
    if local_time == "mean":
        _, lon, _ = geodetic_from_ecef(rotate(ecef_from_eci_matrix(times), r))
        hours = mean_local_solar_time(times, lon)
    else:
        hours = true_local_solar_time(times, r)
    assert np.max(np.abs(hours - 10.5)) * 60.0 < 1.0
    np.testing.assert_allclose(ascending_node_local_time(orbit, crossings, local_time), 10.5, atol=1.0 / 60)


def test_mean_and_true_ltan_differ_by_the_equation_of_time():
    """True − mean local time is the equation of time: ≈ +16.4 min on 3 November, ≈ −14.2 min on 11 February."""
    for epoch, minutes in (("2024-11-03T00:00", 16.4), ("2024-02-11T00:00", -14.2)):
        orbit = sun_synchronous_orbit(300e3, 10.5, epoch)
        difference = ascending_node_local_time(orbit, 0.0, "true") - ascending_node_local_time(orbit, 0.0, "mean")
        assert difference[0] * 60.0 == pytest.approx(minutes, abs=0.3)


def test_secular_circular_state():
    orbit = sun_synchronous_orbit(300e3, 22.0, EPOCH, argument_of_latitude=1.0)
    t = np.linspace(0.0, 3 * orbit.period, 301)
    r, v = orbit.state_eci(t)
    radius = np.linalg.norm(r, axis=1)
    np.testing.assert_allclose(radius, R_EARTH + 300e3, rtol=1e-12)
    np.testing.assert_allclose(np.sum(r * v, axis=1) / (radius * np.linalg.norm(v, axis=1)), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), np.sqrt(MU_EARTH / radius), rtol=3e-3)
    # velocity is the time derivative of position
    dt = 0.01
    r_plus, _ = orbit.state_eci(t + dt)
    r_minus, _ = orbit.state_eci(t - dt)
    np.testing.assert_allclose((r_plus - r_minus) / (2 * dt), v, atol=1e-4)
    assert orbit.period / 60.0 == pytest.approx(90.6, abs=0.1)


def test_numerical_propagator_conserves_energy_and_polar_angular_momentum():
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    numerical = NumericalOrbit(orbit, 4 * orbit.period)
    t = np.linspace(0.0, 4 * orbit.period, 400)
    r_eci, v_eci = numerical.state_eci(t)
    matrix = numerical.eci_from_reference
    r, v = r_eci @ matrix, v_eci @ matrix  # back to the pole-aligned reference frame
    radius = np.linalg.norm(r, axis=1)
    z = r[:, 2] / radius
    potential = -MU_EARTH / radius * (1.0 - 1.08262668e-3 * (R_EARTH / radius) ** 2 * (1.5 * z**2 - 0.5))
    energy = 0.5 * np.sum(v * v, axis=1) + potential
    assert np.ptp(energy) / abs(energy[0]) < 1e-9
    h_z = np.cross(r, v)[:, 2]
    assert np.ptp(h_z) / abs(h_z[0]) < 1e-9
    assert np.max(np.abs(radius - orbit.semi_major_axis)) < 15e3  # J2 short-period terms only
    # numerical gravity is the two-body + J2 field: radial component at the equator
    g = j2_gravity(np.array([R_EARTH + 300e3, 0.0, 0.0]))
    expected = MU_EARTH / (R_EARTH + 300e3) ** 2 * (1 + 1.5 * 1.08262668e-3 * (R_EARTH / (R_EARTH + 300e3)) ** 2)
    assert -g[0] == pytest.approx(expected, rel=1e-12)


def test_numerical_propagator_with_drag_loses_energy():
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    duration = orbit.period
    drag = NumericalOrbit(orbit, duration, ballistic_coefficient=0.02, density=lambda t, r: 2e-11)
    free = NumericalOrbit(orbit, duration)
    r_d, _ = drag.state_eci(duration)
    r_f, _ = free.state_eci(duration)
    assert np.linalg.norm(r_d) < np.linalg.norm(r_f)
    with pytest.raises(ValueError, match="must be given together"):
        NumericalOrbit(orbit, duration, ballistic_coefficient=0.02)
    with pytest.raises(ValueError, match=r"t_s = .*: allowed range is \[0, "):
        free.state_eci(duration + 100.0)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"altitude_m": 6000e3}, r"altitude = 6000 km: no sun-synchronous inclination exists; allowed range is "
                                 r"\(0, 5974\] km"),
        ({"ltan_h": 24.0}, r"ltan_h = 24.0: allowed range is \[0, 24\) h"),
        ({"ltan_h": -0.5}, r"ltan_h = -0.5: allowed range is \[0, 24\) h"),
        ({"ltan_h": np.nan}, r"ltan_h = nan: must be finite"),
        ({"altitude_m": -5.0}, r"altitude_m = -5.0: allowed range is \[1, inf\] m"),
        ({"epoch": np.datetime64("NaT")}, r"epoch = NaT: times must be finite"),
        ({"local_time": "sidereal"}, r"local_time = 'sidereal': unknown; choose one of \['mean', 'true'\]"),
    ],
)
def test_bad_orbit_input(arguments, message):
    values = {"altitude_m": 300e3, "ltan_h": 10.5, "epoch": EPOCH} | arguments
    with pytest.raises(ValueError, match=message):
        sun_synchronous_orbit(**values)


def test_non_finite_propagation_time():
    orbit = sun_synchronous_orbit(300e3, 10.5, EPOCH)
    with pytest.raises(ValueError, match=r"t_s\[1\] = inf: must be finite s"):
        orbit.state_eci([0.0, np.inf])
    with pytest.raises(ValueError, match=r"t_s\[0\] = nan: must be finite s"):
        orbit.times([np.nan])
