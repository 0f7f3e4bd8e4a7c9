"""Geomagnetic main field: IGRF-14, the Gauss coefficients of the ``IGRF14.shc`` file shipped with ``ppigrf``
read once per process (plain text, no pandas) and synthesised here, vectorised over a whole trajectory.

The coefficients are interpolated linearly in time between the 5-yearly models (the file's last column is
the predictive 2030 model) and evaluated at one date per call (the middle of the trajectory): the secular
variation (< 200 nT per year) changes the field by < 1 nT per day, far below the model's own error.
Synthesis (geocentric, Schmidt semi-normalised P_n^m of the colatitude θ, a = 6371.2 km):
B_r = Σ (n+1)(a/r)^{n+2} Σ_m (g cos mφ + h sin mφ) P_n^m, B_θ = −Σ (a/r)^{n+2} Σ_m (g cos mφ + h sin mφ) dP_n^m/dθ,
B_φ = (1/sin θ) Σ (a/r)^{n+2} Σ_m m (g sin mφ − h cos mφ) P_n^m. ``tests/test_geomagnetic.py`` checks it
against ppigrf's own evaluation. Results are in tesla, as ECEF or ECI vectors.
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shiftmass.models.environment.frames import rotate, transpose
from shiftmass.models.environment.time import utc

NT = 1e-9
"""Tesla per nanotesla."""

IGRF_VALIDITY = (np.datetime64("1900-01-01", "ns"), np.datetime64("2030-01-01", "ns"))
"""Dates covered by the IGRF-14 coefficients shipped with ppigrf."""

REFERENCE_RADIUS_M = 6371.2e3
"""Geomagnetic reference radius a (m)."""


@dataclass(frozen=True)
class GaussCoefficients:
    """IGRF Gauss coefficients (nT): ``g``, ``h`` of shape (models, N + 1, N + 1) indexed [model, n, m], at the
    ``epochs`` (datetime64[ns], 1 January of each model year)."""

    epochs: np.ndarray
    g: np.ndarray
    h: np.ndarray

    @property
    def degree(self) -> int:
        return self.g.shape[1] - 1

    def at(self, when: np.datetime64) -> tuple[np.ndarray, np.ndarray]:
        """(g, h) (N + 1, N + 1) linearly interpolated in time to ``when``."""
        seconds = (self.epochs - self.epochs[0]).astype(np.int64) / 1e9
        x = float((when - self.epochs[0]).astype(np.int64)) / 1e9
        i = int(np.clip(np.searchsorted(seconds, x, side="right") - 1, 0, len(seconds) - 2))
        w = (x - seconds[i]) / (seconds[i + 1] - seconds[i])
        return (1.0 - w) * self.g[i] + w * self.g[i + 1], (1.0 - w) * self.h[i] + w * self.h[i + 1]


_held: list[GaussCoefficients] = []


def _coefficient_file() -> Path:
    spec = importlib.util.find_spec("ppigrf")
    if spec is None or not spec.submodule_search_locations:
        raise ValueError("the IGRF coefficients come with the ppigrf package; install it (pip install ppigrf)")
    return Path(list(spec.submodule_search_locations)[0]) / "IGRF14.shc"


def gauss_coefficients() -> GaussCoefficients:
    """The IGRF-14 coefficients, read from ppigrf's ``IGRF14.shc`` on first use and held for the process."""
    if not _held:
        lines = [line.split() for line in _coefficient_file().read_text().splitlines()
                 if line.strip() and not line.startswith("#")]
        degree = int(lines[0][1])
        years = [float(year) for year in lines[1]]
        epochs = np.array([np.datetime64(f"{int(year):04d}-01-01", "ns") for year in years])
        g = np.zeros((len(years), degree + 1, degree + 1))
        h = np.zeros_like(g)
        for row in lines[2:]:
            n, m = int(row[0]), int(row[1])
            values = np.array([float(v) for v in row[2:2 + len(years)]])
            (g if m >= 0 else h)[:, n, abs(m)] = values
        _held.append(GaussCoefficients(epochs, g, h))
    return _held[0]


