"""The one input-validation module: checks shared by the model objects, the environment and aerodynamic models.

Every failure raises ``ValueError`` whose message names the field (with the index of the first offending entry
for arrays), the offending value and what is allowed, so a user can fix a scenario file or a call without
reading code. Scalar checks return a float, array checks a float64 array, before anything is computed.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

UNIT_TOLERANCE = 1e-9


def finite(name: str, value) -> float:
    """A finite real number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: expected a real number") from None
    if not math.isfinite(number):
        raise ValueError(f"{name} = {value!r}: must be finite")
    return number


def positive(name: str, value, unit: str = "") -> float:
    """A finite number > 0."""
    number = finite(name, value)
    if number <= 0.0:
        raise ValueError(f"{name} = {value!r}: must be > 0{' ' + unit if unit else ''}")
    return number


def in_range(name: str, value, low: float, high: float, unit: str = "") -> float:
    """A finite number in the closed interval [low, high]."""
    number = finite(name, value)
    if not low <= number <= high:
        suffix = f" {unit}" if unit else ""
        raise ValueError(f"{name} = {value!r}: allowed range is [{low:g}, {high:g}]{suffix}")
    return number


def vector3(name: str, value, unit: str = "") -> np.ndarray:
    """A finite 3-vector as a float array."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: expected 3 real components{_unit(unit)}") from None
    if array.shape != (3,):
        raise ValueError(f"{name} = {value!r}: expected 3 components{_unit(unit)}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} = {value!r}: components must be finite{_unit(unit)}")
    return array


def unit_vector3(name: str, value) -> np.ndarray:
    """A 3-vector of unit norm (within 1e-9)."""
    array = vector3(name, value)
    norm = float(np.linalg.norm(array))
    if abs(norm - 1.0) > UNIT_TOLERANCE:
        raise ValueError(f"{name} = {value!r}: must be a unit vector (norm is {norm:.6g}, allowed 1 ± 1e-9)")
    return array


def inertia_tensor(name: str, value) -> np.ndarray:
    """A physical inertia tensor: 3×3, symmetric, positive definite, principal moments obeying the
    triangle inequality (each ≤ the sum of the other two, with a relative tolerance of 1e-12)."""
    array = np.asarray(value, dtype=float)
    if array.shape != (3, 3):
        raise ValueError(f"{name} = {value!r}: expected a 3×3 matrix (kg·m²)")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} = {value!r}: entries must be finite")
    scale = float(np.max(np.abs(array)))
    if scale == 0.0 or not np.allclose(array, array.T, rtol=0.0, atol=1e-12 * scale):
        raise ValueError(f"{name} = {array.tolist()}: must be symmetric and non-zero")
    moments = np.linalg.eigvalsh(array)
    if moments[0] <= 0.0:
        raise ValueError(f"{name}: principal moments {moments.tolist()} must all be > 0 (positive definite)")
    if moments[2] > moments[0] + moments[1] + 1e-12 * scale:
        raise ValueError(
            f"{name}: principal moments {moments.tolist()} violate the triangle inequality "
            "(each must be ≤ the sum of the other two)"
        )
    return array


# ------------------------------------------------------------------------------------------------ arrays


def _describe(name: str, array: np.ndarray, bad: np.ndarray) -> str:
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    where = f"{name}[{', '.join(map(str, index))}]" if array.ndim else name
    return f"{where} = {float(array[index])!r}"


def finite_array(name: str, value, unit: str = "") -> np.ndarray:
    """``value`` as a float64 array whose entries are all finite."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: expected real numbers{_unit(unit)}") from None
    bad = ~np.isfinite(array)
    if bad.any():
        raise ValueError(f"{_describe(name, array, bad)}: must be finite{_unit(unit)}")
    return array


def array_in_range(name: str, value, low: float, high: float, unit: str = "") -> np.ndarray:
    """``value`` as a float64 array with every entry in the closed interval [low, high]."""
    array = finite_array(name, value, unit)
    bad = (array < low) | (array > high)
    if bad.any():
        raise ValueError(f"{_describe(name, array, bad)}: allowed range is [{low:g}, {high:g}]{_unit(unit)}")
    return array


def positive_array(name: str, value, unit: str = "") -> np.ndarray:
    """``value`` as a float64 array with every entry finite and > 0."""
    array = finite_array(name, value, unit)
    bad = array <= 0.0
    if bad.any():
        raise ValueError(f"{_describe(name, array, bad)}: must be > 0{_unit(unit)}")
    return array


def non_negative_array(name: str, value, unit: str = "") -> np.ndarray:
    """``value`` as a float64 array with every entry finite and >= 0."""
    array = finite_array(name, value, unit)
    bad = array < 0.0
    if bad.any():
        raise ValueError(f"{_describe(name, array, bad)}: must be >= 0{_unit(unit)}")
    return array


def choice(name: str, value, allowed: Iterable[str]) -> str:
    """``value`` if it is one of ``allowed`` (exact string match)."""
    options = tuple(allowed)
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} = {value!r}: unknown; choose one of {list(options)}")
    return value


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""
