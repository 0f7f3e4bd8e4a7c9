"""Environment tracks: everything the attitude simulation needs along an orbit, evaluated once on a
uniform time grid (≤ 10 s) in vectorised calls and interpolated with not-a-knot cubic splines
(``shiftmass.kernels.interpolation``), so the integrator's hot loop never calls an environment model.

Per sample: position and inertial velocity (ECI), WGS-84 geodetic latitude/longitude/height, NRLMSISE-00
(or NRLMSIS 2.1) mass density, temperature and species number densities, the atmosphere's velocity
(co-rotation, + HWM14 wind) and the relative velocity v_rel in the orbit frame with the flow angles, the
IGRF field (ECI, T), the Sun position (ECI, m) and the eclipse state (cylindrical shadow).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from shiftmass.models.environment.activity import SolarActivity, solar_activity
from shiftmass.models.environment.atmosphere import MODELS, SPECIES, atmosphere_si
from shiftmass.models.validation import array_in_range, choice, finite_array
from shiftmass.models.environment.flow import flow_angles, relative_velocity_orbit
from shiftmass.models.environment.frames import earth_orientation, ecef_from_eci_matrix, geodetic_from_ecef, rotate
from shiftmass.models.environment.geomagnetic import igrf_eci
from shiftmass.models.environment.orbit import CircularOrbit, NumericalOrbit, sun_synchronous_orbit
from shiftmass.models.environment.sun import shadow_margin, sun_position_eci
from shiftmass.models.environment.time import after, spline_onto
from shiftmass.models.environment.winds import WIND_MODELS, atmosphere_velocity_eci, corotation_velocity_eci

OPTIONAL_CHANNELS = ("magnetic_field",)
"""Channels evaluated only when asked for (``channels=`` of :func:`evaluate_environment`): the IGRF field
``b_eci``, needed only by magnetic actuators, magnetometers and magnetic disturbances. A channel not asked
for is NaN, so a model reading it by mistake fails loudly (non-finite state) instead of using a made-up
value."""
ALL_CHANNELS = frozenset(OPTIONAL_CHANNELS)

MODEL_STEP_S = 30.0
"""Grid spacing (s) on which :func:`environment_track` evaluates the costly air models (NRLMSISE-00 /
NRLMSIS 2.1 and HWM14) and the IGRF field (ECI components) before splining them (densities in log) onto the
track grid; positions, frames, co-rotation and the Sun stay exact on the track grid. The coarsest spacing that
keeps the flow angles within 0.001° (the accuracy stated for the track splines, :data:`MAX_STEP_S`) with
margin: HWM14's disturbance winds at high latitude give 0.02 m/s at 30 s, 0.4 m/s at 60 s, 9 m/s at 120 s
(SSO 250-400 km, 4 orbits, low to high activity). The IGRF field (degree 13: the smallest structures
≈ 3,000 km, ≈ 400 s along the orbit) is splined to ≈ 0.16 nT at 30 s (2 nT at 60 s, 40 nT at 120 s; SSO
200-450 km), far below a magnetometer's noise (≈ 100 nT) and the model's own error (≈ 100 nT).
Tolerances: :data:`MODEL_GRID_TOLERANCE`."""
ATMOSPHERE_STEP_FACTOR = 3
"""The atmosphere model (NRLMSISE-00 / NRLMSIS 2.1; the most costly call of a track) is evaluated on every
third point of the :data:`MODEL_STEP_S` grid (90 s): its densities and temperature are smoother than the
disturbance winds. Largest spline errors (SSO 200/250/350/450 km, 2 orbits, low and high activity, both models)
at 60/90/120 s: density 5.9e-5/7.1e-5/2.1e-4, species 0.96e-3/1.07e-3/1.53e-3, temperature 0.016/0.026/0.060 K
(most of it the models' own non-smooth terms); 90 s keeps every channel within :data:`MODEL_GRID_TOLERANCE`
(margins 7× density, 1.9× species and temperature)."""
MLT_NODE_STEP_S = 600.0
"""Node spacing (s) of the antisolar point's QD longitude in HWM14's magnetic local time on the model grid
(``quasi_dipole.magnetic_local_time_angle``): a smooth function of time splined to < 1e-6 rad, which spares
one of the two quasi-dipole syntheses per model point."""
MODEL_GRID_TOLERANCE = {"density": 5e-4, "number_density": 2e-3, "temperature_K": 0.05, "wind_m_s": 0.05,
                        "speed_m_s": 0.05, "flow_angle_rad": 1e-5, "magnetic_field_T": 1e-9}
"""Largest difference between a track on the :data:`MODEL_STEP_S` grid and a direct evaluation at every
track time (tests/test_track.py, every air channel and the IGRF field): relative for the total and species
number densities (the largest, ≈ 1e-3, in minor hydrogen), absolute (K, m/s, rad, T) for the rest; far below
the models' own
uncertainty (≈ 15 % in density, tens of m/s in wind)."""

MAX_STEP_S = 10.0
"""Largest grid spacing (s) for which the cubic interpolation meets 0.1 % in density and 0.001° in flow angles."""

REFERENCE_EPOCH = np.datetime64("2024-06-21T00:00:00", "ns")
"""Default epoch of ``mean_density`` (June solstice 2024, used by the paper's figures)."""

Orbit = CircularOrbit | NumericalOrbit

# name, units, description (the xarray export and the documentation of the fields)
_VARIABLES: dict[str, tuple[str, str]] = {
    "r_eci": ("m", "position, ECI (GCRS)"),
    "v_eci": ("m s-1", "inertial velocity, ECI"),
    "latitude": ("rad", "WGS-84 geodetic latitude"),
    "longitude": ("rad", "east longitude"),
    "altitude": ("m", "height above the WGS-84 ellipsoid"),
    "density": ("kg m-3", "total mass density incl. anomalous O"),
    "temperature": ("K", "neutral temperature"),
    "number_density": ("m-3", "species number densities"),
    "wind_eci": ("m s-1", "horizontal wind (HWM14) relative to the rotating Earth, ECI components"),
    "air_velocity_eci": ("m s-1", "inertial velocity of the air: co-rotation + wind, ECI"),
    "v_rel_orbit": ("m s-1", "spacecraft velocity relative to the air, orbit-frame components"),
    "speed": ("m s-1", "|v_rel|"),
    "theta_flow": ("rad", "flow pitch angle"),
    "psi_flow": ("rad", "flow yaw (sideslip) angle"),
    "b_eci": ("T", "IGRF-14 magnetic field, ECI"),
    "sun_eci": ("m", "geocentric Sun position, ECI"),
    "shadow_margin": ("m", "signed distance from the cylindrical shadow boundary, < 0 in eclipse"),
}


@dataclass(frozen=True)
class EnvironmentSamples:
    """The environment at times ``t_s`` (s after ``epoch``); arrays (n,) or (n, 3), number_density (n, 9)."""

    epoch: np.datetime64
    t_s: np.ndarray
    r_eci: np.ndarray
    v_eci: np.ndarray
    latitude: np.ndarray
    longitude: np.ndarray
    altitude: np.ndarray
    density: np.ndarray
    temperature: np.ndarray
    number_density: np.ndarray
    wind_eci: np.ndarray
    air_velocity_eci: np.ndarray
    v_rel_orbit: np.ndarray
    speed: np.ndarray
    theta_flow: np.ndarray
    psi_flow: np.ndarray
    b_eci: np.ndarray
    sun_eci: np.ndarray
    shadow_margin: np.ndarray

    @property
    def eclipse(self) -> np.ndarray:
        """True inside the Earth's cylindrical shadow."""
        return self.shadow_margin < 0.0

    @property
    def times(self) -> np.ndarray:
        """UTC instants (``datetime64[ns]``)."""
        return after(self.epoch, self.t_s)


def _geometry(orbit: Orbit, t: np.ndarray) -> tuple:
    """(UTC times, r ECI, v ECI, R_ECEF,ECI, ω_E ECI, geodetic latitude, longitude, height) at ``t``."""
    times = orbit.times(t)
    r, v = orbit.state_eci(t)
    ecef_from_eci, omega = earth_orientation(times)
    lat, lon, alt = geodetic_from_ecef(rotate(ecef_from_eci, r))
    return times, r, v, ecef_from_eci, omega, lat, lon, alt


def _model_grid(orbit: Orbit, t: np.ndarray, geometry: tuple, model_step: float, factor: int):
    """(t_c, times, r, R_ECEF,ECI, ω_E, lat, lon, alt) of the model grid: uniform from t[0], at least 3·factor
    intervals, their count a multiple of ``factor``. On a uniform ``t`` it takes every ``stride``-th track
    time (stride·step ≤ ``model_step``), so its geometry is the track's own, and evaluates only the few nodes
    past t[-1]; otherwise (or when the orbit does not reach those nodes) the fewest intervals no longer than
    ``model_step`` spanning t[0]..t[-1]."""
    step = t[1] - t[0]
    stride = max(1, int(np.floor(model_step / step * (1.0 + 1e-9))))
    intervals = max(3 * factor, int(np.ceil((t.size - 1) / stride - 1e-9)))
    intervals += -intervals % factor
    t_c = t[0] + (stride * step) * np.arange(intervals + 1)
    # an orbit of limited span (NumericalOrbit.duration_s) may not reach the nodes past t[-1]
    reachable = t_c[-1] <= getattr(orbit, "duration_s", np.inf)
    if reachable and np.allclose(np.diff(t), step, rtol=1e-9, atol=0.0):
        index = stride * np.arange(intervals + 1)
        index = index[index < t.size]
        parts = [tuple(item[index] for item in geometry)]
        if index.size < t_c.size:
            parts.append(_geometry(orbit, t_c[index.size:]))
        times, r, _, ecef_from_eci, omega, lat, lon, alt = (np.concatenate(items) for items in zip(*parts))
        return t_c, times, r, ecef_from_eci, omega, lat, lon, alt
    intervals = max(3 * factor, int(np.ceil((t[-1] - t[0]) / model_step - 1e-9)))
    intervals += -intervals % factor
    t_c = np.linspace(t[0], t[-1], intervals + 1)
    times, r, _, ecef_from_eci, omega, lat, lon, alt = _geometry(orbit, t_c)
    return t_c, times, r, ecef_from_eci, omega, lat, lon, alt


def _air_on_model_grid(orbit: Orbit, t: np.ndarray, geometry: tuple, model_step: float, activity: SolarActivity,
                       wind: str, atmosphere_model: str, magnetic_field: bool = False):
    """(density, temperature, number densities, wind ECI, IGRF field ECI or None) at ``t`` (track geometry
    ``geometry`` from :func:`_geometry`): the air models (and, with ``magnetic_field``, the IGRF field,
    coefficients at the middle of the span) evaluated on the model grid (:func:`_model_grid`: spacing
    ≤ ``model_step`` s) and splined, densities in log. The atmosphere model takes every
    :data:`ATMOSPHERE_STEP_FACTOR`-th point of that grid."""
    factor = ATMOSPHERE_STEP_FACTOR
    t_c, times, r, ecef_from_eci, omega, lat, lon, alt = _model_grid(orbit, t, geometry, model_step, factor)
    every = slice(None, None, factor)
    air = atmosphere_si(times[every], alt[every], lat[every], lon[every], activity, atmosphere_model)
    _, wind_eci = atmosphere_velocity_eci(wind, times, r, omega, lat, lon, alt, ecef_from_eci, activity.ap,
                                          MLT_NODE_STEP_S)
    species = air.number_density
    positive = np.all(species > 0.0, axis=0)  # log-interpolate what is positive; zeros and NaN stay so
    logs = np.where(positive, np.log(np.where(positive, species, 1.0)), species)
    k = species.shape[1]
    atmosphere = spline_onto(t_c[every], np.hstack([np.log(air.mass_density)[:, None], air.temperature[:, None],
                                                     logs]), t)
    number_density = np.where(positive, np.exp(atmosphere[:, 2:2 + k]), atmosphere[:, 2:2 + k])
    columns = [wind_eci]
    if magnetic_field:
        columns.append(igrf_eci(r, ecef_from_eci, _middle(orbit.times(t[[0, -1]]))))
    fine = spline_onto(t_c, np.hstack(columns), t)
    field = fine[:, 3:6] if magnetic_field else None
    return np.exp(atmosphere[:, 0]), atmosphere[:, 1], number_density, fine[:, :3], field


def _middle(times: np.ndarray) -> np.datetime64:
    """The middle of the span of ``times`` (the date of the IGRF coefficients of a track)."""
    return times.min() + (times.max() - times.min()) / 2


def evaluate_environment(orbit: Orbit, t_s, activity: SolarActivity, wind: str = "hwm14",
                         atmosphere_model: str = "nrlmsise00", channels=ALL_CHANNELS,
                         model_step_s: float | None = None) -> EnvironmentSamples:
    """Evaluate every model at ``t_s`` (s after the orbit epoch), vectorised over the times.

    ``channels``: the :data:`OPTIONAL_CHANNELS` to evaluate (default all); the others are NaN.
    ``model_step_s``: evaluate the air models (atmosphere, HWM14 wind) every ``model_step_s`` s and spline
    them onto the uniform ``t_s`` (:data:`MODEL_STEP_S`); ``None`` (default) evaluates every model
    directly at every time. The IGRF coefficients are taken at the middle of the time span (see
    ``geomagnetic.py``).
    """
    unknown = sorted(set(channels) - ALL_CHANNELS)
    if unknown:
        raise ValueError(f"channels = {unknown}: expected a subset of {list(OPTIONAL_CHANNELS)}")
    choice("wind", wind, WIND_MODELS)
    choice("atmosphere_model", atmosphere_model, MODELS)
    t = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    geometry = _geometry(orbit, t)
    times, r, v, ecef_from_eci, omega, lat, lon, alt = geometry
    magnetic = "magnetic_field" in channels
    b_eci = None
    if model_step_s is not None and t.size >= 4 and model_step_s > (t[1] - t[0]) * (1.0 + 1e-9):
        array_in_range("model_step_s", model_step_s, 1e-3, 600.0, "s")
        density, temperature, number_density, wind_eci, b_eci = _air_on_model_grid(
            orbit, t, geometry, float(model_step_s), activity, wind, atmosphere_model, magnetic)
        air_velocity = corotation_velocity_eci(r, omega) + wind_eci
    else:
        air = atmosphere_si(times, alt, lat, lon, activity, atmosphere_model)
        density, temperature, number_density = air.mass_density, air.temperature, air.number_density
        air_velocity, wind_eci = atmosphere_velocity_eci(wind, times, r, omega, lat, lon, alt, ecef_from_eci,
                                                         activity.ap)
    v_rel = relative_velocity_orbit(r, v, air_velocity)
    speed, theta, psi = flow_angles(v_rel)
    if magnetic and b_eci is None:
        b_eci = igrf_eci(r, ecef_from_eci, _middle(times))
    sun = sun_position_eci(times)
    return EnvironmentSamples(
        epoch=orbit.epoch, t_s=t, r_eci=r, v_eci=v, latitude=lat, longitude=lon, altitude=alt,
        density=density, temperature=temperature, number_density=number_density,
        wind_eci=wind_eci, air_velocity_eci=air_velocity, v_rel_orbit=v_rel, speed=speed, theta_flow=theta,
        psi_flow=psi, sun_eci=sun,
        b_eci=b_eci if magnetic else np.full_like(r, np.nan), shadow_margin=shadow_margin(r, sun),
    )


@dataclass(frozen=True)
class TrackInterpolant:
    """Cubic-spline coefficients of a track for ``cubic_evaluate(coefficients, t0, step, exp_mask, t, out)``.

    ``channels`` names the entries of ``out`` (e.g. "density", "v_rel_orbit_x", "n_O"); ``t`` is in
    seconds after the orbit epoch. Density and species densities are interpolated in log and returned
    exponentiated (``exp_mask``).
    """

    coefficients: np.ndarray
    t0: float
    step: float
    exp_mask: np.ndarray
    channels: tuple[str, ...]

    def index(self, name: str) -> int:
        """Position of channel ``name`` in the output array."""
        return self.channels.index(choice("channel", name, self.channels))

    def __call__(self, t: float) -> np.ndarray:
        """All channels at time ``t`` (s after the epoch), as a new array (convenience; the integrator calls
        ``cubic_evaluate`` with its own buffer)."""
        out = np.empty(len(self.channels))
        from shiftmass.kernels.interpolation import cubic_evaluate

        cubic_evaluate(self.coefficients, self.t0, self.step, self.exp_mask, float(t), out)
        return out


@dataclass(frozen=True)
class EnvironmentTrack:
    """Environment samples on a uniform grid plus the settings that produced them."""

    samples: EnvironmentSamples
    step_s: float
    activity: SolarActivity
    wind: str
    atmosphere_model: str

    def interpolant(self) -> TrackInterpolant:
        """Spline coefficients of every smooth channel (vectors by component; positive species in log)."""
        s = self.samples
        columns: list[np.ndarray] = []
        names: list[str] = []
        logs: list[bool] = []

        def add(name: str, values: np.ndarray, log: bool = False) -> None:
            if values.ndim == 2:
                for axis, component in enumerate("xyz"):
                    add(f"{name}_{component}", values[:, axis])
                return
            columns.append(np.log(values) if log else values)
            names.append(name)
            logs.append(log)

        for name in ("r_eci", "v_eci", "air_velocity_eci", "v_rel_orbit", "speed", "theta_flow", "psi_flow",
                     "temperature", "b_eci", "sun_eci", "shadow_margin", "altitude", "latitude"):
            add(name, getattr(s, name))
        add("density", s.density, log=True)
        for k, species in enumerate(SPECIES):
            values = s.number_density[:, k]
            if np.all(values > 0.0):
                add(f"n_{species}", values, log=True)
        from shiftmass.kernels.interpolation import cubic_spline_coefficients

        coefficients = cubic_spline_coefficients(np.ascontiguousarray(np.stack(columns, axis=-1)), self.step_s)
        return TrackInterpolant(coefficients, float(s.t_s[0]), self.step_s, np.array(logs), tuple(names))

    def to_xarray(self) -> xr.Dataset:
        """The samples as an xarray Dataset (dims time, xyz, species), with units and descriptions."""
        import xarray as xr

        s = self.samples
        data = {}
        for field in fields(EnvironmentSamples):
            if field.name not in _VARIABLES:
                continue
            values = getattr(s, field.name)
            dims = ("time",) if values.ndim == 1 else ("time", "species" if field.name == "number_density" else "xyz")
            units, description = _VARIABLES[field.name]
            data[field.name] = xr.Variable(dims, values, {"units": units, "long_name": description})
        data["eclipse"] = xr.Variable(("time",), s.eclipse.astype(np.int8),
                                      {"units": "1", "long_name": "1 inside the cylindrical Earth shadow"})
        return xr.Dataset(
            data,
            coords={"time": s.times, "t_s": ("time", s.t_s, {"units": "s", "long_name": "time after the epoch"}),
                    "xyz": ["x", "y", "z"], "species": list(SPECIES)},
            attrs={"epoch": str(s.epoch), "step_s": self.step_s, "f107": self.activity.f107,
                   "f107a": self.activity.f107a, "ap": self.activity.ap, "wind": self.wind,
                   "atmosphere_model": self.atmosphere_model},
        )


def environment_track(orbit: Orbit, duration_s: float, step_s: float = MAX_STEP_S,
                      activity: str | SolarActivity = "moderate", wind: str = "hwm14",
                      atmosphere_model: str = "nrlmsise00", start_s: float = 0.0,
                      channels=ALL_CHANNELS, model_step_s: float | None = MODEL_STEP_S) -> EnvironmentTrack:
    """Evaluate the environment on the grid start_s, start_s + step_s, … covering ``duration_s`` (s).

    ``step_s`` in (0, 10] s; ``activity`` a preset name or ``SolarActivity``; ``wind`` "hwm14" or
    "corotation"; ``atmosphere_model`` "nrlmsise00" or "nrlmsis2.1"; ``channels`` the optional channels to
    evaluate; ``model_step_s`` the grid of the air models (:data:`MODEL_STEP_S`, ``None``: directly on the
    track grid; see :func:`evaluate_environment`).
    """
    step = float(array_in_range("step_s", step_s, 1e-3, MAX_STEP_S, "s"))
    duration = float(array_in_range("duration_s", duration_s, 3.0 * step, np.inf, "s"))
    start = float(finite_array("start_s", start_s, "s"))
    level = solar_activity(activity)
    count = int(np.ceil(duration / step - 1e-9)) + 1
    t = start + step * np.arange(count)
    samples = evaluate_environment(orbit, t, level, wind, atmosphere_model, channels, model_step_s)
    return EnvironmentTrack(samples, step, level, wind, atmosphere_model)


def mean_density(alt_m: float, activity: str | SolarActivity = "moderate", epoch=REFERENCE_EPOCH,
                 ltan_h: float = 10.5, atmosphere_model: str = "nrlmsise00") -> float:
    """Orbit-averaged mass density (kg/m³) of a circular SSO at altitude ``alt_m`` (m): the time mean over one
    nodal period (10 s samples) starting at the ascending node at ``epoch``; the on-board estimate ρ̂."""
    orbit = sun_synchronous_orbit(alt_m, ltan_h, epoch)
    t = np.arange(0.0, orbit.period, MAX_STEP_S)
    times = orbit.times(t)
    r, _ = orbit.state_eci(t)
    lat, lon, alt = geodetic_from_ecef(rotate(ecef_from_eci_matrix(times), r))
    return float(np.mean(atmosphere_si(times, alt, lat, lon, solar_activity(activity), atmosphere_model).mass_density))
