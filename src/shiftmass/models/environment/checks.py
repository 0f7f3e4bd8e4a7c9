"""Array input checks for the environment models.

Every failure raises ``ValueError`` naming the argument, the first offending value (with its index for
arrays) and what is allowed, before anything is computed.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np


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