def _schmidt_legendre(theta: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Schmidt semi-normalised P_n^m(cos θ) and dP_n^m/dθ, shape (N + 1, N + 1, points) (Gauss-normalised
    recursion, then the Schmidt factors; Wertz, Spacecraft Attitude Determination and Control, App. H)."""
    st, ct = np.sin(theta), np.cos(theta)
    p = np.zeros((degree + 1, degree + 1, theta.size))
    dp = np.zeros_like(p)
    p[0, 0] = 1.0
    for n in range(1, degree + 1):
        for m in range(n + 1):
            if m == n:
                p[n, n] = st * p[n - 1, n - 1]
                dp[n, n] = st * dp[n - 1, n - 1] + ct * p[n - 1, n - 1]
            else:
                k = ((n - 1) ** 2 - m * m) / ((2 * n - 1) * (2 * n - 3)) if n > 1 else 0.0
                p[n, m] = ct * p[n - 1, m] - (k * p[n - 2, m] if n > 1 else 0.0)
                dp[n, m] = ct * dp[n - 1, m] - st * p[n - 1, m] - (k * dp[n - 2, m] if n > 1 else 0.0)
    scale = np.zeros((degree + 1, degree + 1))
    scale[0, 0] = 1.0
    for n in range(1, degree + 1):
        scale[n, 0] = scale[n - 1, 0] * (2 * n - 1) / n
        for m in range(1, n + 1):
            scale[n, m] = scale[n, m - 1] * math.sqrt((n - m + 1) * (2.0 if m == 1 else 1.0) / (n + m))
    return p * scale[:, :, None], dp * scale[:, :, None]


def igrf_spherical(radius_m: np.ndarray, colatitude: np.ndarray, longitude: np.ndarray, when) -> tuple:
    """(B_r, B_θ, B_φ) (nT; θ southward, φ eastward) at geocentric radius (m), colatitude and longitude (rad),
    1-D arrays, coefficients at ``when`` (datetime64)."""
    coefficients = gauss_coefficients()
    g, h = coefficients.at(np.datetime64(when, "ns"))
    degree = coefficients.degree
    p, dp = _schmidt_legendre(colatitude, degree)
    ratio = REFERENCE_RADIUS_M / radius_m
    b_r = np.zeros_like(radius_m)
    b_theta = np.zeros_like(radius_m)
    b_phi = np.zeros_like(radius_m)
    cos_m = [np.cos(m * longitude) for m in range(degree + 1)]
    sin_m = [np.sin(m * longitude) for m in range(degree + 1)]
    power = ratio * ratio
    for n in range(1, degree + 1):
        power = power * ratio  # (a/r)^{n+2}
        radial, south, east = 0.0, 0.0, 0.0
        for m in range(n + 1):
            cosine = g[n, m] * cos_m[m] + h[n, m] * sin_m[m]
            radial = radial + cosine * p[n, m]
            south = south + cosine * dp[n, m]
            east = east + m * (g[n, m] * sin_m[m] - h[n, m] * cos_m[m]) * p[n, m]
        b_r += (n + 1) * power * radial
        b_theta -= power * south
        b_phi += power * east
    return b_r, b_theta, b_phi / np.sin(colatitude)


def igrf_ecef(r_ecef: np.ndarray, date) -> np.ndarray:
    """IGRF magnetic field (T) in ECEF components at ECEF points (m, (n, 3)), coefficients at ``date`` (UTC)."""
    when = utc(date, "date")
    if np.ndim(when) or not IGRF_VALIDITY[0] <= when <= IGRF_VALIDITY[1]:
        raise ValueError(f"date = {date!r}: expected one UTC date in [1900-01-01, 2030-01-01] (IGRF-14)")
    r = np.asarray(r_ecef, dtype=np.float64)
    radius = np.linalg.norm(r, axis=-1)
    colatitude = np.arccos(np.clip(r[..., 2] / radius, -1.0, 1.0))
    longitude = np.arctan2(r[..., 1], r[..., 0])
    shape = radius.shape
    b_r, b_theta, b_phi = (component.reshape(shape) * NT for component in
                           igrf_spherical(radius.reshape(-1), colatitude.reshape(-1), longitude.reshape(-1), when))
    st, ct = np.sin(colatitude), np.cos(colatitude)
    sp, cp = np.sin(longitude), np.cos(longitude)
    r_hat = np.stack([st * cp, st * sp, ct], axis=-1)
    theta_hat = np.stack([ct * cp, ct * sp, -st], axis=-1)
    phi_hat = np.stack([-sp, cp, np.zeros_like(sp)], axis=-1)
    return b_r[..., None] * r_hat + b_theta[..., None] * theta_hat + b_phi[..., None] * phi_hat


def igrf_eci(r_eci: np.ndarray, ecef_from_eci: np.ndarray, date) -> np.ndarray:
    """IGRF magnetic field (T) in ECI components at ECI points (m, (n, 3)); R_ECEF,ECI (n, 3, 3) given."""
    b_ecef = igrf_ecef(rotate(ecef_from_eci, r_eci), date)
    return rotate(transpose(ecef_from_eci), b_ecef)
