"""Controller slot of a loop whose controller runs in Python (``simulation/python_controller.py``): the
command is written between the compiled chunks and held here unchanged (zero-order hold)."""

from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy")
def step(t, y, nav, p, state, command):
    """Leave ``command`` as the Python controller wrote it."""
    return


@njit(cache=True, error_model="numpy")
def measurement(t, y, nav, p, state, measured):
    """Sensor slot of the same loop: the sensors run in Python just before the controller; nothing here."""
    return
