"""Reference frames (docs/conventions.md, "Frames"): ECI = GCRS, ECEF = ITRS without polar motion,
WGS-84 geodetic coordinates, local ENU and the orbit frame O.

Earth orientation (pyerfa, IAU 2006/2000A, CIO based): ``r_ECEF = R3(ERA) · C2I · r_ECI`` with the Earth
rotation angle ERA(UT1 = UTC) and the GCRS→CIRS precession-nutation matrix C2I(TT). Polar motion (< 0.5″,
< 15 m on the ground) and the TIO locator s′ (< 0.1 mas) are neglected. C2I changes by < 0.1″ per day, so
it is evaluated on hourly nodes and interpolated linearly (error < 1e-10 rad). Matrices follow the
``R_AB`` convention: ``v_A = R_AB v_B``; arrays of matrices have shape (n, 3, 3).
"""

from __future__ import annotations

import erfa
import numpy as np

from shiftmass.models.environment.constants import OMEGA_EARTH
from shiftmass.models.environment.time import interpolate_slow, julian_date

WGS84 = 1
"""erfa ellipsoid identifier of WGS-84."""

PRECESSION_NUTATION_NODE_STEP_S = 3600.0


def rotate(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrix @ vector`` over leading axes: (..., 3, 3) × (..., 3) → (..., 3)."""
    return np.einsum("...ij,...j->...i", matrix, vector)


def transpose(matrix: np.ndarray) -> np.ndarray:
    """Transpose of each matrix of a (..., 3, 3) stack (the inverse rotation)."""
    return np.swapaxes(matrix, -1, -2)


def _c2i_exact(times: np.ndarray) -> np.ndarray:
    return erfa.c2i06a(*julian_date(times, "TT"))


def gcrs_to_cirs(times) -> np.ndarray:
    """Precession-nutation matrix R_CIRS,GCRS (n, 3, 3), IAU 2006/2000A, interpolated from hourly nodes."""
    return interpolate_slow(_c2i_exact, times, PRECESSION_NUTATION_NODE_STEP_S)


def earth_rotation_angle(times) -> np.ndarray:
    """Earth rotation angle ERA (rad, [0, 2π)) with UT1 = UTC."""
    return np.atleast_1d(erfa.era00(*julian_date(times, "UTC")))


def rotation_about_z(angle: np.ndarray) -> np.ndarray:
    """Frame rotation R3(angle) (n, 3, 3): components in a frame rotated by +angle about z."""
    c, s = np.cos(angle), np.sin(angle)
    matrix = np.zeros(np.shape(angle) + (3, 3))
    matrix[..., 0, 0] = c
    matrix[..., 0, 1] = s
    matrix[..., 1, 0] = -s
    matrix[..., 1, 1] = c
    matrix[..., 2, 2] = 1.0
    return matrix


def ecef_from_eci_matrix(times) -> np.ndarray:
    """R_ECEF,ECI = R3(ERA) · C2I (n, 3, 3)."""
    return earth_orientation(times)[0]


def earth_angular_velocity_eci(times) -> np.ndarray:
    """Earth's angular velocity ω_E (rad/s) in ECI components (n, 3): ω_E times the CIP pole (row 3 of C2I)."""
    return earth_orientation(times)[1]


def earth_orientation(times) -> tuple[np.ndarray, np.ndarray]:
    """(R_ECEF,ECI (n, 3, 3), ω_E in ECI (n, 3)) from one precession-nutation evaluation C2I: R3(ERA) · C2I and
    ω_E times the CIP pole (row 3 of C2I)."""
    c2i = gcrs_to_cirs(times)
    return rotation_about_z(earth_rotation_angle(times)) @ c2i, OMEGA_EARTH * c2i[:, 2, :]


def geodetic_from_ecef(r_ecef: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """WGS-84 geodetic latitude (rad), longitude (rad, (−π, π]) and ellipsoidal height (m) of ECEF points (m)."""
    lon, lat, height = erfa.gc2gd(WGS84, np.asarray(r_ecef, dtype=np.float64))
    return lat, lon, height


def ecef_from_geodetic(lat: np.ndarray, lon: np.ndarray, height: np.ndarray) -> np.ndarray:
    """ECEF position (m, (..., 3)) of WGS-84 geodetic latitude, longitude (rad) and height (m)."""
    return erfa.gd2gc(WGS84, lon, lat, height)


def enu_basis(lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """R_ECEF,ENU (..., 3, 3): columns are the east, north and up (ellipsoid normal) unit vectors in ECEF."""
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    basis = np.empty(np.shape(lat) + (3, 3))
    basis[..., :, 0] = np.stack([-so, co, np.zeros_like(so)], axis=-1)
    basis[..., :, 1] = np.stack([-sl * co, -sl * so, cl], axis=-1)
    basis[..., :, 2] = np.stack([cl * co, cl * so, sl], axis=-1)
    return basis


def orbit_frame(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R_I,O (..., 3, 3): columns i = v/|v|, j = −h/|h| (h = r × v), k = i × j, in the frame of r and v."""
    i_axis = v / np.linalg.norm(v, axis=-1, keepdims=True)
    h = np.cross(r, v)
    j_axis = -h / np.linalg.norm(h, axis=-1, keepdims=True)
    k_axis = np.cross(i_axis, j_axis)
    return np.stack([i_axis, j_axis, k_axis], axis=-1)
