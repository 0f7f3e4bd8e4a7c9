"""Input checks shared by the aerodynamic models: each raises ValueError naming argument, value and range."""

from __future__ import annotations

import numpy as np


def require_in_range(name: str, value, low: float, high: float) -> None:
    """Every element of ``value`` must be finite and in the closed interval [low, high]."""
    array = np.asarray(value, dtype=float)
    bad = ~np.isfinite(array) | (array < low) | (array > high)
    if np.any(bad):
        raise ValueError(f"{name} = {float(array[bad].flat[0])!r} is outside the allowed range [{low}, {high}]")


def require_positive(name: str, value, unit: str) -> None:
    """Every element of ``value`` must be finite and > 0."""
    array = np.asarray(value, dtype=float)
    bad = ~np.isfinite(array) | (array <= 0.0)
    if np.any(bad):
        raise ValueError(f"{name} = {float(array[bad].flat[0])!r} {unit} is not allowed; it must be finite and > 0 {unit}")


def require_nonnegative(name: str, value, unit: str) -> None:
    """Every element of ``value`` must be finite and >= 0."""
    array = np.asarray(value, dtype=float)
    bad = ~np.isfinite(array) | (array < 0.0)
    if np.any(bad):
        raise ValueError(f"{name} = {float(array[bad].flat[0])!r} {unit} is not allowed; it must be finite and >= 0 {unit}")


def require_vector(name: str, value, unit: str) -> np.ndarray:
    """``value`` as a float (3,) array of finite components, else ValueError."""
    vector = np.asarray(value, dtype=float)
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise ValueError(f"{name} = {value!r} must be 3 finite components in {unit}")
    return vector
