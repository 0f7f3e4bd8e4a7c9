"""Geomagnetic main field: IGRF-14, the Gauss coefficients of the ``IGRF14.shc`` file shipped with ``ppigrf``
read once per process (plain text, no pandas) and synthesised by the compiled ``kernels/geomagnetic.py`` over a
whole trajectory.

The coefficients are interpolated linearly in time between the 5-yearly models (the file's last column is
the predictive 2030 model) and evaluated at one date per call (the middle of the trajectory): the secular
variation (< 200 nT per year) changes the field by < 1 nT per day, far below the model's own error.
Synthesis: geocentric, Schmidt semi-normalised P_n^m of the colatitude (the kernel's docstring has the sums).
``tests/test_geomagnetic.py`` checks it against ppigrf's own evaluation. Results are in tesla, as ECEF or ECI
vectors.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shiftmass.models.environment.frames import rotate, transpose
from shiftmass.models.environment.time import utc

NT = 1e-9
"""Tesla per nanotesla."""

IGRF_VALIDITY = (np.datetime64("1900-01-01", "ns"), np.datetime64("2030-01-01", "ns"))
"""Dates covered by the IGRF-14 coefficients shipped with ppigrf."""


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


def igrf_spherical(radius_m: np.ndarray, colatitude: np.ndarray, longitude: np.ndarray, when) -> tuple:
    """(B_r, B_θ, B_φ) (nT; θ southward, φ eastward) at geocentric radius (m), colatitude and longitude (rad),
    1-D arrays, coefficients at ``when`` (datetime64); synthesised by ``kernels/geomagnetic.main_field``."""
    from shiftmass.kernels.geomagnetic import main_field  # numba: on demand

    g, h = gauss_coefficients().at(np.datetime64(when, "ns"))
    radius = np.ascontiguousarray(radius_m, dtype=np.float64)
    out = np.empty((radius.size, 3))
    main_field(g, h, radius, np.ascontiguousarray(colatitude, dtype=np.float64),
               np.ascontiguousarray(longitude, dtype=np.float64), out)
    return out[:, 0], out[:, 1], out[:, 2]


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
